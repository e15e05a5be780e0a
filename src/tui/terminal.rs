//! Taking the terminal over and giving it back, whatever happens: on quit (the [`Session`] is
//! dropped), on panic (a hook restores before the message is printed), and on SIGTERM, SIGHUP
//! (a dropped SSH session) and SIGINT (flags the event loop checks; it then returns and the
//! session is dropped). Should the loop not get there within [`SIGNAL_GRACE`] (a terminal that
//! hung up leaves crossterm's input poll spinning on end of file, and a write to a stalled link
//! blocks), a watchdog thread restores what it can and ends the process.

use std::io::{self, Stdout, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Once};
use std::time::Duration;

use crossterm::cursor::{Hide, Show};
use crossterm::execute;
use crossterm::terminal::{
    disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen,
};
use ratatui::Terminal;

use super::backend::LeanBackend;

/// Whether the terminal is ours (raw mode, maybe the alternate screen) and must be restored.
static ACTIVE: AtomicBool = AtomicBool::new(false);
/// Whether the restore that took `ACTIVE` has written everything (true while nothing is ours).
static RESTORED: AtomicBool = AtomicBool::new(true);
/// How long a thread that finds another restoring waits for it before going on (to exit).
const RESTORE_WAIT: Duration = Duration::from_millis(500);

/// Mouse reports for presses, releases and motion with a button held (1000, 1002), in the SGR
/// encoding (1006). Not 1003: reports of every motion would flood a slow link.
const MOUSE_ON: &[u8] = b"\x1b[?1000h\x1b[?1002h\x1b[?1006h";
const MOUSE_OFF: &[u8] = b"\x1b[?1006l\x1b[?1002l\x1b[?1000l";

/// The terminal in raw mode; dropping it restores the terminal.
pub struct Session {
    _owned: (),
}

impl Session {
    /// Raw mode (the probe needs it), with the panic hook installed first.
    pub fn start() -> io::Result<Session> {
        install_panic_hook();
        enable_raw_mode()?;
        RESTORED.store(false, Ordering::SeqCst);
        ACTIVE.store(true, Ordering::SeqCst);
        Ok(Session { _owned: () })
    }

    /// The alternate screen, hidden cursor and mouse reports, and a ratatui terminal on it.
    pub fn enter_screen(&self) -> io::Result<Terminal<LeanBackend<Stdout>>> {
        let mut out = io::stdout();
        execute!(out, EnterAlternateScreen, Hide)?;
        out.write_all(MOUSE_ON)?;
        out.flush()?;
        Terminal::new(LeanBackend::new(io::stdout()))
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        restore();
    }
}

/// Gives the terminal back: mouse reports off, cursor shown, main screen, cooked mode. Safe to
/// call more than once and from the panic hook; errors are ignored (after SIGHUP there is no
/// terminal to write to).
///
/// One caller restores; another that comes meanwhile waits (up to half a second) until it
/// has written everything. Otherwise the main thread, finding the watchdog at work (it may be
/// waiting for the stdout lock a frame held), could return and end the process before the
/// main screen is back.
pub fn restore() {
    if ACTIVE.swap(false, Ordering::SeqCst) {
        let mut out = io::stdout();
        let _ = out.write_all(MOUSE_OFF);
        let _ = execute!(out, Show, LeaveAlternateScreen);
        let _ = out.flush();
        let _ = disable_raw_mode();
        RESTORED.store(true, Ordering::SeqCst);
    } else {
        let start = std::time::Instant::now();
        while !RESTORED.load(Ordering::SeqCst) && start.elapsed() < RESTORE_WAIT {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore();
            previous(info);
        }));
    });
}

/// How long the event loop has to end the app after a signal before the watchdog does.
pub const SIGNAL_GRACE: Duration = Duration::from_secs(1);

/// The signals that end the app, caught into flags while it lives (their handlers, and the
/// watchdog, are removed when it is dropped).
pub struct Signals {
    flags: Vec<(&'static str, Arc<AtomicBool>)>,
    ids: Vec<signal_hook::SigId>,
    watchdog: Option<signal_hook::iterator::Handle>,
}

impl Drop for Signals {
    fn drop(&mut self) {
        for id in self.ids.drain(..) {
            signal_hook::low_level::unregister(id);
        }
        if let Some(handle) = self.watchdog.take() {
            handle.close();
        }
    }
}

impl Signals {
    pub fn register() -> io::Result<Signals> {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        const CAUGHT: [(&str, i32); 3] =
            [("SIGTERM", SIGTERM), ("SIGHUP", SIGHUP), ("SIGINT", SIGINT)];
        let mut signals = Signals {
            flags: Vec::new(),
            ids: Vec::new(),
            watchdog: None,
        };
        for (name, sig) in CAUGHT {
            let flag = Arc::new(AtomicBool::new(false));
            signals
                .ids
                .push(signal_hook::flag::register(sig, flag.clone())?);
            signals.flags.push((name, flag));
        }
        let mut caught = signal_hook::iterator::Signals::new(CAUGHT.map(|(_, s)| s))?;
        signals.watchdog = Some(caught.handle());
        std::thread::Builder::new()
            .name("prismview-signals".into())
            .spawn(move || {
                if let Some(sig) = caught.forever().next() {
                    std::thread::sleep(SIGNAL_GRACE);
                    restore();
                    crate::io::output::remove_temporaries();
                    let name = CAUGHT
                        .iter()
                        .find(|c| c.1 == sig)
                        .map_or("a signal", |c| c.0);
                    // Not `eprintln!`: it panics when the terminal has gone.
                    let _ = writeln!(io::stderr(), "prismview: stopped by {name}");
                    std::process::exit(1);
                }
            })?;
        Ok(signals)
    }

    /// The name of a signal that arrived, if any.
    pub fn caught(&self) -> Option<&'static str> {
        self.flags
            .iter()
            .find(|(_, f)| f.load(Ordering::SeqCst))
            .map(|(n, _)| *n)
    }
}
