//! A ratatui backend that writes cells with the fewest bytes and little formatting work: the
//! view changes almost every cell of the screen while it turns, and over a slow link every
//! byte shows.
//!
//! Against crossterm's backend it (a) sets only the colour that changed, not both; (b) leaves
//! the foreground alone for a plain space, which shows none; (c) formats escape sequences by
//! hand into one buffer and writes it once. Everything else is crossterm's.
//!
//! Modifiers are written as SGR codes; underline colours are not (the app sets none).

use std::io::{self, Write};

use ratatui::backend::{Backend, ClearType, CrosstermBackend, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};
use ratatui::style::{Color, Modifier};

/// Crossterm's backend with a lean `draw`.
pub struct LeanBackend<W: Write> {
    inner: CrosstermBackend<W>,
    out: Vec<u8>,
}

impl<W: Write> LeanBackend<W> {
    pub fn new(writer: W) -> Self {
        LeanBackend {
            inner: CrosstermBackend::new(writer),
            out: Vec::new(),
        }
    }
}

impl<W: Write> Write for LeanBackend<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        Write::flush(&mut self.inner)
    }
}

/// Modifiers with their SGR codes.
const MODIFIER_CODES: [(Modifier, u8); 9] = [
    (Modifier::BOLD, 1),
    (Modifier::DIM, 2),
    (Modifier::ITALIC, 3),
    (Modifier::UNDERLINED, 4),
    (Modifier::SLOW_BLINK, 5),
    (Modifier::RAPID_BLINK, 6),
    (Modifier::REVERSED, 7),
    (Modifier::HIDDEN, 8),
    (Modifier::CROSSED_OUT, 9),
];

/// Decimal digits of 0–255, right-aligned in three bytes, with their count.
const DIGITS: [([u8; 3], u8); 256] = {
    let mut t = [([0u8; 3], 0u8); 256];
    let mut n = 0;
    while n < 256 {
        let d = [
            b'0' + (n / 100) as u8,
            b'0' + (n / 10 % 10) as u8,
            b'0' + (n % 10) as u8,
        ];
        t[n] = (
            d,
            if n >= 100 {
                3
            } else if n >= 10 {
                2
            } else {
                1
            },
        );
        n += 1;
    }
    t
};

#[inline]
fn push_u16(out: &mut Vec<u8>, n: u16) {
    if n < 256 {
        let (d, len) = &DIGITS[n as usize];
        out.extend_from_slice(&d[3 - *len as usize..]);
    } else {
        push_u16(out, n / 10);
        out.push(b'0' + (n % 10) as u8);
    }
}

/// The SGR parameters of a colour; `base` 38 (foreground) or 48 (background).
fn push_color(out: &mut Vec<u8>, base: u16, c: Color) {
    let index = match c {
        Color::Reset => return push_u16(out, base + 1),
        Color::Rgb(r, g, b) => {
            push_u16(out, base);
            for v in [2, r, g, b] {
                out.push(b';');
                push_u16(out, v as u16);
            }
            return;
        }
        Color::Indexed(i) => i,
        Color::Black => 0,
        Color::Red => 1,
        Color::Green => 2,
        Color::Yellow => 3,
        Color::Blue => 4,
        Color::Magenta => 5,
        Color::Cyan => 6,
        Color::Gray => 7,
        Color::DarkGray => 8,
        Color::LightRed => 9,
        Color::LightGreen => 10,
        Color::LightYellow => 11,
        Color::LightBlue => 12,
        Color::LightMagenta => 13,
        Color::LightCyan => 14,
        Color::White => 15,
    };
    push_u16(out, base);
    out.extend_from_slice(b";5;");
    push_u16(out, index as u16);
}

/// Whether a cell shows nothing of its foreground.
fn blank(cell: &Cell) -> bool {
    cell.symbol() == " "
        && !cell
            .modifier
            .intersects(Modifier::UNDERLINED | Modifier::REVERSED | Modifier::CROSSED_OUT)
}

/// One SGR sequence being written: `ESC [` before the first parameter, `;` between, `m` at
/// the end (nothing at all without parameters).
struct Sgr {
    started: bool,
}

impl Sgr {
    fn next(&mut self, out: &mut Vec<u8>) {
        let s: &[u8] = if self.started { b";" } else { b"\x1b[" };
        out.extend_from_slice(s);
        self.started = true;
    }

    fn end(self, out: &mut Vec<u8>) {
        if self.started {
            out.push(b'm');
        }
    }
}

/// The escape sequences for `content`, appended to `out`; the terminal's attributes are reset
/// at the end, as they are assumed to be at the start.
pub fn encode_cells<'a>(out: &mut Vec<u8>, content: impl Iterator<Item = (u16, u16, &'a Cell)>) {
    let (mut fg, mut bg) = (Color::Reset, Color::Reset);
    let mut modifier = Modifier::empty();
    let mut last: Option<(u16, u16)> = None;
    for (x, y, cell) in content {
        if !matches!(last, Some((lx, ly)) if ly == y && lx + 1 == x) {
            out.extend_from_slice(b"\x1b[");
            push_u16(out, y.saturating_add(1));
            out.push(b';');
            push_u16(out, x.saturating_add(1));
            out.push(b'H');
        }
        last = Some((x, y));
        let mut sgr = Sgr { started: false };
        if cell.modifier != modifier {
            if !(modifier - cell.modifier).is_empty() {
                // Removing an attribute: reset all, then set what stays.
                sgr.next(out);
                out.push(b'0');
                (fg, bg, modifier) = (Color::Reset, Color::Reset, Modifier::empty());
            }
            for (m, code) in MODIFIER_CODES {
                if cell.modifier.contains(m) && !modifier.contains(m) {
                    sgr.next(out);
                    push_u16(out, code as u16);
                }
            }
            modifier = cell.modifier;
        }
        if fg != cell.fg && !blank(cell) {
            sgr.next(out);
            push_color(out, 38, cell.fg);
            fg = cell.fg;
        }
        if bg != cell.bg {
            sgr.next(out);
            push_color(out, 48, cell.bg);
            bg = cell.bg;
        }
        sgr.end(out);
        out.extend_from_slice(cell.symbol().as_bytes());
    }
    out.extend_from_slice(b"\x1b[0m");
}

impl<W: Write> Backend for LeanBackend<W> {
    type Error = io::Error;

    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        self.out.clear();
        encode_cells(&mut self.out, content);
        self.inner.write_all(&self.out)
    }

    fn append_lines(&mut self, n: u16) -> io::Result<()> {
        self.inner.append_lines(n)
    }
    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }
    fn show_cursor(&mut self) -> io::Result<()> {
        self.inner.show_cursor()
    }
    fn get_cursor_position(&mut self) -> io::Result<Position> {
        self.inner.get_cursor_position()
    }
    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.inner.set_cursor_position(position)
    }
    fn clear(&mut self) -> io::Result<()> {
        self.inner.clear()
    }
    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.inner.clear_region(clear_type)
    }
    fn size(&self) -> io::Result<Size> {
        self.inner.size()
    }
    fn window_size(&mut self) -> io::Result<WindowSize> {
        self.inner.window_size()
    }
    fn flush(&mut self) -> io::Result<()> {
        Backend::flush(&mut self.inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(symbol: &str, fg: Color, bg: Color, modifier: Modifier) -> Cell {
        let mut c = Cell::new("x");
        c.set_symbol(symbol);
        c.fg = fg;
        c.bg = bg;
        c.modifier = modifier;
        c
    }

    fn encode(cells: &[(u16, u16, Cell)]) -> String {
        let mut out = Vec::new();
        encode_cells(&mut out, cells.iter().map(|(x, y, c)| (*x, *y, c)));
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn only_changed_colours_are_sent() {
        let none = Modifier::empty();
        let red = Color::Rgb(255, 0, 0);
        let s = encode(&[
            (0, 0, cell("▀", red, Color::Indexed(17), none)),
            (1, 0, cell("▀", red, Color::Indexed(18), none)),
            (2, 0, cell(" ", Color::Blue, Color::Indexed(18), none)),
            (5, 2, cell("a", Color::Blue, Color::Reset, none)),
        ]);
        assert_eq!(
            s,
            "\x1b[1;1H\x1b[38;2;255;0;0;48;5;17m▀\x1b[48;5;18m▀ \x1b[3;6H\x1b[38;5;4;49ma\x1b[0m"
        );
    }

    #[test]
    fn numbers() {
        for n in [0u16, 7, 10, 99, 100, 255, 256, 999, 1000, 65535] {
            let mut v = Vec::new();
            push_u16(&mut v, n);
            assert_eq!(String::from_utf8(v).unwrap(), n.to_string());
        }
    }

    #[test]
    fn removing_a_modifier_resets_and_restores() {
        let s = encode(&[
            (0, 0, cell("a", Color::Red, Color::Reset, Modifier::BOLD)),
            (
                1,
                0,
                cell(
                    "b",
                    Color::Red,
                    Color::Reset,
                    Modifier::BOLD | Modifier::ITALIC,
                ),
            ),
            (2, 0, cell("c", Color::Red, Color::Reset, Modifier::ITALIC)),
        ]);
        assert_eq!(
            s,
            "\x1b[1;1H\x1b[1;38;5;1ma\x1b[3mb\x1b[0;3;38;5;1mc\x1b[0m"
        );
    }
}
