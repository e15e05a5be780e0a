//! What the terminal can show: graphics protocol, colour depth and cell size in pixels.
//!
//! `auto` sends one probe — a kitty graphics query, a cell-size report request (`CSI 16 t`)
//! and the primary device attributes request (`CSI c`), which every terminal answers, last —
//! and reads the answers for at most [`PROBE_TIMEOUT`]. Terminals answer in order, so the
//! device attributes mark the end: a `4` among them means sixel. When nothing comes back in
//! time (a slow link), the environment decides: TERM, COLORTERM, TERM_PROGRAM and TMUX
//! (inside tmux the kitty protocol does not pass). The fallback is `halfblock`.
//!
//! Inside tmux the kitty query is not sent: tmux does not pass it on, and takes the APC
//! string for a pane title (`Gi=31,…` would stay as the title after the app quits). The cell
//! size and device attributes, which tmux answers itself, are still asked for.
//!
//! Inside tmux an image protocol is used only where tmux passes it: sixel when tmux's own
//! device attributes say so (tmux ≥ 3.4 built with sixel), kitty never (its APC strings
//! would need tmux's DCS passthrough wrapping, which the encoders do not write). A sixel or
//! kitty asked for there (`--graphics`) falls back to half blocks with a [`Capabilities`]
//! notice for the status line, instead of a blank picture; `g` does not offer them.

use std::time::Duration;

use super::encode::{ColorDepth, Graphics};

/// Longest wait for the probe's answers.
pub const PROBE_TIMEOUT: Duration = Duration::from_millis(100);

/// The kitty query (a 1×1 image that is checked, not stored), then `CSI 16 t`, then `CSI c`.
pub const PROBE_QUERY: &[u8] = b"\x1b_Gi=31,s=1,v=1,a=q,t=d,f=24;AAAA\x1b\\\x1b[16t\x1b[c";
/// [`PROBE_QUERY`] without the kitty query, for inside tmux.
pub const TMUX_PROBE_QUERY: &[u8] = b"\x1b[16t\x1b[c";

/// The probe to send: [`TMUX_PROBE_QUERY`] inside tmux, else [`PROBE_QUERY`].
pub fn probe_query(env: &EnvHints) -> &'static [u8] {
    if env.in_tmux {
        TMUX_PROBE_QUERY
    } else {
        PROBE_QUERY
    }
}

/// `--graphics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GraphicsChoice {
    /// Probe the terminal; half blocks when nothing better answers.
    #[default]
    Auto,
    /// `▀` with foreground and background colours, 1×2 pixels a cell: any terminal.
    Halfblock,
    /// Unicode 13 sextants, 2×3 pixels a cell: needs a font that has them.
    Sextant,
    /// DEC sixel graphics (foot, mlterm, WezTerm, xterm -ti vt340; inside tmux only where
    /// tmux says it has sixel, ≥ 3.4, else half blocks with a notice).
    Sixel,
    /// The kitty graphics protocol (kitty, Ghostty, WezTerm; inside tmux half blocks with a
    /// notice).
    Kitty,
}

/// `--color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorChoice {
    /// Truecolor when the environment or the probe says so, else 256 colours.
    #[default]
    Auto,
    /// 24-bit colour.
    Truecolor,
    /// The xterm 256-colour palette (slower links, older terminals).
    Ansi256,
}

/// The environment variables that hint at the terminal.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct EnvHints {
    pub term: String,
    pub colorterm: String,
    pub term_program: String,
    pub in_tmux: bool,
    pub kitty_window: bool,
}

impl EnvHints {
    pub fn from_env() -> Self {
        let var = |k: &str| std::env::var(k).unwrap_or_default();
        EnvHints {
            term: var("TERM"),
            colorterm: var("COLORTERM"),
            term_program: var("TERM_PROGRAM"),
            in_tmux: std::env::var_os("TMUX").is_some(),
            kitty_window: std::env::var_os("KITTY_WINDOW_ID").is_some(),
        }
    }

    fn kitty_like(&self) -> bool {
        !self.in_tmux
            && (self.kitty_window
                || self.term.contains("kitty")
                || self.term.contains("ghostty")
                || self.term_program.eq_ignore_ascii_case("ghostty"))
    }

    fn sixel_like(&self) -> bool {
        ["foot", "mlterm", "contour", "yaft", "sixel"]
            .iter()
            .any(|t| self.term.contains(t))
            || self.term_program == "WezTerm"
    }

    fn truecolor(&self) -> bool {
        let ct = self.colorterm.to_ascii_lowercase();
        ct == "truecolor"
            || ct == "24bit"
            || self.term.ends_with("-direct")
            || [
                "kitty",
                "ghostty",
                "alacritty",
                "foot",
                "wezterm",
                "contour",
            ]
            .iter()
            .any(|t| self.term.contains(t))
            || ["iTerm.app", "WezTerm", "vscode", "ghostty", "Hyper"]
                .contains(&self.term_program.as_str())
    }
}

/// What the probe's answers said.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ProbeReply {
    /// The device attributes arrived (so every earlier answer did too).
    pub complete: bool,
    pub sixel: bool,
    pub kitty: bool,
    /// Cell size in pixels (width, height) from `CSI 6 ; h ; w t`.
    pub cell_px: Option<(u16, u16)>,
}

/// Reads the answers in `bytes` (anything else, such as typed keys, is skipped).
pub fn parse_reply(bytes: &[u8]) -> ProbeReply {
    let mut reply = ProbeReply::default();
    let mut i = 0;
    while i < bytes.len() {
        let rest = &bytes[i..];
        if let Some(body) = rest.strip_prefix(b"\x1b_G") {
            let end = find(body, b"\x1b\\").unwrap_or(body.len());
            let text = &body[..end];
            if text.starts_with(b"i=31") && text.ends_with(b";OK") {
                reply.kitty = true;
            }
            i += 3 + end;
        } else if let Some(body) = rest.strip_prefix(b"\x1b[") {
            let end = body
                .iter()
                .position(|b| b.is_ascii_alphabetic())
                .unwrap_or(body.len());
            let params = &body[..end];
            match body.get(end) {
                Some(b'c') if params.first() == Some(&b'?') => {
                    reply.complete = true;
                    reply.sixel = numbers(&params[1..]).any(|n| n == 4);
                }
                Some(b't') => {
                    let n: Vec<u32> = numbers(params).collect();
                    if let [6, h, w] = n[..] {
                        if (1..=1024).contains(&w) && (1..=1024).contains(&h) {
                            reply.cell_px = Some((w as u16, h as u16));
                        }
                    }
                }
                _ => {}
            }
            i += 2 + end;
        } else {
            i += 1;
        }
    }
    reply
}

fn numbers(params: &[u8]) -> impl Iterator<Item = u32> + '_ {
    params
        .split(|&b| b == b';')
        .filter_map(|p| std::str::from_utf8(p).ok()?.parse().ok())
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// What the app will use.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Capabilities {
    pub graphics: Graphics,
    /// What `g` cycles through: the cell encoders always, the image protocols when detected
    /// or asked for.
    pub available: Vec<Graphics>,
    pub color: ColorDepth,
    /// Cell size in pixels (width, height); a guess of 8×16 when unknown, small enough that
    /// an image never spills over the status line.
    pub cell_px: (u16, u16),
    /// Why the graphics asked for are not used (`kitty does not pass through tmux:
    /// halfblock`), for the status line.
    pub notice: Option<String>,
}

/// Whether [`decide`] needs the probe: for `auto`, or for an image protocol whose cell size
/// the OS did not report or that tmux may not pass (its device attributes say).
pub fn needs_probe(graphics: GraphicsChoice, cell_px_known: bool, env: &EnvHints) -> bool {
    graphics == GraphicsChoice::Auto
        || (matches!(graphics, GraphicsChoice::Sixel | GraphicsChoice::Kitty)
            && (!cell_px_known || env.in_tmux))
}

/// Decides from the choices, the environment, the probe (if sent) and the cell size the OS
/// reported (if any).
pub fn decide(
    graphics: GraphicsChoice,
    color: ColorChoice,
    env: &EnvHints,
    reply: Option<&ProbeReply>,
    os_cell_px: Option<(u16, u16)>,
) -> Capabilities {
    let answered = reply.filter(|r| r.complete);
    let kitty = match answered {
        Some(r) => r.kitty && !env.in_tmux,
        None => env.kitty_like(),
    };
    // Inside tmux the answer is tmux's own; without one, TERM names tmux, not the terminal.
    let sixel = match answered {
        Some(r) => r.sixel,
        None => !env.in_tmux && env.sixel_like(),
    };
    let asked = match graphics {
        GraphicsChoice::Auto if kitty => Graphics::Kitty,
        GraphicsChoice::Auto if sixel => Graphics::Sixel,
        GraphicsChoice::Auto | GraphicsChoice::Halfblock => Graphics::Halfblock,
        GraphicsChoice::Sextant => Graphics::Sextant,
        GraphicsChoice::Sixel => Graphics::Sixel,
        GraphicsChoice::Kitty => Graphics::Kitty,
    };
    let blocked_by_tmux = env.in_tmux
        && ((asked == Graphics::Sixel && !sixel) || (asked == Graphics::Kitty && !kitty));
    let chosen = if blocked_by_tmux {
        Graphics::Halfblock
    } else {
        asked
    };
    let notice = blocked_by_tmux.then(|| {
        format!(
            "{} does not pass through tmux: {}",
            asked.name(),
            chosen.name()
        )
    });
    let available = Graphics::ALL
        .into_iter()
        .filter(|&g| {
            g.is_cells()
                || g == chosen
                || (g == Graphics::Sixel && sixel)
                || (g == Graphics::Kitty && kitty)
        })
        .collect();
    let color = match color {
        ColorChoice::Truecolor => ColorDepth::Truecolor,
        ColorChoice::Ansi256 => ColorDepth::Ansi256,
        ColorChoice::Auto if env.truecolor() || kitty => ColorDepth::Truecolor,
        ColorChoice::Auto => ColorDepth::Ansi256,
    };
    let cell_px = os_cell_px
        .or(reply.and_then(|r| r.cell_px))
        .unwrap_or((8, 16));
    Capabilities {
        graphics: chosen,
        available,
        color,
        cell_px,
        notice,
    }
}

/// Sends `query` ([`probe_query`]) and collects the answers until the device attributes
/// arrive or `timeout` passes. The terminal must be in raw mode.
#[cfg(unix)]
pub fn probe(query: &[u8], timeout: Duration) -> std::io::Result<ProbeReply> {
    use std::io::{IsTerminal, Write};
    use std::os::fd::{AsFd, BorrowedFd};
    use std::time::Instant;

    use rustix::event::{poll, PollFd, PollFlags, Timespec};
    use rustix::io::Errno;

    // Read where crossterm will read: stdin when it is the terminal, else /dev/tty.
    let stdin = std::io::stdin();
    let tty;
    let fd: BorrowedFd<'_> = if stdin.is_terminal() {
        stdin.as_fd()
    } else {
        tty = std::fs::File::open("/dev/tty")?;
        tty.as_fd()
    };
    let mut out = std::io::stdout();
    out.write_all(query)?;
    out.flush()?;
    let deadline = Instant::now() + timeout;
    let mut bytes = Vec::with_capacity(256);
    let mut chunk = [0u8; 256];
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            break;
        }
        let wait = Timespec::try_from(left).unwrap_or(Timespec {
            tv_sec: i64::MAX,
            tv_nsec: 0,
        });
        match poll(&mut [PollFd::new(&fd, PollFlags::IN)], Some(&wait)) {
            Ok(0) => break,
            Ok(_) => {}
            Err(Errno::INTR) => continue,
            Err(e) => return Err(e.into()),
        }
        match rustix::io::read(fd, &mut chunk[..]) {
            Ok(0) | Err(_) => break,
            Ok(n) => bytes.extend_from_slice(&chunk[..n]),
        }
        if parse_reply(&bytes).complete {
            break;
        }
    }
    Ok(parse_reply(&bytes))
}

/// Without poll(2) there is no bounded read: the environment decides.
#[cfg(not(unix))]
pub fn probe(_query: &[u8], _timeout: Duration) -> std::io::Result<ProbeReply> {
    Ok(ProbeReply::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_tmux_the_probe_sends_no_kitty_query() {
        let tmux = EnvHints {
            in_tmux: true,
            ..EnvHints::default()
        };
        assert!(find(probe_query(&tmux), b"\x1b_G").is_none());
        assert!(probe_query(&tmux).ends_with(b"\x1b[c"));
        assert!(find(probe_query(&EnvHints::default()), b"\x1b_G").is_some());
    }

    #[test]
    fn replies_are_read_in_any_company() {
        let r = parse_reply(b"\x1b_Gi=31;OK\x1b\\\x1b[6;20;10t\x1b[?62;4;22c");
        assert_eq!(
            r,
            ProbeReply {
                complete: true,
                sixel: true,
                kitty: true,
                cell_px: Some((10, 20))
            }
        );
        let r = parse_reply(b"q\x1b[?1;2c");
        assert!(r.complete && !r.sixel && !r.kitty && r.cell_px.is_none());
        let r = parse_reply(b"\x1b_Gi=31;ENOTSUPPORTED:x\x1b\\\x1b[?64;14c");
        assert!(r.complete && !r.kitty && !r.sixel);
        assert!(!parse_reply(b"\x1b[6;20;10t").complete);
        assert_eq!(parse_reply(b"\x1b[").cell_px, None);
    }

    #[test]
    fn auto_prefers_kitty_then_sixel_then_half_blocks() {
        let env = EnvHints::default();
        let both = ProbeReply {
            complete: true,
            sixel: true,
            kitty: true,
            cell_px: Some((9, 18)),
        };
        let c = decide(
            GraphicsChoice::Auto,
            ColorChoice::Auto,
            &env,
            Some(&both),
            None,
        );
        assert_eq!(c.graphics, Graphics::Kitty);
        assert_eq!(c.available, Graphics::ALL.to_vec());
        assert_eq!((c.color, c.cell_px), (ColorDepth::Truecolor, (9, 18)));
        let tmux = EnvHints {
            in_tmux: true,
            ..env.clone()
        };
        let c = decide(
            GraphicsChoice::Auto,
            ColorChoice::Auto,
            &tmux,
            Some(&both),
            None,
        );
        assert_eq!(c.graphics, Graphics::Sixel);
        let plain = ProbeReply {
            complete: true,
            ..Default::default()
        };
        let c = decide(
            GraphicsChoice::Auto,
            ColorChoice::Auto,
            &env,
            Some(&plain),
            None,
        );
        assert_eq!(c.graphics, Graphics::Halfblock);
        assert_eq!(c.available, vec![Graphics::Halfblock, Graphics::Sextant]);
        assert_eq!((c.color, c.cell_px), (ColorDepth::Ansi256, (8, 16)));
    }

    #[test]
    fn without_an_answer_the_environment_decides() {
        let env = EnvHints {
            term: "xterm-kitty".into(),
            ..Default::default()
        };
        let c = decide(
            GraphicsChoice::Auto,
            ColorChoice::Auto,
            &env,
            None,
            Some((7, 15)),
        );
        assert_eq!(
            (c.graphics, c.color, c.cell_px),
            (Graphics::Kitty, ColorDepth::Truecolor, (7, 15))
        );
        let env = EnvHints {
            term: "xterm-256color".into(),
            colorterm: "truecolor".into(),
            ..Default::default()
        };
        let late = ProbeReply::default();
        let c = decide(
            GraphicsChoice::Auto,
            ColorChoice::Auto,
            &env,
            Some(&late),
            None,
        );
        assert_eq!(
            (c.graphics, c.color),
            (Graphics::Halfblock, ColorDepth::Truecolor)
        );
    }

    #[test]
    fn flags_override_detection() {
        let env = EnvHints {
            colorterm: "truecolor".into(),
            ..Default::default()
        };
        let c = decide(
            GraphicsChoice::Sixel,
            ColorChoice::Ansi256,
            &env,
            None,
            None,
        );
        assert_eq!(
            (c.graphics, c.color),
            (Graphics::Sixel, ColorDepth::Ansi256)
        );
        assert_eq!(
            c.available,
            vec![Graphics::Halfblock, Graphics::Sextant, Graphics::Sixel]
        );
        assert!(!needs_probe(GraphicsChoice::Sextant, false, &env));
        assert!(needs_probe(GraphicsChoice::Auto, true, &env));
        assert!(!needs_probe(GraphicsChoice::Sixel, true, &env));
    }

    #[test]
    fn inside_tmux_image_protocols_it_does_not_pass_fall_back_with_a_notice() {
        let tmux = EnvHints {
            in_tmux: true,
            term: "foot".into(),
            kitty_window: true,
            ..Default::default()
        };
        assert!(needs_probe(GraphicsChoice::Sixel, true, &tmux));
        // tmux 3.3 answers the device attributes without 4; a late answer says nothing.
        let no_sixel = ProbeReply {
            complete: true,
            ..Default::default()
        };
        for reply in [Some(&no_sixel), None] {
            for (choice, name) in [
                (GraphicsChoice::Kitty, "kitty"),
                (GraphicsChoice::Sixel, "sixel"),
            ] {
                let c = decide(choice, ColorChoice::Auto, &tmux, reply, Some((8, 16)));
                assert_eq!(c.graphics, Graphics::Halfblock, "{name}");
                assert_eq!(c.available, vec![Graphics::Halfblock, Graphics::Sextant]);
                assert_eq!(
                    c.notice.as_deref(),
                    Some(format!("{name} does not pass through tmux: halfblock").as_str())
                );
            }
        }
        // A tmux with sixel says so, and sixel is drawn; kitty still is not.
        let sixel = ProbeReply {
            sixel: true,
            ..no_sixel
        };
        let c = decide(
            GraphicsChoice::Sixel,
            ColorChoice::Auto,
            &tmux,
            Some(&sixel),
            None,
        );
        assert_eq!((c.graphics, c.notice), (Graphics::Sixel, None));
        let c = decide(
            GraphicsChoice::Kitty,
            ColorChoice::Auto,
            &tmux,
            Some(&sixel),
            None,
        );
        assert_eq!(c.graphics, Graphics::Halfblock);
        // Outside tmux what is asked for is used.
        let c = decide(
            GraphicsChoice::Kitty,
            ColorChoice::Auto,
            &EnvHints::default(),
            None,
            None,
        );
        assert_eq!((c.graphics, c.notice), (Graphics::Kitty, None));
    }
}
