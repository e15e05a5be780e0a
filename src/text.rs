//! Text made safe for a terminal, the one sanitizer of the crate: everything that reaches the
//! terminal from outside the program (CSV cells, solid and sample names, paths in messages,
//! clap's echo of a bad value) goes through [`safe_char`], so `ESC ] 0 ; …` in a file name
//! or `ESC [ 2 J` in a cell cannot retitle the window or clear the screen.
//!
//! Dropped: C0 controls (ESC, BEL, …), DEL, C1 controls (CSI U+009B, …), the bidirectional
//! controls that reorder what follows (U+202A–U+202E, U+2066–U+2069, U+200E, U+200F,
//! U+061C) and the zero-width no-break space (a stray byte-order mark). Tabs and carriage
//! returns become spaces, and line feeds too unless the text is a message of several lines.

use std::fmt;
use std::io::Write;

/// `c` as it may reach the terminal: `None` to drop it, a space for a tab, a carriage return
/// or (unless `keep_newline`) a line feed, else `c` itself.
///
/// # Guarantees
/// The result is never a character for which [`char::is_control`] holds, except `'\n'` when
/// `keep_newline`, and never a bidirectional control.
pub fn safe_char(c: char, keep_newline: bool) -> Option<char> {
    match c {
        '\n' if keep_newline => Some('\n'),
        '\t' | '\n' | '\r' => Some(' '),
        c if c.is_control() || is_bidi_or_invisible(c) => None,
        c => Some(c),
    }
}

fn is_bidi_or_invisible(c: char) -> bool {
    matches!(
        c,
        '\u{061C}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}'
    )
}

/// Appends the bytes `raw` to `out` as safe one-line text: invalid UTF-8 becomes U+FFFD,
/// then [`safe_char`].
pub fn sanitize_bytes(raw: &[u8], out: &mut String) {
    if raw.iter().all(|&b| (0x20..0x7f).contains(&b)) {
        // Printable ASCII, the common case: nothing to change.
        out.push_str(std::str::from_utf8(raw).unwrap_or_default());
        return;
    }
    for chunk in raw.utf8_chunks() {
        out.extend(chunk.valid().chars().filter_map(|c| safe_char(c, false)));
        if !chunk.invalid().is_empty() {
            out.push(char::REPLACEMENT_CHARACTER);
        }
    }
}

/// [`sanitize_bytes`] into a new string.
pub fn sanitized(raw: &[u8]) -> String {
    let mut s = String::new();
    sanitize_bytes(raw, &mut s);
    s
}

/// `text` as safe one-line text of at most `max_chars` characters, the last shown as `…`
/// when cut.
pub fn sanitize(text: &str, max_chars: usize) -> String {
    let mut out = String::with_capacity(text.len().min(4 * max_chars.min(1 << 20)));
    for (count, c) in text.chars().filter_map(|c| safe_char(c, false)).enumerate() {
        if count == max_chars {
            out.pop();
            out.push('…');
            break;
        }
        out.push(c);
    }
    out
}

/// `text` as a safe message: its lines kept, everything else as [`safe_char`] says.
pub fn message(text: &str) -> String {
    text.chars().filter_map(|c| safe_char(c, true)).collect()
}

/// Writes one message line to standard error, sanitized ([`message`]): the way every message
/// of the program reaches the terminal. A failing standard error is ignored (there is nowhere
/// left to say so).
pub fn eprintln(args: fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{}", message(&args.to_string()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_sequences_lose_their_escape() {
        assert_eq!(
            sanitize("a\x1b[2Jb\x1b]52;c;Zm9v\x07", 80),
            "a[2Jb]52;c;Zm9v"
        );
        assert_eq!(sanitize("x\u{9b}31m\u{7f}y", 80), "x31my");
        assert_eq!(sanitize("tab\there\nand\u{202e}rlo", 80), "tab here andrlo");
        assert_eq!(
            message("x\x1b]0;T\x07.csv:\n  line 2\r"),
            "x]0;T.csv:\n  line 2 "
        );
    }

    #[test]
    fn bytes_lose_control_and_bidi_characters() {
        let s = sanitized(b"Nor\x1b[31mil\x07sk\tA\r\nB \xc2\x9b\xe2\x80\xae end\xff");
        assert_eq!(s, "Nor[31milsk A  B  end\u{FFFD}");
        assert_eq!(sanitized(b"plain, ascii"), "plain, ascii");
        assert_eq!(sanitized("\u{FEFF}bom".as_bytes()), "bom");
    }

    #[test]
    fn long_text_is_cut_with_an_ellipsis() {
        assert_eq!(sanitize("abcdef", 4), "abc…");
        assert_eq!(sanitize("abcd", 4), "abcd");
        assert_eq!(sanitize("", 4), "");
    }

    #[test]
    fn nothing_unsafe_survives_any_character() {
        for c in (0..0x3000).filter_map(char::from_u32).chain(['\u{FEFF}']) {
            for keep in [false, true] {
                if let Some(d) = safe_char(c, keep) {
                    assert!(
                        !(is_bidi_or_invisible(d) || d.is_control() && d != '\n'),
                        "{c:?}"
                    );
                    assert!(keep || d != '\n');
                }
            }
        }
    }
}
