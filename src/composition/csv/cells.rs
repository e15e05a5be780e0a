//! Reading one CSV cell: numbers (with the below-detection notations of microprobe tables) and
//! text made safe for a terminal (by [`crate::text`]).

use crate::text::sanitized;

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
    let mut text = sanitized(cell);
    if text.chars().count() > 40 {
        text = text.chars().take(39).collect::<String>() + "…";
    }
    format!("'{text}'")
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
    fn long_cells_are_shortened_in_messages() {
        let long = "x".repeat(100);
        match parse_number(long.as_bytes()) {
            Err(CellError::NotNumber(q)) => assert_eq!(q.chars().count(), 42),
            other => panic!("{other:?}"),
        }
    }
}
