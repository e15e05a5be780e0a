//! The samples as the table, the diagrams and the status line show them: per sample mark its
//! set, name, line and ratios, and its verdicts once the background has classified it; the
//! table's order, filter and selection.

use crate::analysis::Verdict;
use crate::composition::{Ratios, SampleTable};
use crate::scene::load::label_column;
use crate::scene::LoadedScene;
use crate::tui::sanitize::sanitize;

/// Longest sample name kept.
const NAME_CHARS: usize = 40;

/// What the view knows of one sample mark.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleInfo {
    /// The sample solid it belongs to (its set), by scene index.
    pub set: Option<usize>,
    /// The sample file it is a row of, by index into the loaded tables.
    pub table: Option<usize>,
    /// Sanitized.
    pub name: String,
    /// Its line in its file; `None` for a mark that came from no file.
    pub line: Option<u64>,
    pub ratios: Ratios,
    /// False where Cr + Al = 0 (Cr# undefined).
    pub cr_num_defined: bool,
    /// Inside any pattern (`None` without patterns).
    pub inside: Option<bool>,
}

impl SampleInfo {
    /// Every mark of `loaded`, with the ratios and line of its table row where it has one (the
    /// marks begin with the tables' rows, see [`LoadedScene`]), else read from its position.
    pub fn of_scene(loaded: &LoadedScene) -> Vec<SampleInfo> {
        let mut rows = loaded
            .sample_tables
            .iter()
            .enumerate()
            .flat_map(|(t, table)| table.rows.iter().map(move |r| (t, r)));
        loaded
            .scene
            .samples
            .iter()
            .map(|mark| {
                let (table, row) = rows.next().unzip();
                SampleInfo {
                    set: mark.solid,
                    table,
                    name: sanitize(&mark.label, NAME_CHARS),
                    line: row.map(|r| r.line),
                    ratios: row.map_or_else(|| Ratios::from_prism(mark.position), |r| r.ratios),
                    cr_num_defined: row.is_none_or(|r| r.cr_num_defined),
                    inside: mark.inside_pattern,
                }
            })
            .collect()
    }
}

/// Per sample file, the header of the text column its samples are named by (see
/// [`label_column`]), sanitized; `name` where none names them.
pub fn name_headers(tables: &[SampleTable]) -> Vec<String> {
    tables
        .iter()
        .map(|t| {
            label_column(&t.text_headers, &t.rows)
                .and_then(|c| t.text_headers.get(c))
                .map_or_else(|| "name".into(), |h| sanitize(h, 16))
        })
        .collect()
}

/// A column of the table, and what it sorts by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    Line,
    Name,
    CrNum,
    Fe3Num,
    Fe2Num,
    /// Inside/outside and the signed distance to pattern k (of the classification's patterns).
    Pattern(usize),
}

/// How the table is ordered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sort {
    pub column: Column,
    pub descending: bool,
}

impl Sort {
    /// File order.
    pub const START: Sort = Sort {
        column: Column::Line,
        descending: false,
    };

    /// Every order `<` and `>` step through: each column up, then down, in the table's order
    /// of columns, file order first; so `<` from the start sorts by the last pattern's distance
    /// down (the farthest outside first).
    pub fn cycle(patterns: usize) -> Vec<Sort> {
        let columns = [
            Column::Line,
            Column::Name,
            Column::CrNum,
            Column::Fe3Num,
            Column::Fe2Num,
        ]
        .into_iter()
        .chain((0..patterns).map(Column::Pattern));
        columns
            .flat_map(|column| [false, true].map(|descending| Sort { column, descending }))
            .collect()
    }

    /// The order `steps` places along [`Sort::cycle`] (wrapping).
    pub fn stepped(self, steps: isize, patterns: usize) -> Sort {
        let cycle = Sort::cycle(patterns);
        let n = cycle.len() as isize;
        let at = cycle.iter().position(|&s| s == self).unwrap_or(0) as isize;
        cycle[(at + steps).rem_euclid(n) as usize]
    }
}

/// The table's order and filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    pub sort: Sort,
    /// Only the samples outside every pattern.
    pub outside_only: bool,
}

impl Default for Sheet {
    fn default() -> Self {
        Sheet {
            sort: Sort::START,
            outside_only: false,
        }
    }
}

impl Sheet {
    /// The samples of `set` the table lists, by index into `samples`, in its order; `verdicts`
    /// per sample and pattern when the background has classified them. Ties keep file order;
    /// a sample not classified yet sorts after the others by a pattern column.
    pub fn rows(
        &self,
        samples: &[SampleInfo],
        verdicts: Option<&[Vec<Verdict>]>,
        set: Option<usize>,
    ) -> Vec<usize> {
        let mut rows: Vec<usize> = (0..samples.len())
            .filter(|&k| samples[k].set == set)
            .filter(|&k| !self.outside_only || samples[k].inside == Some(false))
            .collect();
        let s = samples;
        let number = |k: usize| -> Option<f64> {
            let r = s[k].ratios;
            match self.sort.column {
                Column::Line => Some(s[k].line.unwrap_or(k as u64) as f64),
                Column::Name => None,
                Column::CrNum => s[k].cr_num_defined.then_some(r.cr_num),
                Column::Fe3Num => Some(r.fe3_num),
                Column::Fe2Num => Some(r.fe2_num),
                Column::Pattern(p) => verdicts
                    .and_then(|v| v.get(k))
                    .and_then(|v| v.get(p))
                    .map(|v| v.distance),
            }
        };
        let descending = self.sort.descending;
        rows.sort_by(|&a, &b| {
            let order = match self.sort.column {
                Column::Name => s[a].name.cmp(&s[b].name),
                _ => match (number(a), number(b)) {
                    (Some(x), Some(y)) => x.total_cmp(&y),
                    // What has no value goes last either way.
                    (Some(_), None) => return std::cmp::Ordering::Less,
                    (None, Some(_)) => return std::cmp::Ordering::Greater,
                    (None, None) => std::cmp::Ordering::Equal,
                },
            };
            if descending {
                order.reverse()
            } else {
                order
            }
        });
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::classify::DecidedBy;

    fn sample(set: usize, name: &str, line: u64, cr: f64, inside: bool) -> SampleInfo {
        SampleInfo {
            set: Some(set),
            table: Some(0),
            name: name.into(),
            line: Some(line),
            ratios: Ratios {
                cr_num: cr,
                fe3_num: 0.1,
                fe2_num: 0.5,
            },
            cr_num_defined: true,
            inside: Some(inside),
        }
    }

    fn verdict(distance: f64) -> Vec<Verdict> {
        vec![Verdict {
            inside: distance <= 0.0,
            distance,
            decided_by: DecidedBy::Mesh,
        }]
    }

    #[test]
    fn rows_sort_filter_and_keep_to_their_set() {
        let samples = vec![
            sample(1, "b", 2, 0.6, true),
            sample(1, "a", 3, 0.4, false),
            sample(2, "z", 2, 0.9, false),
            sample(1, "c", 4, 0.5, false),
        ];
        let verdicts: Vec<Vec<Verdict>> = [-0.01, 0.02, 0.5, 0.07].map(verdict).into();
        let mut sheet = Sheet::default();
        assert_eq!(sheet.rows(&samples, None, Some(1)), [0, 1, 3]);
        sheet.sort = Sort {
            column: Column::Name,
            descending: false,
        };
        assert_eq!(sheet.rows(&samples, None, Some(1)), [1, 0, 3]);
        sheet.sort = Sort {
            column: Column::CrNum,
            descending: true,
        };
        assert_eq!(sheet.rows(&samples, None, Some(1)), [0, 3, 1]);
        sheet.sort = Sort::START.stepped(-1, 1);
        assert_eq!(
            sheet.sort,
            Sort {
                column: Column::Pattern(0),
                descending: true
            }
        );
        assert_eq!(sheet.rows(&samples, Some(&verdicts), Some(1)), [3, 1, 0]);
        // Not classified yet: file order stays.
        assert_eq!(sheet.rows(&samples, None, Some(1)), [0, 1, 3]);
        sheet.outside_only = true;
        assert_eq!(sheet.rows(&samples, Some(&verdicts), Some(1)), [3, 1]);
        assert_eq!(sheet.rows(&samples, Some(&verdicts), Some(2)), [2]);
    }

    #[test]
    fn the_sort_cycle_visits_every_column_both_ways_and_wraps() {
        let cycle = Sort::cycle(2);
        assert_eq!(cycle.len(), 14);
        assert_eq!(cycle[0], Sort::START);
        let mut s = Sort::START;
        for _ in 0..14 {
            s = s.stepped(1, 2);
        }
        assert_eq!(s, Sort::START);
        assert_eq!(Sort::START.stepped(1, 0).column, Column::Line);
        assert!(Sort::START.stepped(1, 0).descending);
    }
}
