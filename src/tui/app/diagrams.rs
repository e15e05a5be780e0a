//! The 2-D panel (`d`): the two binary diagrams every spinel paper draws, Cr# against Mg# and
//! Fe3# against Mg#, with every sample coloured as its icon in the picture (inside, outside,
//! not classified), each visible pattern's outline in that projection (traced from its fine
//! tessellation by the background, see [`crate::analysis::outline`]), and the table's
//! selected sample marked.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Widget};

use super::App;
use crate::analysis::outline::DiagramAxes;
use crate::render::overlay::style::UNCLASSIFIED;
use crate::tui::verdicts::DIAGRAMS;

/// Points of a diagram, (x, y) in [0, 1]².
type Points = Vec<(f64, f64)>;

/// The points of one diagram, gathered before the chart borrows them.
struct Series {
    /// Per visible pattern: its colour and outline polylines.
    outlines: Vec<(Color, Vec<Points>)>,
    /// Samples by set and verdict: the set's colour (its markers' in the picture) and the
    /// chart's marker, a dot inside a pattern and a fine braille point outside it or
    /// unclassified (the picture's filled and hollow markers, as far as a chart's cells go).
    samples: Vec<(Color, Marker, Points)>,
    picked: Points,
}

impl App {
    pub(super) fn render_diagrams(&self, area: Rect, buf: &mut Buffer) {
        let block = Block::bordered()
            .border_style(Style::new().fg(Color::Indexed(245)))
            .title(Line::from(" diagrams · d closes "))
            .style(Style::new().bg(Color::Indexed(234)).fg(Color::Indexed(252)));
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.width < 16 || inner.height < 6 {
            Paragraph::new("enlarge").render(inner, buf);
            return;
        }
        // Side by side when each half is about square on the screen (cells are twice as tall
        // as wide), else one above the other.
        let areas = if inner.width >= 4 * inner.height {
            Layout::horizontal([Constraint::Fill(1); 2]).split(inner)
        } else {
            Layout::vertical([Constraint::Fill(1); 2]).split(inner)
        };
        for (axes, rect) in DIAGRAMS.iter().zip(areas.iter()) {
            let series = self.series(*axes);
            render_chart(*axes, &series, *rect, buf);
        }
        if self.verdicts.is_none() && self.pattern_count() > 0 {
            let note = " outlines: classifying… ";
            let x = inner.right().saturating_sub(note.chars().count() as u16);
            buf.set_string(x, inner.y, note, Style::new().fg(Color::Indexed(220)));
        }
    }

    fn series(&self, axes: DiagramAxes) -> Series {
        let at = |p: glam::DVec2| (p.x, p.y);
        let outlines = self
            .verdicts
            .iter()
            .flat_map(|v| &v.patterns)
            .filter(|p| self.scene.solids.get(p.solid).is_some_and(|s| s.visible))
            .map(|p| {
                let k = DIAGRAMS.iter().position(|&d| d == axes).unwrap_or(0);
                let color = self.color.color(self.scene.solids[p.solid].color.0);
                (
                    color,
                    p.outlines[k]
                        .iter()
                        .map(|l| l.iter().copied().map(at).collect())
                        .collect(),
                )
            })
            .collect();
        let mut sets: Vec<Option<usize>> = self.samples.iter().map(|s| s.set).collect();
        sets.sort_unstable();
        sets.dedup();
        let samples = sets
            .into_iter()
            .flat_map(|set| [Some(true), Some(false), None].map(|inside| (set, inside)))
            .map(|(set, inside)| {
                let points = self
                    .samples
                    .iter()
                    .filter(|s| {
                        s.set == set
                            && s.inside == inside
                            && (s.cr_num_defined || axes != DiagramAxes::CrMg)
                    })
                    .map(|s| at(axes.of_ratios(s.ratios)))
                    .collect();
                let rgb = set
                    .and_then(|k| self.scene.solids.get(k))
                    .map_or(UNCLASSIFIED, |s| s.color);
                let marker = if inside == Some(true) {
                    Marker::Dot
                } else {
                    Marker::Braille
                };
                (self.color.color(rgb.0), marker, points)
            })
            .collect();
        let picked = self
            .picked
            .and_then(|k| self.samples.get(k))
            .map(|s| at(axes.of_ratios(s.ratios)))
            .into_iter()
            .collect();
        Series {
            outlines,
            samples,
            picked,
        }
    }
}

/// One diagram: its title line (`Cr# against Mg#`), then the plot with its axes, ticks at 0,
/// ½ and 1.
fn render_chart(axes: DiagramAxes, series: &Series, area: Rect, buf: &mut Buffer) {
    let mut datasets: Vec<Dataset<'_>> = Vec::new();
    for (color, lines) in &series.outlines {
        for line in lines {
            datasets.push(
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(*color))
                    .data(line),
            );
        }
    }
    for (color, marker, points) in &series.samples {
        datasets.push(
            Dataset::default()
                .marker(*marker)
                .graph_type(GraphType::Scatter)
                .style(Style::new().fg(*color))
                .data(points),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(Marker::Block)
            .graph_type(GraphType::Scatter)
            .style(
                Style::new()
                    .fg(Color::Indexed(231))
                    .add_modifier(Modifier::BOLD),
            )
            .data(&series.picked),
    );
    // The names go in a title line above the plot: an axis title inside it would cover the
    // points at its corners (Cr# 1 at a low Mg#, the chromite corner, is common).
    let (x_name, y_name) = axes.names();
    let [title, plot] = Layout::vertical([Constraint::Length(1), Constraint::Fill(1)]).areas(area);
    let names = format!("{y_name} against {x_name}");
    Paragraph::new(Line::from(names).centered())
        .style(Style::new().fg(Color::Indexed(252)))
        .render(title, buf);
    let ticks = || ["0", "0.5", "1"].map(Line::from).to_vec();
    let axis_style = Style::new().fg(Color::Indexed(245));
    Chart::new(datasets)
        .x_axis(
            Axis::default()
                .style(axis_style)
                .bounds([0.0, 1.0])
                .labels(ticks()),
        )
        .y_axis(
            Axis::default()
                .style(axis_style)
                .bounds([0.0, 1.0])
                .labels(ticks()),
        )
        .render(plot, buf);
}
