//! The working view on ratatui's TestBackend: the sample table and its keys, the classic
//! views, the diagrams, the skipped rows, opening a file, and saving the CSV, the camera and
//! PNGs. The scene is real (the demo pattern, and the demo samples with two bad rows added)
//! so the classification is; the picture comes from the test double of `tui_app`.

use std::path::{Path, PathBuf};

use crossterm::event::{KeyCode, MouseButton, MouseEventKind};
use prismview::analysis::classified::inputs_from_tables;
use prismview::commands::classify::{self, ClassifyArgs};
use prismview::scene::{self, Camera, ClassicView, SceneSource};
use prismview::tui::app::layout::{Panel, Screen};
use prismview::tui::canvas::render_size;
use prismview::tui::{App, Graphics, UiState};
use ratatui::layout::Rect;
use ratatui::style::Color;

use crate::tui_app::{gradient, settings, Harness};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const W: u16 = 140;
const H: u16 = 44;

/// The demo samples with a row whose Al2O3 is not a number (field 4) and one of zeros.
fn write_samples(dir: &Path) -> PathBuf {
    let mut text = std::fs::read_to_string(Path::new(ROOT).join("data/demo-samples.csv")).unwrap();
    text += "BAD-1,A,0.7,oops,40,35,0.3,8,0\nBAD-2,A,0,0,0,0,0,0,0\n";
    let path = dir.join("demo.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn source(dir: &Path) -> SceneSource {
    SceneSource {
        patterns: vec![Path::new(ROOT).join("data/demo-pattern.toml")],
        samples: vec![write_samples(dir)],
        ..SceneSource::default()
    }
}

/// The app on the scene of [`source`], classified, on a `W`×`H` terminal.
fn harness() -> Harness {
    let dir = tempfile::tempdir().unwrap();
    let source = source(dir.path());
    harness_on(dir, &source)
}

/// The app on `source`, saving into `dir`, on a `W`×`H` terminal.
fn harness_on(dir: tempfile::TempDir, source: &SceneSource) -> Harness {
    let loaded = scene::load(source).unwrap();
    let app = App::new(loaded, gradient, settings(Graphics::Halfblock, dir.path()));
    Harness::of(app, dir, W, H)
}

/// The cells of the diagrams panel that mark the selected sample (white blocks).
fn selection_marks(h: &Harness) -> usize {
    let area = panel_area(h, Panel::Diagrams);
    let buf = h.terminal.backend().buffer();
    (area.y..area.bottom())
        .flat_map(|y| (area.x..area.right()).map(move |x| (x, y)))
        .filter(|&p| buf[p].symbol() == "█" && buf[p].fg == Color::Indexed(231))
        .count()
}

/// The table's body rows on screen: the lines of the table panel below its header.
fn table_lines(h: &Harness) -> Vec<String> {
    let area = panel_area(h, Panel::Table);
    (area.y + 2..area.bottom() - 1)
        .map(|y| {
            let line = h.line(y);
            line.chars()
                .skip(area.x as usize + 1)
                .take(area.width as usize - 2)
                .collect::<String>()
        })
        .filter(|l| !l.trim().is_empty())
        .collect()
}

fn panel_area(h: &Harness, p: Panel) -> Rect {
    Screen::of(Rect::new(0, 0, W, H), h.app.panels())
        .panel(p)
        .expect("the panel is laid out")
}

/// The number in column `k` (split on spaces) of a table line.
fn field(line: &str, k: usize) -> f64 {
    line.split_whitespace().nth(k).unwrap().parse().unwrap()
}

/// The signed distance of a table line's verdict (`in -0.012`, `out +0.034`).
fn distance(line: &str) -> f64 {
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words
        .iter()
        .rposition(|w| *w == "in" || *w == "out")
        .unwrap();
    words[at + 1].parse().unwrap()
}

#[test]
fn the_table_lists_sorts_filters_and_takes_the_keys_while_it_has_the_focus() {
    let mut h = harness();
    h.key(KeyCode::Char('t'));
    assert_eq!(h.app.panels().focus(), Some(Panel::Table));
    let screen = h.screen();
    assert!(screen.contains(" demo · 96 rows "), "{screen}");
    let header = h.line(panel_area(&h, Panel::Table).y + 1);
    for column in ["sample", "line▲", "Cr#", "Fe3#", "Fe2#", "Norilsk-Tal"] {
        assert!(header.contains(column), "{column} missing from {header}");
    }
    // File order; the ratios and verdicts of the file's first row.
    let table =
        prismview::composition::read_samples(&h.dir().join("demo.csv"), &Default::default())
            .unwrap();
    let lines = table_lines(&h);
    assert!(lines[0].starts_with("DEMO-A01 "), "{}", lines[0]);
    let r = table.rows[0].ratios;
    assert_eq!(field(&lines[0], 1), 2.0, "line 2");
    assert_eq!(field(&lines[0], 2), (r.cr_num * 1e3).round() / 1e3);
    assert_eq!(field(&lines[0], 3), (r.fe3_num * 1e3).round() / 1e3);
    assert_eq!(field(&lines[0], 4), (r.fe2_num * 1e3).round() / 1e3);
    let marks = h.app.scene().samples.clone();
    for (line, mark) in lines.iter().zip(&marks) {
        let inside = mark.inside_pattern.unwrap();
        assert_eq!(line.contains(" in "), inside, "{line}");
        assert_eq!(distance(line) <= 0.0, inside, "{line}");
    }

    // `<` from the start: the farthest outside first.
    h.key(KeyCode::Char('<'));
    let header = h.line(panel_area(&h, Panel::Table).y + 1);
    assert!(header.contains('▼'), "{header}");
    let d: Vec<f64> = table_lines(&h).iter().map(|l| distance(l)).collect();
    assert!(d.windows(2).all(|w| w[0] >= w[1]), "{d:?}");
    assert!(d[0] > 0.0);
    // Back to file order, then on to Cr# down.
    h.key(KeyCode::Char('>'));
    assert!(table_lines(&h)[0].starts_with("DEMO-A01 "));
    for _ in 0..5 {
        h.key(KeyCode::Char('>'));
    }
    let header = h.line(panel_area(&h, Panel::Table).y + 1);
    assert!(header.contains("Cr#▼"), "{header}");
    let cr: Vec<f64> = table_lines(&h).iter().map(|l| field(l, 2)).collect();
    assert!(cr.windows(2).all(|w| w[0] >= w[1]), "{cr:?}");

    // Outside only.
    let outside = marks
        .iter()
        .filter(|m| m.inside_pattern == Some(false))
        .count();
    assert!(outside > 0 && outside < 96);
    h.key(KeyCode::Char('x'));
    assert!(h
        .screen()
        .contains(&format!(" demo · {outside} rows · outside only ")));
    assert!(table_lines(&h).iter().all(|l| l.contains(" out ")));
    h.key(KeyCode::Char('x'));
    for _ in 0..5 {
        h.key(KeyCode::Char('<'));
    }
    assert!(h.line(panel_area(&h, Panel::Table).y + 1).contains("line▲"));

    // ↓ selects the first row; the status line names it with its ratios.
    assert_eq!(h.app.picked(), None);
    h.key(KeyCode::Down);
    assert_eq!(h.app.picked(), Some(0));
    let s = h.status();
    assert!(s.contains("◉ DEMO-A01 · Cr# "), "{s}");
    assert!(s.contains(&format!("Fe3# {:.3}", r.fe3_num)), "{s}");
    assert!(
        s.contains("yaw 30° pitch 20°"),
        "the view did not turn: {s}"
    );
    h.key(KeyCode::PageDown);
    let page = table_lines(&h).len();
    assert_eq!(h.app.picked(), Some(page));
    h.key(KeyCode::End);
    assert_eq!(h.app.picked(), Some(95));
    assert!(
        table_lines(&h).last().unwrap().starts_with("DEMO-B40 "),
        "kept in sight"
    );
    h.key(KeyCode::Home);
    assert_eq!(h.app.picked(), Some(0));
    // Tab gives the keys back to the view; t takes them again; Esc closes, then quits.
    h.key(KeyCode::Tab);
    assert_eq!(h.app.panels().focus(), None);
    assert!(h.app.panels().is_open(Panel::Table));
    h.key(KeyCode::Down);
    assert!(h.status().contains("pitch 15°"), "{}", h.status());
    assert_eq!(h.app.picked(), Some(0));
    h.key(KeyCode::Char('t'));
    assert_eq!(h.app.panels().focus(), Some(Panel::Table));
    h.key(KeyCode::Esc);
    assert!(!h.app.panels().is_open(Panel::Table));
    assert_eq!(h.app.ui(), UiState::Viewing);
    h.key(KeyCode::Esc);
    assert_eq!(h.app.ui(), UiState::Quit);
}

/// The cell (column, row) where mark `k` is drawn in the view.
fn cell_of_mark(h: &Harness, k: usize) -> (u16, u16) {
    let view = Screen::of(Rect::new(0, 0, W, H), h.app.panels())
        .view
        .unwrap();
    let (w, hp) = render_size(Graphics::Halfblock, view, (10, 20));
    let camera = h.app.camera_at(w, hp);
    let (x, y, _) = camera.project(h.app.scene().samples[k].position);
    (
        view.x + (x / w as f64 * view.width as f64) as u16,
        view.y + (y / hp as f64 * view.height as f64) as u16,
    )
}

/// Whether a cell within two columns and a row of `at` shows white (the selection's ring).
fn white_near(h: &Harness, at: (u16, u16)) -> bool {
    let buf = h.terminal.backend().buffer();
    let white = Color::Rgb(255, 255, 255);
    (at.0.saturating_sub(3)..=at.0 + 3).any(|x| {
        (at.1.saturating_sub(2)..=at.1 + 2).any(|y| {
            let c = &buf[(x, y)];
            c.fg == white || c.bg == white
        })
    })
}

#[test]
fn a_click_on_a_marker_selects_its_row_and_the_picture_rings_it() {
    let mut h = harness();
    h.key(KeyCode::Char('t'));
    // The mark farthest (on screen) from every other, so that a click means it alone.
    let cells: Vec<(u16, u16)> = (0..96).map(|k| cell_of_mark(&h, k)).collect();
    let lonely = (0..96)
        .max_by_key(|&k| {
            cells
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, c)| {
                    let dx = c.0 as i32 - cells[k].0 as i32;
                    let dy = 2 * (c.1 as i32 - cells[k].1 as i32);
                    dx * dx + dy * dy
                })
                .min()
                .unwrap()
        })
        .unwrap();
    let at = cells[lonely];
    assert!(!white_near(&h, at), "no ring before");
    h.mouse(MouseEventKind::Down(MouseButton::Left), at.0, at.1);
    h.mouse(MouseEventKind::Up(MouseButton::Left), at.0, at.1);
    assert_eq!(h.app.picked(), Some(lonely));
    assert!(white_near(&h, at), "the ring");
    let name = h.app.scene().samples[lonely].label.clone();
    let selected: Vec<String> = {
        let area = panel_area(&h, Panel::Table);
        let buf = h.terminal.backend().buffer();
        (area.y + 2..area.bottom() - 1)
            .filter(|&y| buf[(area.x + 2, y)].bg == Color::Indexed(24))
            .map(|y| h.line(y))
            .collect()
    };
    assert_eq!(selected.len(), 1, "one row highlighted");
    assert!(selected[0].contains(&name), "{selected:?}");
    assert!(
        h.status().contains(&format!("◉ {name} · Cr# ")),
        "{}",
        h.status()
    );
}

#[test]
fn v_steps_through_the_classic_views_and_back_to_the_orbit() {
    let mut h = harness();
    let names: Vec<&str> = ClassicView::ALL.iter().map(|v| v.name()).collect();
    for name in &names {
        h.key(KeyCode::Char('v'));
        assert!(h.status().contains(name), "{name}: {}", h.status());
        assert!(h.status().contains("ortho"), "{}", h.status());
    }
    h.key(KeyCode::Char('v'));
    assert!(
        h.status().contains("yaw 30° pitch 20° │ zoom 1.00 │"),
        "{}",
        h.status()
    );
    // The base: straight down, orthographic.
    h.key(KeyCode::Char('v'));
    let c = h.app.camera_at(400, 300);
    assert_eq!(c, ClassicView::Base.camera(400, 300, 1.0));
    // Zoom stays in the view; a turn leaves it for the orbit that looks the same way.
    h.key(KeyCode::Char('+'));
    assert!(h.status().contains("zoom 1.15 ortho"), "{}", h.status());
    h.key(KeyCode::Left);
    assert!(h.status().contains("pitch 89°"), "{}", h.status());
}

#[test]
fn the_diagrams_show_axes_samples_outlines_and_the_selection() {
    let mut h = harness();
    h.key(KeyCode::Char('d'));
    assert_eq!(h.app.panels().focus(), None, "the diagrams take no keys");
    let area = panel_area(&h, Panel::Diagrams);
    let text: String = (area.y..area.bottom()).map(|y| h.line(y) + "\n").collect();
    for label in ["Mg#", "Cr#", "Fe3#", "0.5"] {
        assert!(text.contains(label), "{label} missing:\n{text}");
    }
    let buf = h.terminal.backend().buffer();
    let cells = |want: Color, glyph: fn(char) -> bool| {
        (area.y..area.bottom())
            .flat_map(|y| (area.x..area.right()).map(move |x| (x, y)))
            .filter(|&p| {
                let c = &buf[p];
                c.fg == want && c.symbol().chars().all(glyph)
            })
            .count()
    };
    let braille = |ch: char| ('\u{2800}'..='\u{28FF}').contains(&ch);
    let rgb = |k: usize| {
        let [r, g, b] = h.app.scene().solids[k].color.0;
        Color::Rgb(r, g, b)
    };
    assert!(cells(rgb(0), braille) > 20, "the outlines");
    // Samples in their set's colour: dots inside the pattern, braille points outside it.
    assert!(cells(rgb(1), |ch| ch == '•') > 5, "samples inside");
    assert!(cells(rgb(1), braille) > 5, "samples outside");
    // The table's selection is marked in both diagrams.
    h.key(KeyCode::Char('t'));
    h.key(KeyCode::Down);
    assert_eq!(selection_marks(&h), 2, "one mark a diagram");
    h.key(KeyCode::Char('d'));
    assert!(!h.app.panels().is_open(Panel::Diagrams));
}

#[test]
fn samples_at_the_diagrams_corners_stay_in_sight() {
    // Chromite at Mg# 0.02 (Cr# 1: the top left of Cr# × Mg#) and spinel at Mg# 1 (the bottom
    // right of both), where axis titles would sit.
    let dir = tempfile::tempdir().unwrap();
    let samples = dir.path().join("corners.csv");
    std::fs::write(
        &samples,
        "name,Cr#,Fe3#,Fe2#\nchromite,1,0,0.98\nspinel,0,0,0\n",
    )
    .unwrap();
    let source = SceneSource {
        patterns: vec![Path::new(ROOT).join("data/demo-pattern.toml")],
        samples: vec![samples],
        ..SceneSource::default()
    };
    let mut h = harness_on(dir, &source);
    h.key(KeyCode::Char('d'));
    h.key(KeyCode::Char('t'));
    for row in 0..2 {
        h.key(KeyCode::Down);
        assert_eq!(selection_marks(&h), 2, "row {row}: one mark a diagram");
    }
}

#[test]
fn skipped_rows_are_counted_and_listed() {
    let mut h = harness();
    assert!(h.status().contains("2 skipped (!)"), "{}", h.status());
    h.key(KeyCode::Char('!'));
    assert_eq!(h.app.panels().focus(), Some(Panel::Skipped));
    let area = panel_area(&h, Panel::Skipped);
    let text: String = (area.y..area.bottom()).map(|y| h.line(y) + "\n").collect();
    assert!(text.contains(" 2 skipped rows "), "{text}");
    for want in [
        "file", "line", "field", "reason", "demo.csv", "98", "99", "Al2O3",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    // Field 4 for the bad number, none for the row of zeros.
    let row = |n: &str| {
        text.lines()
            .find(|l| l.contains(&format!("demo.csv {n}")))
            .unwrap()
            .to_string()
    };
    assert!(row("98").contains(" 4 "), "{}", row("98"));
    assert!(row("99").contains(" – "), "{}", row("99"));
    h.key(KeyCode::Char('!'));
    assert!(!h.app.panels().is_open(Panel::Skipped));
}

#[test]
fn o_opens_files_in_the_background_and_errors_stay_in_the_prompt() {
    let mut h = harness();
    std::fs::copy(
        Path::new(ROOT).join("data/demo-pattern.toml"),
        h.dir().join("second.toml"),
    )
    .unwrap();
    h.key(KeyCode::Char('O'));
    assert!(h.status().starts_with(" open "), "{}", h.status());
    for c in "sec".chars() {
        h.key(KeyCode::Char(c));
    }
    h.key(KeyCode::Tab);
    assert!(h.status().contains("second.toml"), "{}", h.status());
    h.key(KeyCode::Enter);
    h.draw();
    assert_eq!(h.app.scene().solids.len(), 3);
    assert!(
        h.status().contains("opened second.toml (pattern, 1 solid)"),
        "{}",
        h.status()
    );
    // Tab selects it, space hides it; the table gets its column once classified.
    for _ in 0..3 {
        h.key(KeyCode::Tab);
    }
    assert!(h.status().contains("▸ Norilsk"), "{}", h.status());
    h.key(KeyCode::Char(' '));
    assert!(!h.app.scene().solids[2].visible);
    h.key(KeyCode::Char('t'));
    let header = h.line(panel_area(&h, Panel::Table).y + 1);
    assert_eq!(header.matches("Norilsk-Tal").count(), 2, "{header}");
    h.key(KeyCode::Tab);

    // A sample set (its name begins with `q`, a letter in the prompt) and a mesh.
    std::fs::copy(
        Path::new(ROOT).join("data/demo-samples.csv"),
        h.dir().join("quartz.csv"),
    )
    .unwrap();
    let tetrahedron = "v 0.3 0.1 0.2\nv 0.6 0.1 0.2\nv 0.45 0.4 0.2\nv 0.45 0.2 0.6\n\
                       f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    std::fs::write(h.dir().join("tetra.obj"), tetrahedron).unwrap();
    for (name, kind, solids) in [("quartz.csv", "sample set", 4), ("tetra.obj", "mesh", 5)] {
        h.key(KeyCode::Char('O'));
        for c in name.chars() {
            h.key(KeyCode::Char(c));
        }
        h.key(KeyCode::Enter);
        h.draw();
        let opened = format!("opened {name} ({kind}, 1 solid)");
        assert!(h.status().contains(&opened), "{}", h.status());
        assert_eq!(h.app.scene().solids.len(), solids);
        assert_eq!(h.app.ui(), UiState::Viewing);
    }

    // A missing file and one that is not a sample file: said in the prompt, the view goes on.
    for (name, want) in [("nope.csv", "No such file"), ("second.toml2", "no usable")] {
        if name == "second.toml2" {
            std::fs::write(h.dir().join(name), "not, a\nsample, file\n").unwrap();
        }
        h.key(KeyCode::Char('O'));
        for c in name.chars() {
            h.key(KeyCode::Char(c));
        }
        h.key(KeyCode::Enter);
        h.draw();
        let s = h.status();
        assert!(
            s.starts_with(" open ") && s.contains('✗') && s.contains(want),
            "{s}"
        );
        assert_eq!(h.app.ui(), UiState::Viewing);
        h.key(KeyCode::Esc);
        assert!(!h.status().starts_with(" open "));
    }
    assert_eq!(h.app.scene().solids.len(), 5);
}

#[test]
fn c_writes_the_bytes_classify_writes_and_big_c_the_camera() {
    let mut h = harness();
    h.key(KeyCode::Char('c'));
    let csv = h.dir().join("prismview-0001.csv");
    assert!(
        h.status().contains("prismview-0001.csv (96 rows)"),
        "{}",
        h.status()
    );
    // The same files through the classify command.
    let loaded = scene::load(&source(h.dir())).unwrap();
    let out = h.dir().join("classified.csv");
    let args = ClassifyArgs {
        out: Some(out.clone()),
        summary: None,
    };
    classify::run(
        &args,
        &loaded.scene,
        &inputs_from_tables(&loaded.sample_tables),
    )
    .unwrap();
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&out).unwrap());
    h.key(KeyCode::Char('c'));
    assert!(
        h.dir().join("prismview-0002.csv").exists(),
        "a new name each time"
    );

    h.key(KeyCode::Char('v'));
    h.key(KeyCode::Char('C'));
    let json = h.dir().join("prismview-0001.json");
    assert!(h.status().contains("prismview-0001.json"), "{}", h.status());
    let camera = Camera::from_json_file(&json).unwrap();
    assert_eq!(
        camera,
        h.app.camera_at(64, 48),
        "the PNG size's camera, exactly"
    );

    // Two presses of `s` before the first PNG is written: both are.
    h.app.handle_event(crossterm::event::Event::Key(
        crossterm::event::KeyEvent::new(KeyCode::Char('s'), crossterm::event::KeyModifiers::NONE),
    ));
    h.key(KeyCode::Char('s'));
    for n in 1..=2 {
        let png = h.dir().join(format!("prismview-{n:04}.png"));
        assert_eq!(crate::common::png_size(&png), (64, 48), "{}", png.display());
    }
}

#[test]
fn panels_fit_small_terminals_or_give_the_view_the_room() {
    for (w, hh, shown) in [
        (80, 24, true),
        (60, 10, true),
        (30, 6, false),
        (20, 4, false),
    ] {
        let mut h = harness();
        h.terminal.backend_mut().resize(w, hh);
        for key in ['t', 'd', '!'] {
            h.key(KeyCode::Char(key));
        }
        let layout = Screen::of(Rect::new(0, 0, w, hh), h.app.panels());
        assert_eq!(layout.panels_hidden, !shown, "{w}×{hh}");
        let view = layout.view.unwrap();
        assert!(view.height >= 3 && view.width >= 20, "{w}×{hh}: {view:?}");
        assert_eq!(
            h.screen().contains("demo ·"),
            shown,
            "{w}×{hh}:\n{}",
            h.screen()
        );
        assert!(
            h.status().starts_with(" physical "),
            "{w}×{hh}: {}",
            h.status()
        );
    }
    let mut h = harness();
    h.key(KeyCode::Char('t'));
    h.terminal.backend_mut().resize(50, 7);
    h.draw();
    assert!(
        h.status().contains("panels need a larger terminal"),
        "{}",
        h.status()
    );
    h.terminal.backend_mut().resize(12, 3);
    h.key(KeyCode::Char('d'));
    assert!(h.screen().starts_with("prismview"), "{}", h.screen());
}
