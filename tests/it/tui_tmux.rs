//! End to end in tmux: the real binary on the embedded demo scene in a detached 120×40
//! session, driven by keys, read back with capture-pane; the terminal must leave the alternate
//! screen after `q`, SIGTERM and SIGHUP, also while the background still tessellates. Every
//! wait polls the screen (generous limits, for a loaded machine). Skipped (with a message)
//! when tmux is not installed, except in CI (`CI` set), where that fails.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common::png_size;
use crate::common::skip_without;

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
