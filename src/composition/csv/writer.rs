//! Writing CSV, for every CSV prismview writes (`recalc`, `classify`): comma-separated fields,
//! each quoted (its quotes doubled) only when it holds a comma, a quote or a line end, and
//! records ended by `\n`. That is RFC 4180 with `\n` line ends, the csv crate's
//! `QuoteStyle::Necessary`, and what the sample reader reads back field for field.

/// Appends a CSV field: quoted, with its quotes doubled, only when it holds a comma, a quote or
/// a line end (`\n` or `\r`). Other bytes, spaces at either end included, are written as they
/// are.
#[inline]
pub fn push_field(out: &mut Vec<u8>, text: &str) {
    if text
        .bytes()
        .any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r'))
    {
        out.push(b'"');
        for b in text.bytes() {
            if b == b'"' {
                out.push(b'"');
            }
            out.push(b);
        }
        out.push(b'"');
    } else {
        out.extend_from_slice(text.as_bytes());
    }
}

/// Appends a record: its fields separated by commas, then `\n`. A record of one empty field is
/// written `""`, which an empty line would not read back as.
pub fn push_record<S: AsRef<str>>(out: &mut Vec<u8>, fields: impl IntoIterator<Item = S>) {
    let start = out.len();
    let mut count = 0;
    for field in fields {
        if count > 0 {
            out.push(b',');
        }
        push_field(out, field.as_ref());
        count += 1;
    }
    if count == 1 && out.len() == start {
        out.extend_from_slice(b"\"\"");
    }
    out.push(b'\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bytes the csv crate writes for `records` (comma, `\n`, `QuoteStyle::Necessary`).
    fn csv_crate(records: &[Vec<&str>]) -> Vec<u8> {
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        for r in records {
            w.write_record(r).unwrap();
        }
        w.into_inner().unwrap()
    }

    #[test]
    fn fields_are_quoted_as_the_csv_crate_quotes_them() {
        let fields = [
            "",
            "plain",
            " spaces at both ends ",
            "a,b",
            "say \"hi\"",
            "\"",
            "line\nbreak",
            "cr\ronly",
            "crlf\r\n",
            "tab\there",
            "semi;colon",
            "Ω₂ ünïcode",
            "-1e-7",
            "#hash",
            "'single'",
            ",",
            "\"\"",
        ];
        let mut records: Vec<Vec<&str>> = fields.iter().map(|f| vec![*f]).collect();
        records.push(fields.to_vec());
        records.push(vec!["", ""]);
        for pair in fields.windows(2) {
            records.push(pair.to_vec());
        }
        let mut ours = Vec::new();
        for r in &records {
            push_record(&mut ours, r);
        }
        assert_eq!(
            String::from_utf8(ours).unwrap(),
            String::from_utf8(csv_crate(&records)).unwrap()
        );
    }
}
