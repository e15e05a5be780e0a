//! End to end in tmux: the real binary on the embedded demo scene in a detached 120×40
//! session, driven by keys, read back with capture-pane; the terminal must leave the alternate
//! screen after `q`, SIGTERM and SIGHUP, also while the background still tessellates; and one
//! pass of the working view (table, sort, filter, classic view, diagrams, skipped rows, the
//! CSV and camera saved) on README's Norilsk example. Every wait polls the screen (generous
//! limits, for a loaded machine). Skipped (with a message) when tmux is not installed, except
//! in CI (`CI` set), where that fails.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common::real::SCHONEVELD;
use crate::common::{png_size, shared_data, skip_without};

const BIN: &str = env!("CARGO_BIN_EXE_prismview");

/// A tmux server of its own (its own socket, no user configuration) in a scratch directory.
struct Tmux {
    socket: String,
    dir: tempfile::TempDir,
}

impl Tmux {
    fn new(tag: &str) -> Option<Tmux> {
        if Command::new("tmux").arg("-V").output().is_err() {
            skip_without("tmux is not installed (the end-to-end terminal test)");
            return None;
        }
        let dir = tempfile::tempdir().unwrap();
        // remain-on-exit keeps the pane after prismview exits, so its screen can be checked.
        std::fs::write(dir.path().join("tmux.conf"), "set -g remain-on-exit on\n").unwrap();
        Some(Tmux {
            socket: format!("prismview-test-{tag}-{}", std::process::id()),
            dir,
        })
    }

    fn tmux(&self, args: &[&str]) -> Output {
        let conf = self.dir.path().join("tmux.conf");
        Command::new("tmux")
            .args(["-L", &self.socket, "-f", conf.to_str().unwrap()])
            .args(args)
            .output()
            .expect("running tmux")
    }

    /// Starts prismview (argv passed straight through, no shell) in session `name`.
    fn start(&self, name: &str, args: &[&str]) {
        let dir = self.dir.path().to_str().unwrap();
        let mut cmd = vec![
            "new-session",
            "-d",
            "-s",
            name,
            "-x",
            "120",
            "-y",
            "40",
            "-c",
            dir,
            "--",
            BIN,
        ];
        cmd.extend_from_slice(args);
        let out = self.tmux(&cmd);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    fn screen(&self, name: &str) -> String {
        String::from_utf8_lossy(&self.tmux(&["capture-pane", "-p", "-t", name]).stdout).into()
    }

    fn display(&self, name: &str, format: &str) -> String {
        let out = self.tmux(&["display", "-p", "-t", name, format]);
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }

    /// Whether the pane left the alternate screen within a second of its process ending
    /// (tmux may mark the pane dead before it has read the process's last output).
    fn left_alternate_screen(&self, name: &str) -> bool {
        let start = Instant::now();
        while self.display(name, "#{alternate_on}") != "0" {
            if start.elapsed() > Duration::from_secs(1) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        true
    }

    fn keys(&self, name: &str, keys: &[&str]) {
        let mut cmd = vec!["send-keys", "-t", name];
        cmd.extend_from_slice(keys);
        assert!(self.tmux(&cmd).status.success());
    }

    /// Waits until `check` holds for the screen, or fails with the last screen.
    fn wait_for(&self, name: &str, what: &str, check: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let s = self.screen(name);
            if check(&s) {
                return s;
            }
            if start.elapsed() > Duration::from_secs(120) {
                panic!("timed out waiting for {what}; the screen:\n{s}");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Waits until prismview has exited (at most `limit`); returns how long that took.
    fn wait_dead(&self, name: &str, limit: Duration) -> Duration {
        let start = Instant::now();
        while self.display(name, "#{pane_dead}") != "1" {
            assert!(
                start.elapsed() < limit,
                "prismview did not exit within {limit:?}; the screen:\n{}",
                self.screen(name)
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        start.elapsed()
    }

    fn status_line(screen: &str) -> &str {
        screen.lines().rfind(|l| !l.trim().is_empty()).unwrap_or("")
    }

    fn dir(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.tmux(&["kill-server"]);
    }
}

#[test]
fn keys_drive_the_view_and_q_restores_the_terminal() {
    let Some(t) = Tmux::new("keys") else { return };
    t.start("v", &["--graphics", "halfblock", "--png-size", "160x120"]);
    let s = t.wait_for("v", "the status line", |s| s.contains(" physical "));
    assert!(Tmux::status_line(&s).contains("yaw 30° pitch 20°"), "{s}");
    assert_eq!(
        t.display("v", "#{alternate_on}"),
        "1",
        "the view uses the alternate screen"
    );
    // The first picture comes from the coarsest levels; then the frame time shows.
    let s = t.wait_for("v", "the first picture", |s| {
        Tmux::status_line(s).contains(" ms │")
    });
    assert!(s.contains('▀'), "half blocks fill the view:\n{s}");
    assert!(s.contains("MgAl₂O₄"), "corner labels:\n{s}");
    // The levels the view asks for are built in the background and replace them.
    t.wait_for("v", "the refined picture", |s| {
        let status = Tmux::status_line(s);
        status.contains(" ms │") && !status.contains("refining") && !status.contains("tessellating")
    });

    t.keys("v", &["Right"]);
    t.wait_for("v", "the turn", |s| s.contains("yaw 25° pitch 20°"));
    // A drag (SGR mouse reports, as a terminal sends them): 12 of 120 columns turn 27°.
    t.keys("v", &["-l", "\x1b[<0;60;20M\x1b[<32;72;20M\x1b[<0;72;20m"]);
    t.wait_for("v", "the drag", |s| s.contains("yaw -2° pitch 20°"));
    t.keys("v", &["4"]);
    t.wait_for("v", "intersection mode", |s| {
        Tmux::status_line(s).contains(" intersection ")
    });
    t.keys("v", &["?"]);
    let help = t.wait_for("v", "the help", |s| s.contains("this help"));
    for key in ["turn left", "zoom in", "save a PNG", "quit", "orbit"] {
        assert!(help.contains(key), "{key} missing from the help:\n{help}");
    }
    t.keys("v", &["?"]);
    t.wait_for("v", "the help to close", |s| !s.contains("this help"));
    t.keys("v", &["s"]);
    let s = t.wait_for("v", "the saved message", |s| s.contains("saved"));
    let png = t.dir().join("prismview-0001.png");
    assert!(s.contains("prismview-0001.png"), "{s}");
    assert_eq!(png_size(&png), (160, 120));

    t.keys("v", &["q"]);
    t.wait_dead("v", Duration::from_secs(10));
    assert!(t.left_alternate_screen("v"), "left the alternate screen");
    assert!(!t.screen("v").contains(" intersection "));
}

#[test]
fn signals_restore_the_terminal() {
    let Some(t) = Tmux::new("signals") else {
        return;
    };
    for (name, signal) in [("term", "-TERM"), ("hup", "-HUP")] {
        t.start(name, &["--graphics", "halfblock"]);
        t.wait_for(name, "the status line", |s| s.contains(" physical "));
        assert_eq!(t.display(name, "#{alternate_on}"), "1");
        let pid = t.display(name, "#{pane_pid}");
        let killed = Command::new("kill").args([signal, &pid]).status().unwrap();
        assert!(killed.success());
        t.wait_dead(name, Duration::from_secs(10));
        assert!(
            t.left_alternate_screen(name),
            "{signal}: left the alternate screen"
        );
    }
}

#[test]
fn q_quits_at_once_while_the_background_tessellates() {
    let Some(t) = Tmux::new("quit") else { return };
    // Zoomed far in, the view asks for a fine level of the sample solid: seconds of work.
    t.start("z", &["--graphics", "halfblock", "--zoom", "12"]);
    t.wait_for("z", "a picture while refining", |s| {
        let status = Tmux::status_line(s);
        status.contains(" ms │") && status.contains("refining")
    });
    // Keys act meanwhile.
    t.keys("z", &["Left"]);
    t.wait_for("z", "the turn", |s| s.contains("yaw 35° pitch 20°"));
    t.keys("z", &["q"]);
    // Quitting does not wait for the tessellation (which takes seconds more).
    let took = t.wait_dead("z", Duration::from_secs(10));
    assert!(took < Duration::from_secs(2), "quitting took {took:?}");
    assert!(t.left_alternate_screen("z"));
}

/// Whether process `pid` has ended (gone, or a zombie waiting for its parent).
fn ended(pid: &str) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the parenthesised command name.
        Ok(stat) => stat
            .rsplit_once(") ")
            .is_some_and(|(_, rest)| rest.starts_with('Z') || rest.starts_with('X')),
        Err(_) => true,
    }
}

#[test]
fn a_terminal_that_hangs_up_ends_the_app() {
    let Some(t) = Tmux::new("hangup") else { return };
    if !Path::new("/proc/self/stat").exists() {
        eprintln!("no /proc: skipping the hang-up test");
        return;
    }
    t.start("h", &["--graphics", "halfblock"]);
    t.wait_for("h", "the status line", |s| s.contains(" physical "));
    let pid = t.display("h", "#{pane_pid}");
    assert!(!ended(&pid));
    // As when an SSH connection drops: the terminal goes away (and SIGHUP comes).
    assert!(t.tmux(&["kill-session", "-t", "h"]).status.success());
    let start = Instant::now();
    while !ended(&pid) {
        if start.elapsed() > Duration::from_secs(10) {
            // Not left behind spinning.
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
            panic!("prismview {pid} still ran 10 s after its terminal hung up");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// README's Norilsk example in `dir`: `historical.csv` (the Barnes & Kunilov rows of
/// Schoneveld2020.csv) and `new.csv` (the rest), split by the Reference column as README's
/// script splits them, and `trend.toml` fitted to the historical rows by the binary.
fn norilsk_example(data: &Path, dir: &Path) {
    let mut reader = csv::Reader::from_path(data).unwrap();
    let headers = reader.headers().unwrap().clone();
    let reference = headers.iter().position(|h| h == "Reference").unwrap();
    let mut old = csv::Writer::from_path(dir.join("historical.csv")).unwrap();
    let mut new = csv::Writer::from_path(dir.join("new.csv")).unwrap();
    old.write_record(&headers).unwrap();
    new.write_record(&headers).unwrap();
    for record in reader.records() {
        let r = record.unwrap();
        let target = if &r[reference] == "Barnes and Kunilov, 2000" {
            &mut old
        } else {
            &mut new
        };
        target.write_record(&r).unwrap();
    }
    old.flush().unwrap();
    new.flush().unwrap();
    let fit = Command::new(BIN)
        .args(["fit-pattern", "historical.csv", "--out", "trend.toml"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        fit.status.success(),
        "{}",
        String::from_utf8_lossy(&fit.stderr)
    );
}

/// The signed distances of the table's rows on a screen (`in -0.012`, `out +0.034`).
fn distances(screen: &str) -> Vec<f64> {
    screen
        .lines()
        .filter_map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            let at = words.iter().rposition(|w| *w == "in" || *w == "out")?;
            words.get(at + 1)?.trim_end_matches('│').parse().ok()
        })
        .collect()
}

#[test]
fn the_working_view_on_the_norilsk_example() {
    let Some(data) = shared_data(SCHONEVELD) else {
        return;
    };
    let Some(t) = Tmux::new("work") else { return };
    norilsk_example(&data, t.dir());
    let args = ["--pattern", "trend.toml", "--samples", "new.csv"];
    let mut view = args.to_vec();
    view.extend(["--graphics", "halfblock", "--png-size", "320x240"]);
    t.start("w", &view);
    // The rows the reader skipped are counted at once; the picture comes.
    t.wait_for("w", "the first picture", |s| {
        let status = Tmux::status_line(s);
        status.contains(" ms │") && status.contains("46 skipped (!)")
    });
    t.keys("w", &["t"]);
    t.wait_for("w", "the table", |s| s.contains(" new · 174 rows "));
    // The classification comes from the background: every row gets its verdict.
    let s = t.wait_for("w", "the verdicts", |s| {
        distances(s).len() > 20 && !s.contains("classifying")
    });
    assert!(s.contains("line▲"), "{s}");
    // Sorted by the distance to the pattern, the farthest outside first.
    t.keys("w", &["<"]);
    let s = t.wait_for("w", "the sort", |s| s.contains('▼'));
    let d = distances(&s);
    assert!(
        d.windows(2).all(|w| w[0] >= w[1]) && d[0] > 0.0,
        "{d:?}\n{s}"
    );
    // Outside only: README's 21 of 174.
    t.keys("w", &["x"]);
    let s = t.wait_for("w", "the filter", |s| {
        s.contains(" new · 21 rows · outside only ")
    });
    assert!(distances(&s).iter().all(|&d| d > 0.0), "{s}");
    assert_eq!(distances(&s).len(), 21, "every row in sight:\n{s}");
    // The view from straight above the base.
    t.keys("w", &["v"]);
    t.wait_for("w", "the base view", |s| {
        Tmux::status_line(s).contains("base Cr–Al–Fe³⁺")
    });
    t.keys("w", &["d"]);
    t.wait_for("w", "the diagrams", |s| {
        s.contains("diagrams") && s.contains("Mg#") && s.contains("Fe3#")
    });
    t.keys("w", &["!"]);
    let s = t.wait_for("w", "the skipped rows", |s| s.contains(" 46 skipped rows "));
    assert!(s.contains("new.csv") && s.contains("reason"), "{s}");
    t.keys("w", &["c"]);
    t.wait_for("w", "the CSV", |s| {
        s.contains("prismview-0001.csv (174 rows)")
    });
    t.keys("w", &["C"]);
    t.wait_for("w", "the camera", |s| s.contains("prismview-0001.json"));
    t.keys("w", &["s"]);
    t.wait_for("w", "the PNG", |s| {
        s.contains("prismview-0001.png (320×240)")
    });
    t.keys("w", &["q"]);
    t.wait_dead("w", Duration::from_secs(10));
    assert!(t.left_alternate_screen("w"));

    // The CSV is what `classify --out` writes for the same files.
    let mut classify = vec!["classify"];
    classify.extend(args);
    classify.extend(["--out", "classified.csv"]);
    let run = |argv: &[&str]| {
        let out = Command::new(BIN)
            .args(argv)
            .current_dir(t.dir())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&classify);
    let read = |name: &str| std::fs::read(t.dir().join(name)).unwrap();
    assert_eq!(read("prismview-0001.csv"), read("classified.csv"));
    // `render --camera` of the JSON draws the PNG that `s` saved, pixel for pixel.
    let mut render = vec!["render"];
    render.extend(args);
    render.extend(["--camera", "prismview-0001.json", "--out", "rendered.png"]);
    run(&render);
    // Both are written by the same encoder, so the same pixels give the same bytes.
    assert_eq!(png_size(&t.dir().join("prismview-0001.png")), (320, 240));
    assert!(
        read("prismview-0001.png") == read("rendered.png"),
        "render --camera differs from the saved PNG"
    );
}

/// Inside tmux, `auto` probes only with what tmux answers itself: the kitty query (an APC
/// string, which tmux takes as a pane title) is not sent, so the title is what it was.
#[test]
fn inside_tmux_the_probe_leaves_the_pane_title_alone() {
    let Some(t) = Tmux::new("title") else { return };
    t.start("p", &[]);
    t.wait_for("p", "the status line", |s| s.contains(" physical "));
    let host = t.display("p", "#{host}");
    t.keys("p", &["q"]);
    t.wait_dead("p", Duration::from_secs(10));
    assert_eq!(t.display("p", "#{pane_title}"), host);
}

/// Whether the tmux here may have been built with sixel (3.4 and later; `tmux -V` says
/// `tmux 3.3a`, `tmux next-3.5`, `tmux master`): an older one never has it.
fn may_have_sixel() -> bool {
    let out = Command::new("tmux").arg("-V").output().unwrap();
    let version = String::from_utf8_lossy(&out.stdout);
    let number: String = (version
        .trim_start_matches(|c: char| !c.is_ascii_digit())
        .chars())
    .take_while(|c| c.is_ascii_digit() || *c == '.')
    .collect();
    let mut parts = number.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    let (major, minor) = (parts.next(), parts.next().unwrap_or(0));
    major.is_none_or(|major| (major, minor) >= (3, 4))
}

/// Image protocols tmux cannot pass on (kitty never, sixel where tmux does not say it has
/// it) fall back to half blocks with a note, instead of a blank picture.
#[test]
fn image_protocols_tmux_cannot_show_fall_back_to_half_blocks() {
    let Some(t) = Tmux::new("images") else { return };
    for graphics in ["kitty", "sixel"] {
        t.start(graphics, &["--graphics", graphics]);
        let s = t.wait_for(graphics, "the first picture", |s| {
            Tmux::status_line(s).contains(" ms │")
        });
        if graphics == "sixel" && may_have_sixel() && !s.contains("tmux") {
            // This tmux has sixel: it draws it, and nothing falls back.
            t.keys(graphics, &["q"]);
            continue;
        }
        assert!(
            s.contains('▀'),
            "{graphics}: half blocks fill the view:\n{s}"
        );
        assert!(
            Tmux::status_line(&s).contains(&format!("{graphics} does not pass through tmux")),
            "{s}"
        );
        assert!(Tmux::status_line(&s).contains("halfblock"), "{s}");
        t.keys(graphics, &["q"]);
        t.wait_dead(graphics, Duration::from_secs(10));
    }
}

/// A key's escape sequence split by the link (Esc alone, the rest 10 ms later) is still the
/// key; an Esc with nothing after it quits once the wait for the rest is over.
#[test]
fn an_escape_sequence_split_in_two_is_one_key() {
    let Some(t) = Tmux::new("escape") else { return };
    t.start("e", &["--graphics", "halfblock"]);
    t.wait_for("e", "the status line", |s| s.contains("yaw 30° pitch 20°"));
    let split = [
        "send-keys",
        "-t",
        "e",
        "Escape",
        ";",
        "run-shell",
        "sleep 0.01",
        ";",
        "send-keys",
        "-t",
        "e",
        "-l",
        "[D",
    ];
    assert!(t.tmux(&split).status.success());
    t.wait_for("e", "the turn", |s| s.contains("yaw 35° pitch 20°"));
    assert_eq!(t.display("e", "#{pane_dead}"), "0", "Esc [D quit the view");
    t.keys("e", &["Escape"]);
    t.wait_dead("e", Duration::from_secs(10));
    assert!(t.left_alternate_screen("e"));
}
