//! `prismview bench [--json] [--plot FILE.png] [--peers [DIR]] [SCENE]` (DESIGN.md §12, §14):
//! the speed-against-error table of [`crate::bench`], and the two-sphere section of
//! [`crate::bench::peers`].
//!
//! Without SCENE arguments it measures the embedded demo scene and, when the real data folder
//! is present, the Norilsk–Talnakh scene of [`norilsk_scene`]; with them, that scene only. The
//! two-sphere section runs without SCENE arguments or with `--peers`; `--peers` also runs the
//! peers' scripts on it (their environment is made by their `setup.sh` when missing) and
//! reports the ratios against the §14 goals.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::bench::end_to_end::{self, EndToEnd, EndToEndPlan, Split};
use crate::bench::peers::{self, OwnFigures, PeerFigures, TwoSpheres};
use crate::bench::plot::{encode_speed_error_plot, PlotPoint};
use crate::bench::{bench_scene, BenchPlan, BenchRow};
use crate::composition::{read_samples, ReadOptions, SampleTable};
use crate::io::output::StagedFile;
use crate::scene::{OrbitView, Scene, SceneSolid};
use crate::solid::pattern::fit::{fit_pattern, FitOptions};
use crate::solid::samples::{SampleSolid, SampleSolidOptions};
use crate::solid::PatternSolid;
use crate::solid::SolidKind;

/// The real data file, and the column that splits it into a historical set and new analyses.
pub const REAL_DATA_FILE: &str = "Schoneveld2020.csv";
const SPLIT_COLUMN: &str = "Reference";
/// Rows whose `Reference` is this are the historical trend; the others ("This Study") are the
/// new analyses.
const HISTORICAL: &str = "Barnes and Kunilov, 2000";

/// The real-data scene's name in the rows.
const NORILSK: &str = "norilsk";

/// Options of `bench`.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchArgs {
    /// Print `{"rows": [...]}` instead of a table.
    pub json: bool,
    /// Also write a plot of render time against error.
    pub plot: Option<PathBuf>,
    /// Where the real data lives (its absence is a note, not an error).
    pub data_dir: PathBuf,
    /// The peers' folder (../shared/peers), to run them beside the two-sphere section.
    pub peers: Option<PathBuf>,
}

/// Runs of the peers in the two-sphere section: best of this many (seconds of each peer's
/// runs).
const PEER_RUNS: usize = 5;
/// prismview's runs there: best of at least 7 and of at least 2 s of runs, about the span the
/// peers' runs take, so that a slow second of a shared machine weighs on both sides alike
/// (seven runs alone take a fraction of a second, which one slow stretch could cover whole).
const TWO_SPHERE_SAMPLING: peers::Sampling = peers::Sampling {
    runs: 7,
    seconds: 2.0,
};

/// The two-sphere section's figures.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TwoSphereSection {
    pub prismview: OwnFigures,
    pub peers: Option<PeerFigures>,
    /// Embree's listing time over prismview's thickness image (§14 goal: ≥ 20).
    pub thickness_ratio: Option<f64>,
    /// VTK's frame over prismview's finished frame (§14 goal: ≥ 25).
    pub frame_ratio: Option<f64>,
}

/// Runs the bench on `given` (a scene and its name) or on the default scenes.
pub fn run(args: &BenchArgs, given: Option<(String, Scene)>) -> anyhow::Result<()> {
    let two_spheres = given.is_none() || args.peers.is_some();
    // The peers' environment first: a missing folder fails at once, and an install happens
    // before the measurements, not between them.
    let peers = match &args.peers {
        Some(dir) => Some((dir.as_path(), peers::peers_python(dir)?)),
        None => None,
    };
    // So is an unwritable --plot path.
    let plot = args.plot.as_deref().map(StagedFile::create).transpose()?;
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
                crate::text::eprintln(format_args!("bench: {what}"));
            } else {
                bar.set_message(what.to_string());
            }
        }));
        bar.finish_and_clear();
    }
    let section = if two_spheres {
        Some(two_sphere_section(peers.clone())?)
    } else {
        None
    };
    // README's example end to end, beside the Python way: with the peers and the real scene.
    let mut whole = Vec::new();
    let norilsk = scenes.iter().find(|(n, _)| n == NORILSK);
    if let (Some((dir, python)), Some((_, scene))) = (&peers, norilsk) {
        whole.push(end_to_end_section(
            &args.data_dir,
            dir,
            python,
            scene,
            &plan,
            &rows,
        )?);
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let mut json = serde_json::json!({ "rows": rows });
        if let Some(section) = &section {
            json["two_spheres"] = serde_json::to_value(section)?;
        }
        if !whole.is_empty() {
            let by_scene: serde_json::Map<String, serde_json::Value> = whole
                .iter()
                .map(|e| Ok((e.scene.clone(), serde_json::to_value(e)?)))
                .collect::<Result<_, serde_json::Error>>()?;
            json["end_to_end"] = by_scene.into();
        }
        serde_json::to_writer(&mut out, &json)?;
        writeln!(out)?;
    } else {
        write!(out, "{}", table(&rows))?;
        if let Some(section) = &section {
            write!(out, "\n{}", two_sphere_table(section))?;
        }
        for e in &whole {
            write!(out, "\n{}", end_to_end_table(e))?;
        }
    }
    if let Some(mut file) = plot {
        let shown = file.path().display().to_string();
        encode_speed_error_plot(file.writer(), &plot_points(&rows)).context(shown.clone())?;
        file.commit()?;
        crate::text::eprintln(format_args!("plot written to {shown}"));
    }
    Ok(())
}

/// Measures the two-sphere scene at 1920×1080, and beside it the peers of the folder given,
/// with its python.
fn two_sphere_section(peers: Option<(&Path, PathBuf)>) -> anyhow::Result<TwoSphereSection> {
    let note = |what: &str| crate::text::eprintln(format_args!("bench: two spheres: {what}"));
    note("prismview");
    let spheres = TwoSpheres::new(1920, 1080);
    let analytic = spheres.analytic_thickness();
    let (ours, _) = peers::measure(&spheres, &analytic, TWO_SPHERE_SAMPLING)?;
    let peer = match peers {
        None => None,
        Some((dir, python)) => {
            let work = std::env::temp_dir().join("prismview-peers");
            note(&format!(
                "Open3D/Embree and VTK (inputs and outputs in {})",
                work.display()
            ));
            Some(peers::run_peers(
                &python, dir, &work, &spheres, &analytic, PEER_RUNS,
            )?)
        }
    };
    Ok(TwoSphereSection {
        thickness_ratio: peer.as_ref().map(|p| p.embree_listing_s / ours.thickness_s),
        frame_ratio: peer.as_ref().map(|p| p.vtk_frame_s / ours.frame_s),
        prismview: ours,
        peers: peer,
    })
}

/// README's Norilsk example end to end: the data file split as README splits it, prismview's
/// `render` of it against the Python pipeline on the same sets, with `render`'s default camera
/// for `scene` (the bench's orbit framing the scene's data) at the bench's frame size; the
/// errors are those of the default level's row of the Norilsk scene in `rows`.
fn end_to_end_section(
    data_dir: &Path,
    peers_dir: &Path,
    python: &Path,
    scene: &Scene,
    plan: &BenchPlan,
    rows: &[BenchRow],
) -> anyhow::Result<EndToEnd> {
    eprintln!(
        "bench: end to end: prismview render and {}",
        end_to_end::PEER_SCRIPT
    );
    let exe = std::env::current_exe().context("the prismview binary's path")?;
    let errors = rows
        .iter()
        .find(|r| r.scene == NORILSK && r.default)
        .map_or((f64::NAN, f64::NAN), |r| (r.p99_rel, r.max_rel));
    let (w, h) = plan.frame_size;
    let work = std::env::temp_dir().join("prismview-end-to-end");
    let e2e = EndToEndPlan {
        exe: &exe,
        data: &data_dir.join(REAL_DATA_FILE),
        split: Split {
            column: SPLIT_COLUMN,
            pattern_value: HISTORICAL,
        },
        camera: &OrbitView {
            focus: scene.focus(),
            ..plan.view
        }
        .camera(w, h),
        python,
        peers: peers_dir,
        work: &work,
    };
    end_to_end::measure(NORILSK, &e2e, errors)
}

/// The end-to-end section as text.
pub fn end_to_end_table(e: &EndToEnd) -> String {
    format!(
        "end to end, README's {} example at {}×{}:\n  \
         prismview render, whole command, best of {}: {:.2} s  the Python way (KDE, marching \
         cubes, depth peeling; {}), best of {}: {:.2} s  {:.1}×\n  \
         the default level's thickness error / prism height: p99 {:.1e}, max {:.1e}\n  \
         (in {}: {})\n",
        e.scene,
        e.width,
        e.height,
        end_to_end::OWN_RUNS,
        e.prismview_s,
        end_to_end::PEER_SCRIPT,
        end_to_end::PEER_RUNS,
        e.peer_s,
        e.ratio,
        e.p99_rel,
        e.max_rel,
        e.work,
        e.command
    )
}

/// The two-sphere section as text.
pub fn two_sphere_table(s: &TwoSphereSection) -> String {
    let o = &s.prismview;
    let ms = |t: f64| format!("{:.1} ms", t * 1e3);
    let errors = |e: &crate::bench::accuracy::ThicknessError| {
        format!(
            "mean {:.1e}, p99 {:.1e}, max {:.1e}",
            e.mae_rel, e.p99_rel, e.max_rel
        )
    };
    let mut t = format!(
        "two spheres of ../shared/peers: {} triangles, {}×{}, {} threads; prismview best of {} \
         and {} runs (at least {} s each), the peers best of {PEER_RUNS}\n",
        o.triangles,
        o.width,
        o.height,
        o.threads,
        o.thickness_runs,
        o.frame_runs,
        TWO_SPHERE_SAMPLING.seconds
    );
    let ratio = |r: Option<f64>, goal: f64| {
        r.map_or(String::new(), |r| format!("  {r:.1}× (goal {goal}×)"))
    };
    let (embree, vtk) = match &s.peers {
        Some(p) => (
            format!("  Embree listing {}", ms(p.embree_listing_s)),
            format!("  VTK depth peeling {}", ms(p.vtk_frame_s)),
        ),
        None => (String::new(), String::new()),
    };
    t += &format!(
        "  thickness image    prismview {}{embree}{}\n",
        ms(o.thickness_s),
        ratio(s.thickness_ratio, peers::THICKNESS_GOAL)
    );
    t += &format!(
        "  translucent frame  prismview {}{vtk}{}\n",
        ms(o.frame_s),
        ratio(s.frame_ratio, peers::FRAME_GOAL)
    );
    t += &format!(
        "  thickness error / scene size vs the analytic chords: prismview {}",
        errors(&o.error)
    );
    if let Some(p) = &s.peers {
        t += &format!("; Embree {}", errors(&p.embree_error));
    }
    t += &format!(
        "\n  unbalanced pixels {}, NaN pixels {}\n",
        o.unbalanced_pixels, o.nan_pixels
    );
    if s.peers.is_none() {
        t += "  (--peers runs Open3D/Embree and VTK from ../shared/peers beside it, for the ratios)\n";
    }
    t
}

/// The demo scene, and the real-data scene when `data_dir` holds it.
fn default_scenes(data_dir: &Path) -> anyhow::Result<Vec<(String, Scene)>> {
    let demo = crate::scene::load::load(&Default::default())?.scene;
    let mut scenes = vec![("demo".to_string(), demo)];
    let real = data_dir.join(REAL_DATA_FILE);
    if real.is_file() {
        scenes.push((NORILSK.to_string(), norilsk_scene(&real)?));
    } else {
        crate::text::eprintln(format_args!(
            "note: {} is absent; the bench measures the demo scene only",
            real.display()
        ));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::accuracy::ThicknessError;

    fn section(peers: Option<PeerFigures>) -> TwoSphereSection {
        let error = ThicknessError {
            mae_rel: 7.7e-5,
            p99_rel: 3.3e-4,
            max_rel: 9.2e-4,
            silhouette_px: 0,
            counted: 1,
        };
        TwoSphereSection {
            prismview: OwnFigures {
                width: 1920,
                height: 1080,
                threads: 2,
                triangles: 163_840,
                fragments: 1,
                unbalanced_pixels: 0,
                nan_pixels: 0,
                thickness_s: 0.025,
                thickness_runs: 81,
                frame_s: 0.040,
                frame_runs: 50,
                error,
            },
            thickness_ratio: peers.as_ref().map(|p| p.embree_listing_s / 0.025),
            frame_ratio: peers.as_ref().map(|p| p.vtk_frame_s / 0.040),
            peers,
        }
    }

    #[test]
    fn the_two_sphere_section_shows_the_ratios_when_the_peers_ran() {
        let alone = two_sphere_table(&section(None));
        assert!(alone.contains("prismview 25.0 ms") && alone.contains("prismview 40.0 ms"));
        assert!(alone.contains("best of 81 and 50 runs"), "{alone}");
        assert!(
            alone.contains("--peers") && !alone.contains("goal"),
            "{alone}"
        );
        let peers = PeerFigures {
            embree_listing_s: 0.5,
            embree_with_sums_s: 1.0,
            embree_error: ThicknessError::default(),
            vtk_frame_s: 1.2,
        };
        let side_by_side = two_sphere_table(&section(Some(peers)));
        assert!(
            side_by_side.contains("Embree listing 500.0 ms  20.0× (goal 20×)"),
            "{side_by_side}"
        );
        assert!(
            side_by_side.contains("VTK depth peeling 1200.0 ms  30.0× (goal 25×)"),
            "{side_by_side}"
        );
        assert!(!side_by_side.contains("--peers"));
        let json = serde_json::to_value(section(None)).unwrap();
        assert!(json["peers"].is_null() && json["thickness_ratio"].is_null());
        assert_eq!(json["prismview"]["frame_s"], 0.04);
    }
}
