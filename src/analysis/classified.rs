//! The classification as CSV, one row per sample: what `prismview classify --out` writes and
//! the terminal view's `c` saves, from the same code, so the two give the same bytes.
//!
//! Columns: `set` (only with several sample files), `line`, the text columns of the inputs
//! (the union, in order of first appearance; empty where a file lacks one), `cr_num fe3_num
//! fe2_num` (fractions; `cr_num` empty where Cr + Al = 0), `x y z` (prism units), then per
//! pattern `inside_<slug>` (1 or 0) and `distance_<slug>` (prism units, negative inside).
//! Numbers are the shortest decimal that reads back to the same double.

use std::io::Write;

use super::classify::{slugs, unique, ClassifyInput, SampleRow, Verdict};
use crate::composition::csv::writer::push_record;
use crate::composition::SampleTable;

/// The columns after the text columns and before the patterns' own.
pub const COMPUTED_COLUMNS: [&str; 6] = ["cr_num", "fe3_num", "fe2_num", "x", "y", "z"];

/// The CSV layout of a classification: header names and where each input's text columns go.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassifiedCsv {
    with_set: bool,
    text_headers: Vec<String>,
    /// Per input, the position in `text_headers` of each of its text columns.
    text_slots: Vec<Vec<usize>>,
    /// Per pattern, the slug of its two columns (`inside_<slug>`, `distance_<slug>`).
    pub slugs: Vec<String>,
    /// Every column name, in order.
    pub header: Vec<String>,
}

impl ClassifiedCsv {
    /// The layout for `inputs` classified against patterns named `pattern_names` (in the order
    /// of the verdicts).
    pub fn new<'a>(
        pattern_names: impl IntoIterator<Item = &'a str>,
        inputs: &[ClassifyInput],
    ) -> ClassifiedCsv {
        let with_set = inputs.len() > 1;
        let mut text_headers: Vec<String> = Vec::new();
        let text_slots = inputs
            .iter()
            .map(|input| {
                input
                    .headers
                    .iter()
                    .map(|h| match text_headers.iter().position(|t| t == h) {
                        Some(k) => k,
                        None => {
                            text_headers.push(h.clone());
                            text_headers.len() - 1
                        }
                    })
                    .collect()
            })
            .collect();
        let mut header: Vec<String> = Vec::new();
        if with_set {
            header.push("set".into());
        }
        header.push("line".into());
        // Text columns keep their names unless they clash with a column of ours.
        let reserved = |t: &str| {
            t == "set"
                || t == "line"
                || COMPUTED_COLUMNS.contains(&t)
                || t.starts_with("inside_")
                || t.starts_with("distance_")
        };
        for t in &text_headers {
            let name = if reserved(t) {
                format!("input_{t}")
            } else {
                t.clone()
            };
            header.push(unique(&name, &header));
        }
        header.extend(COMPUTED_COLUMNS.map(String::from));
        let taken: Vec<String> = header.clone();
        let slugs = slugs(pattern_names, &taken);
        for s in &slugs {
            header.push(format!("inside_{s}"));
            header.push(format!("distance_{s}"));
        }
        ClassifiedCsv {
            with_set,
            text_headers,
            text_slots,
            slugs,
            header,
        }
    }

    /// Writes the header and a row per sample; `verdicts[set][row][pattern]` as
    /// [`super::classify::classify_inputs`] gives them.
    pub fn write(
        &self,
        mut w: impl Write,
        inputs: &[ClassifyInput],
        verdicts: &[Vec<Vec<Verdict>>],
    ) -> std::io::Result<()> {
        let mut line = Vec::new();
        push_record(&mut line, &self.header);
        w.write_all(&line)?;
        let mut record: Vec<String> = Vec::with_capacity(self.header.len());
        for ((input, slots), rows) in inputs.iter().zip(&self.text_slots).zip(verdicts) {
            for (row, verdict) in input.rows.iter().zip(rows) {
                record.clear();
                if self.with_set {
                    record.push(input.name.clone());
                }
                record.push(row.line.to_string());
                let mut text = vec![String::new(); self.text_headers.len()];
                for (value, &slot) in row.text.iter().zip(slots) {
                    text[slot] = value.clone();
                }
                record.extend(text);
                let r = row.ratios;
                record.push(if row.cr_num_defined {
                    r.cr_num.to_string()
                } else {
                    String::new()
                });
                record.extend([r.fe3_num, r.fe2_num].map(|v| v.to_string()));
                let p = row.position;
                record.extend([p.x, p.y, p.z].map(|v| v.to_string()));
                for v in verdict {
                    record.push(if v.inside { "1" } else { "0" }.into());
                    record.push(v.distance.to_string());
                }
                line.clear();
                push_record(&mut line, &record);
                w.write_all(&line)?;
            }
        }
        w.flush()
    }

    /// The whole CSV in memory.
    pub fn to_bytes(&self, inputs: &[ClassifyInput], verdicts: &[Vec<Vec<Verdict>>]) -> Vec<u8> {
        let mut out = Vec::new();
        // Writing to a Vec cannot fail.
        let _ = self.write(&mut out, inputs, verdicts);
        out
    }
}

/// The sample files of a loaded scene as classification inputs.
pub fn inputs_from_tables(tables: &[SampleTable]) -> Vec<ClassifyInput> {
    tables
        .iter()
        .map(|t| ClassifyInput {
            name: t.source.clone(),
            headers: t.text_headers.clone(),
            rows: t
                .rows
                .iter()
                .map(|r| SampleRow {
                    line: r.line,
                    text: r.text.clone(),
                    ratios: r.ratios,
                    cr_num_defined: r.cr_num_defined,
                    position: r.prism,
                })
                .collect(),
            skipped: t.skipped.clone(),
        })
        .collect()
}
