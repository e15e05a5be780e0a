//! Text from data files (solid names, sample labels) made safe to show in a terminal: a CSV
//! cell holding `ESC ] 52 ; …` or `ESC [ 2 J` must not reach the terminal as a command.

/// `text` without control characters (C0, DEL, C1) and without the bidirectional overrides
/// and isolates that could reorder what follows; tabs and line breaks become spaces. At most
/// `max_chars` characters are kept, the last shown as `…` when cut.
///
/// # Guarantees
/// The result contains no character for which [`char::is_control`] holds and none of
/// U+202A–U+202E, U+2066–U+2069, U+200E, U+200F, U+061C.
pub fn sanitize(text: &str, max_chars: usize) -> String {
    let mut out = String::with_capacity(text.len().min(4 * max_chars));
    let mut count = 0;
    for c in text.chars() {
        let c = match c {
            '\t' | '\n' | '\r' => ' ',
            c if c.is_control() || is_bidi_control(c) => continue,
            c => c,
        };
        if count == max_chars {
            out.pop();
            out.push('…');
            break;
        }
        out.push(c);
        count += 1;
    }
    out
}

fn is_bidi_control(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}')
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
    }

    #[test]
    fn long_text_is_cut_with_an_ellipsis() {
        assert_eq!(sanitize("abcdef", 4), "abc…");
        assert_eq!(sanitize("abcd", 4), "abcd");
        assert_eq!(sanitize("", 4), "");
    }
}
