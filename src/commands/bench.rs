//! `prismview bench [--json] [--plot FILE.png] [SCENE]` (DESIGN.md §12): the speed-against-error
//! table of [`crate::analysis::bench`].
//!
//! Without SCENE arguments it measures the embedded demo scene and, when the real data folder
//! is present, the Norilsk–Talnakh scene of [`norilsk_scene`]; with them, that scene only.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::analysis::bench::{bench_scene, BenchPlan, BenchRow};
use crate::composition::{read_samples, ReadOptions, SampleTable};
use crate::io::plot::{write_speed_error_plot, PlotPoint};
use crate::scene::{Scene, SceneSolid, SolidKind};
use crate::solid::fit::{fit_pattern, FitOptions};
use crate::solid::samples::{SampleSolid, SampleSolidOptions};
use crate::solid::PatternSolid;

/// The real data file, and the column that splits it into a historical set and new analyses.
pub const REAL_DATA_FILE: &str = "Schoneveld2020.csv";
const SPLIT_COLUMN: &str = "Reference";
/// Rows whose `Reference` is this are the historical trend; the others ("This Study") are the
/// new analyses.
const HISTORICAL: &str = "Barnes and Kunilov, 2000";

/// Options of `bench`.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchArgs {
    /// Print `{"rows": [...]}` instead of a table.
    pub json: bool,
    /// Also write a plot of render time against error.
    pub plot: Option<PathBuf>,
    /// Where the real data lives (its absence is a note, not an error).
    pub data_dir: PathBuf,
}

/// Runs the bench on `given` (a scene and its name) or on the default scenes.
pub fn run(args: &BenchArgs, given: Option<(String, Scene)>) -> anyhow::Result<()> {
    let scenes = match given {
        Some(named) => vec![named],
        None => default_scenes(&args.data_dir)?,
    };
    let plan = BenchPlan::default();
    let mut rows = Vec::new();
    for (name, scene) in &scenes {
        let bar = progress_bar();
        rows.extend(bench_scene(name, scene, &plan, &mut |done, total, what| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            if bar.is_hidden() {
                eprintln!("bench: {what}");
            } else {
                bar.set_message(what.to_string());
            }
        }));
        bar.finish_and_clear();
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer(&mut out, &serde_json::json!({ "rows": rows }))?;
        writeln!(out)?;
    } else {
        write!(out, "{}", table(&rows))?;
    }
    if let Some(path) = &args.plot {
        write_speed_error_plot(path, &plot_points(&rows))?;
        eprintln!("plot written to {}", path.display());
    }
    Ok(())
}

/// The demo scene, and the real-data scene when `data_dir` holds it.
fn default_scenes(data_dir: &Path) -> anyhow::Result<Vec<(String, Scene)>> {
    let demo = crate::scene::load::load(&Default::default())?.scene;
    let mut scenes = vec![("demo".to_string(), demo)];
    let real = data_dir.join(REAL_DATA_FILE);
    if real.is_file() {
        scenes.push(("norilsk".to_string(), norilsk_scene(&real)?));
    } else {
        eprintln!(
            "note: {} is absent; the bench measures the demo scene only",
            real.display()
        );
    }
    Ok(scenes)
}

/// The real-data scene: a pattern fitted (90 % coverage) to the historical analyses of
/// Barnes & Kunilov (2000) in Schoneveld et al. (2020)'s compilation, and the sample solid of
/// that compilation's new analyses ("This Study").
pub fn norilsk_scene(path: &Path) -> anyhow::Result<Scene> {
    let table = read_samples(path, &ReadOptions::default())?;
    let (historical, new) = split(&table)
        .with_context(|| format!("{}: no `{SPLIT_COLUMN}` column to split", table.source))?;
    let spec = fit_pattern(&historical, &FitOptions::default())
        .with_context(|| format!("{}: fitting the historical trend", table.source))?;
    let pattern = PatternSolid::new(spec.degree, &spec.prism_rings())
        .with_context(|| format!("{}: the fitted trend", table.source))?;
    let samples = SampleSolid::build(&new, &SampleSolidOptions::default())
        .with_context(|| format!("{}: the sample solid of the new analyses", table.source))?;
    let mut scene = Scene::default();
    scene.solids.push(SceneSolid::new(
        "Barnes & Kunilov 2000 trend",
        SolidKind::Pattern,
        Arc::new(pattern),
    ));
    scene.solids.push(SceneSolid::new(
        "Schoneveld 2020 new analyses",
        SolidKind::Samples,
        Arc::new(samples),
    ));
    Ok(scene)
}

/// Prism points of the historical rows and of the others.
fn split(table: &SampleTable) -> Option<(Vec<glam::DVec3>, Vec<glam::DVec3>)> {
    let column = table.text_headers.iter().position(|h| h == SPLIT_COLUMN)?;
    let (historical, new): (Vec<_>, Vec<_>) = table
        .rows
        .iter()
        .partition(|r| r.text.get(column).is_some_and(|t| t == HISTORICAL));
    let points = |rows: Vec<&crate::composition::SampleRow>| rows.iter().map(|r| r.prism).collect();
    Some((points(historical), points(new)))
}

fn progress_bar() -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1);
    if let Ok(style) = ProgressStyle::with_template("bench {bar:30} {pos}/{len} {msg}") {
        bar.set_style(style);
    }
    bar
}

/// The human-readable table.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = format!(
        "{:<8} {:<9} {:>5} {:>9} {:>9} {:>11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6}\n",
        "scene",
        "engine",
        "level",
        "max_err",
        "triangles",
        "tessellate",
        "1080p",
        "terminal",
        "mae",
        "p99",
        "max",
        "sil_px"
    );
    for r in rows {
        let level = r.level.map_or("-".into(), |l| l.to_string());
        let big = r
            .render_ms_1080p
            .map_or("-".into(), |t| format!("{t:.1}ms"));
        s += &format!(
            "{:<8} {:<9} {:>5} {:>9.1e} {:>9} {:>9.1}ms {:>9} {:>7.2}ms {:>9.1e} {:>9.1e} {:>9.1e} {:>6}{}\n",
            r.scene,
            r.engine.as_str(),
            level,
            r.max_error,
            r.triangles,
            r.tessellate_ms,
            big,
            r.render_ms_terminal,
            r.mae_rel,
            r.p99_rel,
            r.max_rel,
            r.silhouette_px,
            if r.default { "  ← default" } else { "" }
        );
    }
    s += "errors: |thickness − reference| / prism height at 480×270, outside a one-pixel silhouette band\n";
    s
}

/// Render time at 1080p against the p99 error, one series per scene and engine.
fn plot_points(rows: &[BenchRow]) -> Vec<PlotPoint> {
    rows.iter()
        .filter_map(|r| {
            Some(PlotPoint {
                series: format!("{} {}", r.scene, r.engine.as_str()),
                x: r.p99_rel,
                y: r.render_ms_1080p?,
                label: r.level.map(|l| l.to_string()),
            })
        })
        .collect()
}
