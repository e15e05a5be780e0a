//! Reading one CSV cell: numbers (with the below-detection notations of microprobe tables) and
//! text made safe for a terminal.

/// What a numeric cell holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Number {
    /// A finite number as written (sign included).
    Value(f64),
    /// Blank, or a below-detection / not-analysed marker (`bdl`, `b.d.l.`, `n.d.`, `NA`, `-`,
    /// `<0.02`, …): counts as zero in an oxide column.
    Blank,
}

/// Why a cell is not a number.
#[derive(Debug, Clone, PartialEq)]
pub enum CellError {
    /// Text that is not a number; holds the cell, sanitized and shortened for a message.
    NotNumber(String),
    /// NaN or ±infinity, spelled in the cell.
    NotFinite(String),
}

/// Markers for "below detection" or "not analysed", compared case-insensitively after trimming.
/// En and em dashes stand for "not detected" too.
const BLANK_MARKERS: [&str; 17] = [
    "bdl", "b.d.l.", "b.d.l", "bd", "b.d.", "bld", "n.d.", "n.d", "nd", "na", "n.a.", "n.a", "-",
    "--", "lod", "\u{2013}", "\u{2014}",
];

/// Parses a numeric cell. Surrounding whitespace is ignored; a decimal comma is accepted when
/// the cell has exactly one comma and no point (`0,25`), as in semicolon-separated European files.
pub fn parse_number(cell: &[u8]) -> Result<Number, CellError> {
    let cell = cell.trim_ascii();
    if cell.is_empty() {
        return Ok(Number::Blank);
    }
    // Numbers first: they are nearly every cell, and no marker parses as one.
    let value = match parse_f64(cell) {
        Some(v) => v,
        None if cell[0] == b'<' || is_blank_marker(cell) => return Ok(Number::Blank),
        None => return Err(CellError::NotNumber(quote_cell(cell))),
    };
    if value.is_finite() {
        Ok(Number::Value(value))
    } else {
        Err(CellError::NotFinite(quote_cell(cell)))
    }
}

fn is_blank_marker(cell: &[u8]) -> bool {
    BLANK_MARKERS
        .iter()
        .any(|m| m.as_bytes().eq_ignore_ascii_case(cell))
}

fn parse_f64(cell: &[u8]) -> Option<f64> {
    if let Ok(v) = fast_float2::parse::<f64, _>(cell) {
        return Some(v);
    }
    let mut commas = cell.iter().filter(|&&b| b == b',');
    if commas.next().is_some() && commas.next().is_none() && !cell.contains(&b'.') {
        // A decimal comma; numbers in these files are short, so a stack copy is enough.
        let mut buf = [0u8; 64];
        let n = cell.len();
        if n > buf.len() {
            return None;
        }
        buf[..n].copy_from_slice(cell);
        let comma = buf[..n].iter().position(|&b| b == b',')?;
        buf[comma] = b'.';
        return fast_float2::parse(&buf[..n]).ok();
    }
    None
}

/// The cell as a message shows it: sanitized, at most 40 characters, in single quotes.
fn quote_cell(cell: &[u8]) -> String {
    let mut text = String::new();
    sanitize_text(cell, &mut text);
    if text.chars().count() > 40 {
        text = text.chars().take(39).collect::<String>() + "…";
    }
    format!("'{text}'")
}

/// Whether `c` reorders or hides text on a terminal: the Unicode bidirectional controls
/// (embeddings, overrides, isolates, marks) and the zero-width no-break space (a stray BOM).
fn is_bidi_or_invisible_control(c: char) -> bool {
    matches!(
        c,
        '\u{061C}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}'
    )
}

/// Appends `cell` to `out` as safe text: invalid UTF-8 becomes U+FFFD; tab, CR and LF become a
/// space (a quoted field may span lines); every other control character (C0, DEL, C1, hence
/// ESC and CSI) and every bidirectional control is dropped.
///
/// # Guarantees
/// `out` gains no character for which `char::is_control` holds and no bidi control.
pub fn sanitize_text(cell: &[u8], out: &mut String) {
    if cell.iter().all(|&b| (0x20..0x7f).contains(&b)) {
        // Printable ASCII, the common case: nothing to change.
        out.push_str(std::str::from_utf8(cell).unwrap_or_default());
        return;
    }
    for chunk in cell.utf8_chunks() {
        for c in chunk.valid().chars() {
            match c {
                '\t' | '\n' | '\r' => out.push(' '),
                c if c.is_control() || is_bidi_or_invisible_control(c) => {}
                c => out.push(c),
            }
        }
        if !chunk.invalid().is_empty() {
            out.push(char::REPLACEMENT_CHARACTER);
        }
    }
}

/// [`sanitize_text`] into a new string.
pub fn sanitized(cell: &[u8]) -> String {
    let mut s = String::new();
    sanitize_text(cell, &mut s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_blanks_and_errors() {
        assert_eq!(parse_number(b" 12.5 "), Ok(Number::Value(12.5)));
        assert_eq!(parse_number(b"-0.25"), Ok(Number::Value(-0.25)));
        assert_eq!(parse_number(b"1e-3"), Ok(Number::Value(1e-3)));
        assert_eq!(parse_number(b"0,25"), Ok(Number::Value(0.25)));
        for blank in [
            "", "  ", "bdl", "B.D.L.", "n.d.", "NA", "-", "<0.02", "\u{2014}",
        ] {
            assert_eq!(parse_number(blank.as_bytes()), Ok(Number::Blank), "{blank}");
        }
        assert!(matches!(parse_number(b"abc"), Err(CellError::NotNumber(_))));
        assert!(matches!(
            parse_number(b"1,2,3"),
            Err(CellError::NotNumber(_))
        ));
        assert!(matches!(
            parse_number(b"1.2,3"),
            Err(CellError::NotNumber(_))
        ));
        assert!(matches!(parse_number(b"NaN"), Err(CellError::NotFinite(_))));
        assert!(matches!(
            parse_number(b"-inf"),
            Err(CellError::NotFinite(_))
        ));
        assert!(matches!(
            parse_number(b"\xff\xfe"),
            Err(CellError::NotNumber(_))
        ));
    }

    #[test]
    fn text_loses_control_and_bidi_characters() {
        let s = sanitized(b"Nor\x1b[31mil\x07sk\tA\r\nB \xc2\x9b\xe2\x80\xae end\xff");
        assert_eq!(s, "Nor[31milsk A  B  end\u{FFFD}");
        assert!(!s
            .chars()
            .any(|c| c.is_control() || is_bidi_or_invisible_control(c)));
        assert_eq!(sanitized(b"plain, ascii"), "plain, ascii");
    }

    #[test]
    fn long_cells_are_shortened_in_messages() {
        let long = "x".repeat(100);
        match parse_number(long.as_bytes()) {
            Err(CellError::NotNumber(q)) => assert_eq!(q.chars().count(), 42),
            other => panic!("{other:?}"),
        }
    }
}
