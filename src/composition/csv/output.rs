//! Compositions as CSV lines: the output columns of `prismview recalc` (documented in the
//! module docs of [`crate::composition`]), written with reused buffers and no allocation per
//! row.
//!
//! Numbers are the shortest decimal that reads back to the same double (zmij, the Schubfach
//! algorithm; the same digits as ryu), so `1.0`, `0.48777919723456` or `1e-7`; fields are
//! quoted as [`super::writer`] quotes them.

use std::io::Write;

use super::columns::is_composition_column;
use super::rows::ParsedRow;
use super::writer::push_field;
use crate::composition::oxides::Cation;
use crate::text::sanitize_bytes;

/// The output columns after `line` and the text columns, in order.
pub fn computed_columns() -> Vec<&'static str> {
    let mut names: Vec<&str> = Cation::ALL.iter().map(|c| c.apfu_column()).collect();
    names.extend([
        "fe3_unclamped",
        "cr_num",
        "fe3_num",
        "fe2_num",
        "mg_num",
        "x",
        "y",
        "z",
    ]);
    names
}

/// Appends the header line: `line`, the text columns, then [`computed_columns`].
///
/// # Guarantees
/// A text column gets `input_` in front when its name equals an output column's, ignoring
/// case, or when the sample reader would read it as a composition column (an oxide, total
/// iron or a ratio, such as an authors' `Fe3no` passed through because the oxides were used).
/// So every output name is unique, and the output read back as a sample file has exactly one
/// column per ratio, the one written here, and no oxide columns.
pub fn write_header(out: &mut Vec<u8>, text_headers: &[String]) {
    let computed = computed_columns();
    let clashes = |name: &str| {
        name.eq_ignore_ascii_case("line")
            || computed.iter().any(|c| c.eq_ignore_ascii_case(name))
            || is_composition_column(name)
    };
    out.extend_from_slice(b"line");
    for h in text_headers {
        out.push(b',');
        if clashes(h) {
            push_field(out, &format!("input_{h}"));
        } else {
            push_field(out, h);
        }
    }
    for c in computed {
        out.push(b',');
        out.extend_from_slice(c.as_bytes());
    }
    out.push(b'\n');
}

/// Formats output lines with reused buffers.
#[derive(Default)]
pub struct LineFormatter {
    number: zmij::Buffer,
    text: String,
}

impl LineFormatter {
    /// Appends `,value`, or `,` for none.
    fn number(&mut self, out: &mut Vec<u8>, value: Option<f64>) {
        out.push(b',');
        if let Some(v) = value {
            out.extend_from_slice(self.number.format(v).as_bytes());
        }
    }

    /// Appends the line of `row`, whose raw text cells are `text` (sanitized here).
    pub fn row<'a>(
        &mut self,
        out: &mut Vec<u8>,
        row: &ParsedRow,
        text: impl Iterator<Item = &'a [u8]>,
    ) {
        // Writing to a Vec cannot fail.
        let _ = write!(out, "{}", row.line);
        for cell in text {
            out.push(b',');
            self.text.clear();
            sanitize_bytes(cell, &mut self.text);
            push_field(out, &self.text);
        }
        for c in Cation::ALL {
            self.number(out, row.formula.map(|f| f[c]));
        }
        self.number(out, row.formula.and_then(|f| f.fe3_unclamped));
        let p = &row.placement;
        self.number(out, p.cr_num_defined.then_some(p.ratios.cr_num));
        for v in [p.ratios.fe3_num, p.ratios.fe2_num, p.mg_num] {
            self.number(out, Some(v));
        }
        for v in p.prism.to_array() {
            self.number(out, Some(v));
        }
        out.push(b'\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_needed() {
        let mut out = Vec::new();
        write_header(
            &mut out,
            &[
                "Sample".into(),
                "a,b".into(),
                "say \"hi\"".into(),
                "X".into(),
            ],
        );
        let header = String::from_utf8(out).unwrap();
        assert!(
            header.starts_with("line,Sample,\"a,b\",\"say \"\"hi\"\"\",input_X,si_apfu,"),
            "{header}"
        );
        assert!(header.ends_with(",mg_num,x,y,z\n"));
    }
}
