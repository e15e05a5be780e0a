//! The panels in text: the sample table (`t`), the skipped rows (`!`), the `O` prompt in the
//! status bar's line, and the selected sample as the status line names it.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, Widget};

use super::layout::Panel;
use super::prompt::{Note, Prompt};
use super::samples::{Column, SampleInfo};
use super::App;
use crate::analysis::Verdict;
use crate::tui::sanitize::sanitize;

const PANEL_BG: Color = Color::Indexed(234);
const TEXT: Color = Color::Indexed(252);
const DIM: Color = Color::Indexed(245);
const INSIDE: Color = Color::Indexed(71);
const OUTSIDE: Color = Color::Indexed(203);
/// Widest a pattern's column header gets.
const PATTERN_HEADER_CHARS: usize = 12;

/// A bordered block, brighter when the panel has the keys, with a hint of its keys.
fn block<'a>(title: String, focused: bool, hint: &'a str) -> Block<'a> {
    let border = if focused {
        Style::new()
            .fg(Color::Indexed(45))
            .add_modifier(Modifier::BOLD)
    } else {
        Style::new().fg(DIM)
    };
    let mut b = Block::bordered()
        .border_style(border)
        .title(Line::from(title))
        .style(Style::new().bg(PANEL_BG).fg(TEXT));
    if focused {
        b = b.title_bottom(Line::from(hint).right_aligned());
    }
    b
}

/// A ratio with three decimals, or `–` where it is undefined.
fn ratio(v: f64, defined: bool) -> String {
    if defined {
        format!("{v:.3}")
    } else {
        "–".into()
    }
}

/// `in −0.012` or `out +0.034` (prism units), coloured.
fn verdict_cell(v: Option<&Verdict>) -> Cell<'static> {
    match v {
        Some(v) if v.inside => {
            Cell::from(format!("in  {:+.3}", v.distance)).style(Style::new().fg(INSIDE))
        }
        Some(v) => Cell::from(format!("out {:+.3}", v.distance)).style(Style::new().fg(OUTSIDE)),
        None => Cell::from("…").style(Style::new().fg(DIM)),
    }
}

impl App {
    /// The status line's words for the selected sample: its name, ratios and verdicts.
    pub(super) fn picked_text(&self) -> Option<String> {
        let k = self.picked?;
        let s = self.samples.get(k)?;
        let r = s.ratios;
        let mut text = format!(
            "◉ {} · Cr# {} Fe3# {:.3} Fe2# {:.3}",
            s.name,
            ratio(r.cr_num, s.cr_num_defined),
            r.fe3_num,
            r.fe2_num
        );
        let verdicts = self.verdicts.as_ref().and_then(|v| v.by_sample.get(k));
        match (verdicts, s.inside) {
            (Some(v), _) if !v.is_empty() => {
                let words: Vec<String> = v
                    .iter()
                    .map(|v| {
                        let side = if v.inside { "inside" } else { "outside" };
                        format!("{side} {:+.3}", v.distance)
                    })
                    .collect();
                text += &format!(" · {}", words.join(", "));
            }
            (_, Some(true)) => text += " · inside",
            (_, Some(false)) => text += " · outside",
            _ => {}
        }
        Some(text)
    }

    /// The header of a column, with ▲ or ▼ when the table is sorted by it.
    fn column_header(&self, column: Column, name: String) -> Cell<'static> {
        let sort = self.sheet.sort;
        let text = match (sort.column == column, sort.descending) {
            (true, false) => format!("{name}▲"),
            (true, true) => format!("{name}▼"),
            (false, _) => name,
        };
        Cell::from(text).style(Style::new().add_modifier(Modifier::BOLD))
    }

    /// The selected set's samples: name, line, Cr#, Fe3#, Fe2#, and per pattern inside or
    /// outside with the signed distance; the selected row highlighted and kept in sight.
    pub(super) fn render_table(&self, area: Rect, buf: &mut Buffer) {
        let set = self.table_set();
        let rows = self.table_rows();
        let set_name = set
            .and_then(|k| self.names.get(k))
            .map_or("samples", String::as_str);
        let mut title = format!(" {set_name} · {} rows", rows.len());
        if self.sheet.outside_only {
            title += " · outside only";
        }
        title += " ";
        let focused = self.panels.focus() == Some(Panel::Table);
        let block = block(
            title,
            focused,
            " ↑↓ PgUp PgDn · < > sort · x outside · Tab Esc ",
        );
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.height < 2 || inner.width < 10 {
            return;
        }
        if self.samples.is_empty() {
            Paragraph::new(" no samples: open a sample file with O").render(inner, buf);
            return;
        }
        // The header takes a line; the rest are rows, scrolled to keep the selection in sight.
        let page = (inner.height - 1) as usize;
        self.table_page.set(page);
        let at = self.picked.and_then(|p| rows.iter().position(|&r| r == p));
        let mut scroll = self.table_scroll.get().min(rows.len().saturating_sub(page));
        if let Some(at) = at {
            if at < scroll {
                scroll = at;
            } else if at >= scroll + page {
                scroll = at + 1 - page;
            }
        }
        self.table_scroll.set(scroll);
        let patterns: Vec<String> = match &self.verdicts {
            Some(v) => v
                .patterns
                .iter()
                .map(|p| sanitize(&p.name, PATTERN_HEADER_CHARS))
                .collect(),
            None => (0..self.pattern_count())
                .map(|k| format!("pattern {}", k + 1))
                .collect(),
        };
        let name_header = self.name_header(set);
        let mut header = vec![
            self.column_header(Column::Name, name_header),
            self.column_header(Column::Line, "line".into()),
            self.column_header(Column::CrNum, "Cr#".into()),
            self.column_header(Column::Fe3Num, "Fe3#".into()),
            self.column_header(Column::Fe2Num, "Fe2#".into()),
        ];
        header.extend(
            patterns
                .iter()
                .enumerate()
                .map(|(k, name)| self.column_header(Column::Pattern(k), name.clone())),
        );
        let verdicts = self.verdicts.as_ref().map(|v| &v.by_sample);
        let body = rows.iter().skip(scroll).take(page).map(|&k| {
            let s: &SampleInfo = &self.samples[k];
            let r = s.ratios;
            let mut cells = vec![
                Cell::from(s.name.clone()),
                Cell::from(s.line.map_or_else(|| "–".into(), |l| l.to_string())),
                Cell::from(ratio(r.cr_num, s.cr_num_defined)),
                Cell::from(ratio(r.fe3_num, true)),
                Cell::from(ratio(r.fe2_num, true)),
            ];
            let v = verdicts.and_then(|v| v.get(k));
            cells.extend((0..patterns.len()).map(|p| verdict_cell(v.and_then(|v| v.get(p)))));
            let row = Row::new(cells);
            if Some(k) == self.picked {
                row.style(Style::new().bg(Color::Indexed(24)).fg(Color::Indexed(231)))
            } else {
                row
            }
        });
        let mut widths = vec![
            Constraint::Fill(1),
            Constraint::Length(5),
            Constraint::Length(5),
            Constraint::Length(5),
            Constraint::Length(5),
        ];
        widths.extend(
            patterns
                .iter()
                .map(|p| Constraint::Length(p.chars().count().max(10) as u16 + 1)),
        );
        Table::new(body, widths)
            .header(Row::new(header))
            .column_spacing(1)
            .render(inner, buf);
    }

    /// The name column's header: the sample file's header of the column the names come from.
    fn name_header(&self, set: Option<usize>) -> String {
        self.samples
            .iter()
            .find(|s| s.set == set)
            .and_then(|s| s.table)
            .and_then(|t| self.name_headers.get(t).cloned())
            .unwrap_or_else(|| "name".into())
    }

    /// The rows the sample files skipped: file, line, field and reason, scrolled by the keys.
    pub(super) fn render_skipped(&self, area: Rect, buf: &mut Buffer) {
        // The file's name alone: the column is narrow, and the title of each file is its name.
        let rows: Vec<(&str, &crate::composition::RowIssue)> = self
            .skipped_rows()
            .map(|(file, issue)| {
                let name = std::path::Path::new(file)
                    .file_name()
                    .and_then(|n| n.to_str());
                (name.unwrap_or(file), issue)
            })
            .collect();
        let focused = self.panels.focus() == Some(Panel::Skipped);
        let title = format!(" {} skipped rows ", rows.len());
        let block = block(title, focused, " ↑↓ PgUp PgDn · Tab Esc ");
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.height < 2 || inner.width < 10 {
            return;
        }
        if rows.is_empty() {
            Paragraph::new(" no row was skipped").render(inner, buf);
            return;
        }
        let file_w = rows
            .iter()
            .map(|(f, _)| f.chars().count())
            .max()
            .unwrap_or(4);
        let file_w = file_w.clamp(4, 24) as u16;
        let widths = [
            Constraint::Length(file_w),
            Constraint::Length(5),
            Constraint::Length(5),
            Constraint::Fill(1),
        ];
        // The reason wraps onto up to three lines in what the other columns leave.
        let reason_w = inner.width.saturating_sub(file_w + 5 + 5 + 3).max(8) as usize;
        let scroll = self.skipped_scroll.get().min(rows.len().saturating_sub(1));
        let mut lines_left = inner.height as usize - 1;
        let mut body = Vec::new();
        for (file, issue) in rows.iter().skip(scroll) {
            let reason = wrap(&sanitize(&issue.reason, 300), reason_w, 3);
            if reason.len() > lines_left {
                break;
            }
            lines_left -= reason.len();
            let height = reason.len() as u16;
            body.push(
                Row::new([
                    Cell::from(sanitize(file, 40)),
                    Cell::from(issue.line.to_string()),
                    Cell::from(issue.column.map_or_else(|| "–".into(), |c| c.to_string())),
                    Cell::from(reason.join("\n")),
                ])
                .height(height),
            );
        }
        self.skipped_scroll.set(scroll);
        self.skipped_page.set(body.len().max(1));
        let bold = Style::new().add_modifier(Modifier::BOLD);
        let header =
            Row::new(["file", "line", "field", "reason"].map(|h| Cell::from(h).style(bold)));
        Table::new(body, widths)
            .header(header)
            .column_spacing(1)
            .render(inner, buf);
    }
}

/// `text` broken at spaces into lines of at most `width` characters, at most `max_lines` of
/// them (the last cut with `…` when more is left).
fn wrap(text: &str, width: usize, max_lines: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let needed = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if !line.is_empty() && needed > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    if lines.len() > max_lines {
        lines.truncate(max_lines);
        let last = &mut lines[max_lines - 1];
        *last = sanitize(&format!("{last} …"), width);
    }
    for l in &mut lines {
        if l.chars().count() > width {
            *l = sanitize(l, width);
        }
    }
    lines
}

/// The `O` prompt on the status bar's line: the text with its cursor, then its note.
pub(super) fn render_prompt(prompt: &Prompt, area: Rect, buf: &mut Buffer) {
    let base = Style::new().bg(Color::Indexed(236)).fg(Color::Indexed(252));
    buf.set_style(area, base);
    let text: Vec<char> = sanitize(&prompt.text(), 4096).chars().collect();
    let cursor = prompt.cursor().min(text.len());
    let before: String = text[..cursor].iter().collect();
    let under: String = text.get(cursor).map_or(" ".into(), |c| c.to_string());
    let after: String = text
        .get(cursor + 1..)
        .map_or(String::new(), |t| t.iter().collect());
    let mut spans = vec![
        Span::styled(
            " open ",
            Style::new()
                .bg(Color::Indexed(33))
                .fg(Color::Indexed(231))
                .add_modifier(Modifier::BOLD),
        ),
        Span::raw(" "),
        Span::raw(before),
        Span::styled(under, Style::new().add_modifier(Modifier::REVERSED)),
        Span::raw(after),
        Span::raw("  "),
    ];
    spans.push(match &prompt.note {
        None => Span::styled(
            "Tab completes · Enter opens · Esc closes",
            Style::new().fg(DIM),
        ),
        Some(Note::Loading) => Span::styled("loading…", Style::new().fg(Color::Indexed(220))),
        Some(Note::Choices(c)) => Span::styled(c.join("  "), Style::new().fg(DIM)),
        Some(Note::Error(e)) => Span::styled(format!("✗ {e}"), Style::new().fg(OUTSIDE)),
    });
    buf.set_line(area.x, area.y, &Line::from(spans), area.width);
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn reasons_wrap_at_spaces_and_stop_at_the_line_limit() {
        assert_eq!(
            wrap("every formula oxide is 0", 12, 3),
            ["every", "formula", "oxide is 0"]
        );
        assert_eq!(wrap("a b c d e f", 3, 2), ["a b", "c …"]);
        assert_eq!(wrap("", 5, 3), [""]);
        assert_eq!(wrap("unbreakablewordhere", 6, 3), ["unbre…"]);
    }
}
