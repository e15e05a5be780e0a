//! Events from the terminal, with an Esc that waits for the rest of its sequence.
//!
//! crossterm decides that an ESC byte is the Esc key when nothing follows it in the same read.
//! Over a slow link (SSH, tmux) the rest of an arrow's `ESC [ D` can come a few milliseconds
//! later, and would then be Esc (quit) followed by the keys `[` and `D`. So a lone Esc waits
//! up to [`ESC_WAIT`] for more: if what follows is the tail of a cursor-key sequence (`[D`,
//! `OD`, `[1;5D`, …), the events are that key; otherwise Esc, then what followed, in order.

use std::collections::VecDeque;
use std::io;
use std::time::{Duration, Instant};

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// How long a lone Esc waits for the rest of a sequence: longer than a link's jitter between
/// two halves of one write, short enough not to be felt on Esc itself.
pub const ESC_WAIT: Duration = Duration::from_millis(40);

/// The longest tail looked for after an Esc (`[1;10D`).
const MAX_TAIL: usize = 8;

/// The terminal's events, a lone Esc joined with the rest of its sequence.
#[derive(Default)]
pub struct Input {
    /// Events read while waiting after an Esc that were not part of a sequence.
    pending: VecDeque<Event>,
}

impl Input {
    /// Whether an event is ready, waiting up to `timeout` for the terminal.
    pub fn poll(&mut self, timeout: Duration) -> io::Result<bool> {
        if !self.pending.is_empty() {
            return Ok(true);
        }
        event::poll(timeout)
    }

    /// The next event (blocking).
    pub fn read(&mut self) -> io::Result<Event> {
        if let Some(e) = self.pending.pop_front() {
            return Ok(e);
        }
        let e = event::read()?;
        if !is_lone_esc(&e) {
            return Ok(e);
        }
        let deadline = Instant::now() + ESC_WAIT;
        let mut tail = String::new();
        let mut after = Vec::new();
        while tail.len() < MAX_TAIL
            && event::poll(deadline.saturating_duration_since(Instant::now()))?
        {
            let next = event::read()?;
            let c = plain_char(&next);
            after.push(next);
            let Some(c) = c else { break };
            tail.push(c);
            if let Some(key) = sequence_key(&tail) {
                return Ok(Event::Key(key));
            }
            if !sequence_prefix(&tail) {
                break;
            }
        }
        self.pending.extend(after);
        Ok(e)
    }
}

fn is_lone_esc(e: &Event) -> bool {
    matches!(e, Event::Key(k) if k.code == KeyCode::Esc && k.modifiers.is_empty() && k.kind == KeyEventKind::Press)
}

fn plain_char(e: &Event) -> Option<char> {
    match e {
        Event::Key(KeyEvent {
            code: KeyCode::Char(c),
            modifiers,
            kind: KeyEventKind::Press,
            ..
        }) if (*modifiers - KeyModifiers::SHIFT).is_empty() => Some(*c),
        _ => None,
    }
}

/// Whether `tail` may still grow into a cursor-key sequence: `[` or `O`, then digits and `;`.
fn sequence_prefix(tail: &str) -> bool {
    let mut chars = tail.chars();
    matches!(chars.next(), Some('[' | 'O')) && chars.all(|c| c.is_ascii_digit() || c == ';')
}

/// The key whose sequence ends in `tail` (after the ESC): `[X` or `OX` for X in A–D, H, F,
/// or `[1;mX` with the modifier code m (1 + shift 1, alt 2, ctrl 4).
fn sequence_key(tail: &str) -> Option<KeyEvent> {
    let last = tail.chars().last()?;
    let code = match last {
        'A' => KeyCode::Up,
        'B' => KeyCode::Down,
        'C' => KeyCode::Right,
        'D' => KeyCode::Left,
        'H' => KeyCode::Home,
        'F' => KeyCode::End,
        _ => return None,
    };
    let body = &tail[..tail.len() - 1];
    if !sequence_prefix(body) {
        return None;
    }
    let params = &body[1..];
    let modifiers = match params.split_once(';') {
        None if params.is_empty() || params == "1" => KeyModifiers::NONE,
        Some(("1", m)) if !body.starts_with('O') => {
            let bits = m.parse::<u8>().ok()?.checked_sub(1)?;
            let mut mods = KeyModifiers::NONE;
            for (bit, m) in [
                (1, KeyModifiers::SHIFT),
                (2, KeyModifiers::ALT),
                (4, KeyModifiers::CONTROL),
            ] {
                if bits & bit != 0 {
                    mods |= m;
                }
            }
            mods
        }
        _ => return None,
    };
    Some(KeyEvent::new(code, modifiers))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cursor_sequences_are_their_keys() {
        assert_eq!(
            sequence_key("[D"),
            Some(KeyEvent::new(KeyCode::Left, KeyModifiers::NONE))
        );
        assert_eq!(
            sequence_key("OA"),
            Some(KeyEvent::new(KeyCode::Up, KeyModifiers::NONE))
        );
        assert_eq!(
            sequence_key("[1;5C"),
            Some(KeyEvent::new(KeyCode::Right, KeyModifiers::CONTROL))
        );
        for not_a_key in ["[", "D", "x[D", "[2;5D", "O1;5D", "[1;xD", "[1;0D"] {
            assert_eq!(sequence_key(not_a_key), None, "{not_a_key}");
        }
        assert!(sequence_prefix("[1;") && sequence_prefix("O") && !sequence_prefix("[x"));
    }
}
