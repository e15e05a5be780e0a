//! The `prismview` command line (DESIGN.md §10): parse, build the scene and the view, call a
//! command of the library, and map errors to exit codes (0 done, 1 failed, 2 bad usage).
//!
//! clap lives here only: the library's enums (mode, engine, graphics, colour, domain) have
//! mirrors below that clap derives its parsers and help from, converted with `From`. Values
//! are checked once, by the library: the sample solid's options where it is built, a
//! `--max-error` by [`commands::check_max_error`]; this file maps the errors to exit codes.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use prismview::commands::{self, render::Engine, ReportTarget, UsageError};
use prismview::render::{Mode, RenderOptions};
use prismview::scene::{self, Camera, OrbitView, Scene, SceneSource};
use prismview::solid::samples::{self, Domain, SampleSolidOptions};
use prismview::tui::{ColorChoice, GraphicsChoice};

/// See spinel analyses inside the spinel prism: a pattern (a B-spline solid) and sample sets
/// (DMS-spline solids around scattered analyses), drawn as translucent solids coloured by their
/// thickness along each view ray.
///
/// With no subcommand, opens the terminal view (`prismview view`); with no --pattern,
/// --samples or --mesh, on the embedded demo scene.
#[derive(Parser, Debug)]
#[command(name = "prismview", version, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    view: ViewCmd,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Open the interactive terminal view (the default).
    View(ViewCmd),
    /// Render the view to a PNG (and optionally the thickness channels to NPY).
    Render(RenderCmd),
    /// Recalculate oxide wt% analyses (Droop 1987, 4 O, 3 cations) to formulae and prism xyz.
    Recalc(RecalcCmd),
    /// Classify each sample as inside or outside each pattern; overlap volumes and IoU.
    Classify(ClassifyCmd),
    /// Voxelize the scene's solids through the scan converter and write NRRD.
    Voxelize(VoxelizeCmd),
    /// Write the scene's tessellated solids as PLY or OBJ.
    ExportMesh(ExportMeshCmd),
    /// Fit a pattern (B-spline solid) to a historical sample CSV.
    FitPattern(FitPatternCmd),
    /// Speed against error: every engine and tessellation level against the exact reference.
    Bench(BenchCmd),
}

/// Which solids to load (DESIGN.md §10 SCENE). None given: the embedded demo scene.
#[derive(Args, Debug, Clone)]
struct SceneArgs {
    /// Pattern file (TOML, DESIGN.md §3); repeatable.
    #[arg(long = "pattern", value_name = "FILE.toml")]
    patterns: Vec<PathBuf>,
    /// Sample CSV (oxide wt% or ratios) made into a DMS-spline solid; repeatable.
    #[arg(long = "samples", value_name = "FILE.csv")]
    samples: Vec<PathBuf>,
    /// Closed mesh (PLY or OBJ) loaded as a solid; repeatable.
    #[arg(long = "mesh", value_name = "FILE.ply|obj")]
    meshes: Vec<PathBuf>,
    /// Domain plane of sample solids: the sample cloud's two largest principal axes, or the
    /// prism base.
    #[arg(long, value_enum, default_value_t = DomainArg::Principal)]
    domain: DomainArg,
    /// Fraction of samples each sample solid must contain (0–1].
    #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = sample_option(samples::check_coverage))]
    coverage: f64,
    /// Reach R of sample solids, prism units: how far a solid may extend from its samples
    /// (at most 0.2) [default: from the data, 3.5 median nearest-neighbour distances clamped to
    /// 0.02–0.05].
    #[arg(long, value_name = "R", allow_negative_numbers = true, value_parser = sample_option(samples::check_reach))]
    reach: Option<f64>,
    /// Margin δ of sample solids around their samples, prism units [default: R/4].
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = sample_option(samples::check_margin))]
    margin: Option<f64>,
}

/// The command line's mirrors of library enums: clap derives the parser and the help (each
/// variant's doc comment) from these, and `From` gives the library's value.
macro_rules! mirror {
    ($arg:ident => $lib:ident { $($a:ident => $l:ident),+ $(,)? }) => {
        impl From<$arg> for $lib {
            fn from(arg: $arg) -> $lib {
                match arg {
                    $($arg::$a => $lib::$l),+
                }
            }
        }
    };
}

/// `--domain`: [`Domain`].
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum DomainArg {
    Principal,
    Base,
}
mirror!(DomainArg => Domain { Principal => PrincipalAxes, Base => Base });

/// `--mode`: [`Mode`].
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum ModeArg {
    /// Media add (9a).
    Physical,
    /// Where they overlap, only the pattern's medium (9b).
    PatternFirst,
    /// Where they overlap, only the samples' medium (9c).
    SamplesFirst,
    /// A highlight medium where they overlap; elsewhere densities dimmed (9d).
    Intersection,
    /// False colour of thickness with a scale bar.
    Thickness,
}
mirror!(ModeArg => Mode {
    Physical => Physical,
    PatternFirst => PatternFirst,
    SamplesFirst => SamplesFirst,
    Intersection => Intersection,
    Thickness => Thickness,
});

/// `--engine`: [`Engine`].
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum EngineArg {
    /// The thickness renderer (scan conversion of the tessellated surfaces).
    Raster,
    /// The voxel ray caster over the solids voxelized at 256 voxels a side.
    // (The help text is this doc comment, so it names the number of `VOXEL_ENGINE_RES`; the
    // test `voxel_engine_help_names_its_resolution` keeps the two equal.)
    Voxels,
    /// Exact ray intersection with the true surfaces.
    Reference,
}
mirror!(EngineArg => Engine { Raster => Raster, Voxels => Voxels, Reference => Reference });

/// `--graphics`: [`GraphicsChoice`].
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum GraphicsArg {
    /// Probe the terminal; half blocks when nothing better answers.
    Auto,
    /// `▀` with foreground and background colours, 1×2 pixels a cell: any terminal.
    Halfblock,
    /// Unicode 13 sextants, 2×3 pixels a cell: needs a font that has them.
    Sextant,
    /// DEC sixel graphics (foot, mlterm, WezTerm, xterm -ti vt340, tmux ≥ 3.4).
    Sixel,
    /// The kitty graphics protocol (kitty, Ghostty, WezTerm; not inside tmux).
    Kitty,
}
mirror!(GraphicsArg => GraphicsChoice {
    Auto => Auto,
    Halfblock => Halfblock,
    Sextant => Sextant,
    Sixel => Sixel,
    Kitty => Kitty,
});

/// `--color`: [`ColorChoice`].
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum ColorArg {
    /// Truecolor when the environment or the probe says so, else 256 colours.
    Auto,
    /// 24-bit colour.
    Truecolor,
    /// The xterm 256-colour palette (slower links, older terminals).
    #[value(name = "256")]
    Ansi256,
}
mirror!(ColorArg => ColorChoice { Auto => Auto, Truecolor => Truecolor, Ansi256 => Ansi256 });

/// How to look at the scene (DESIGN.md §10 VIEW).
#[derive(Args, Debug, Clone)]
struct ViewArgs {
    /// Camera JSON (DESIGN.md §11); overrides --yaw, --pitch, --zoom and --ortho.
    #[arg(long, value_name = "FILE.json")]
    camera: Option<PathBuf>,
    /// Turn about the prism's z axis, degrees (0: looking at the Al–Cr face).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 30.0,
        allow_negative_numbers = true
    )]
    yaw: f64,
    /// Raise the eye above the base, degrees (−89 … 89).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    pitch: f64,
    /// Zoom factor, 0.001 … 1000; 1 fits the whole prism.
    #[arg(
        long,
        value_name = "Z",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    zoom: f64,
    /// Orthographic instead of perspective projection.
    #[arg(long)]
    ortho: bool,
    /// How overlapping solids are shown.
    #[arg(long, value_enum, default_value_t = ModeArg::Physical)]
    mode: ModeArg,
    /// Blinn–Phong highlights on the outer surfaces.
    #[arg(long)]
    specular: bool,
    /// Fix the tessellation's chordal error (prism units) instead of choosing it per view.
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    max_error: Option<f64>,
    /// Thickness engine: scan conversion, voxel ray casting, or exact ray–surface crossings.
    #[arg(long, value_enum, default_value_t = EngineArg::Raster)]
    engine: EngineArg,
}

#[derive(Args, Debug, Clone)]
struct ViewCmd {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    view: ViewArgs,
    /// Terminal graphics: probe the terminal once (auto), or force one.
    #[arg(long, value_enum, default_value_t = GraphicsArg::Auto)]
    graphics: GraphicsArg,
    /// Colours: truecolor, or the 256-colour palette (SSH forwards TERM but not COLORTERM).
    #[arg(long, value_enum, default_value_t = ColorArg::Auto)]
    color: ColorArg,
    /// Size of the PNG that `s` saves, WxH pixels.
    #[arg(long, value_name = "WxH", default_value = "1600x1200", value_parser = parse_size)]
    png_size: (u32, u32),
    /// Frame-rate cap.
    #[arg(long, default_value_t = 30)]
    fps: u32,
}

#[derive(Args, Debug)]
struct RenderCmd {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    view: ViewArgs,
    /// The PNG to write.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Image size, WxH pixels [default: the --camera file's width and height, else 1600x1200].
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Also write the thickness channels as NPY float32 (H, W, S+1).
    #[arg(long, value_name = "FILE.npy")]
    thickness_out: Option<PathBuf>,
    /// Write timings and counts as one JSON object to FILE, or to stdout with `-`.
    #[arg(long, value_name = "FILE|-")]
    stats: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct RecalcCmd {
    /// Analyses as CSV (comma, semicolon or tab).
    #[arg(value_name = "FILE.csv")]
    input: PathBuf,
    /// Where to write the recalculated CSV (default: stdout).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Stop at the first bad row instead of skipping it.
    #[arg(long)]
    strict: bool,
}

#[derive(Args, Debug)]
struct ClassifyCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// Where to write one row per sample (default: stdout).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Also write the summary (fractions inside, volumes, overlap, IoU) as JSON to FILE, or
    /// to stdout with `-` (with --out, so that the rows go to their file).
    #[arg(long, value_name = "FILE.json|-")]
    summary: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct VoxelizeCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// Voxels along each prism axis.
    #[arg(long, value_name = "N")]
    res: u32,
    /// The NRRD to write.
    #[arg(long, value_name = "FILE.nrrd")]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct ExportMeshCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// The mesh to write; the extension picks PLY or OBJ.
    #[arg(long, value_name = "FILE.ply|obj")]
    out: PathBuf,
    /// Chordal error of the tessellation, prism units.
    #[arg(long, value_name = "E", default_value_t = 1e-3)]
    max_error: f64,
}

#[derive(Args, Debug)]
struct FitPatternCmd {
    /// Historical analyses (oxide wt% or ratios).
    #[arg(value_name = "FILE.csv")]
    input: PathBuf,
    /// The pattern TOML to write.
    #[arg(long, value_name = "FILE.toml")]
    out: PathBuf,
    /// Fraction of the samples the pattern's surface must enclose.
    #[arg(long, value_name = "F", default_value_t = 0.9)]
    coverage: f64,
    /// Rings of control points along the principal axis, poles and cap rings included (≥ 5).
    #[arg(long, default_value_t = 8)]
    rings: usize,
    /// Control points around each ring.
    #[arg(long, default_value_t = 8)]
    around: usize,
}

#[derive(Args, Debug)]
struct BenchCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print `{"rows": [...]}` instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write a PNG plot of 1080p render time against p99 thickness error.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Folder of the real data (Schoneveld2020.csv); benched beside the demo when present.
    #[arg(long, value_name = "DIR", default_value = "../shared/data")]
    data: PathBuf,
    /// Also run the peers (Open3D/Embree, VTK) of this folder on the two-sphere scene, for the
    /// ratios of the speed goals; their Python environment is installed when missing.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "../shared/peers")]
    peers: Option<PathBuf>,
}

/// Parses `WxH`, such as `1600x1200`.
/// A parser for a sample-solid option: a number the sample solid's own check accepts (the one
/// the builder applies), so the message names the flag and comes before any file is read.
fn sample_option(
    check: fn(f64) -> Result<f64, samples::SampleSolidError>,
) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s| {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("{s:?} is not a number"))?;
        check(v).map_err(|e| e.to_string())
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WxH, such as 1600x1200"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=16384).contains(&n))
    };
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!(
            "`{s}`: width and height must be whole numbers from 1 to 16384"
        )),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("prismview: {e:#}");
            if is_bad_usage(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// Whether `e` is a mistake in how prismview was called (exit 2): a [`UsageError`].
fn is_bad_usage(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<UsageError>())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command.unwrap_or(Command::View(cli.view)) {
        Command::View(cmd) => {
            // The view's arguments first: a bad camera should not wait for the scene.
            let (camera, options) = view_of(&cmd.view, Some(cmd.png_size))?;
            let view = orbit_of(&cmd.view)?;
            let scene = load_scene(&cmd.scene)?;
            let args = commands::view::ViewArgs {
                view,
                camera: cmd.view.camera.is_some().then_some(camera),
                options,
                graphics: cmd.graphics.into(),
                color: cmd.color.into(),
                png_size: cmd.png_size,
                fps: cmd.fps,
            };
            commands::view::run(&args, scene)
        }
        Command::Render(cmd) => {
            let scene = load_scene(&cmd.scene)?;
            let (camera, options) = view_of(&cmd.view, cmd.size)?;
            let args = commands::render::RenderArgs {
                out: cmd.out,
                camera,
                options,
                thickness_out: cmd.thickness_out,
                stats: cmd.stats.map(ReportTarget::from_arg),
                engine: cmd.view.engine.into(),
            };
            commands::render::run(&args, &scene)
        }
        Command::Recalc(cmd) => commands::recalc::run(&commands::recalc::RecalcArgs {
            input: cmd.input,
            out: cmd.out,
            strict: cmd.strict,
        }),
        Command::Classify(cmd) => {
            let loaded = load_scene_with_tables(&cmd.scene)?;
            let inputs = commands::classify::inputs_from_tables(&loaded.sample_tables);
            let args = commands::classify::ClassifyArgs {
                out: cmd.out,
                summary: cmd.summary.map(ReportTarget::from_arg),
            };
            commands::classify::run(&args, &loaded.scene, &inputs)
        }
        Command::Voxelize(cmd) => {
            let scene = load_scene(&cmd.scene)?;
            let args = commands::voxelize::VoxelizeArgs {
                res: cmd.res,
                out: cmd.out,
            };
            commands::voxelize::run(&args, &scene)
        }
        Command::ExportMesh(cmd) => {
            let scene = load_scene(&cmd.scene)?;
            commands::export_mesh::run(
                &commands::export_mesh::ExportMeshArgs {
                    out: cmd.out,
                    max_error: cmd.max_error,
                },
                &scene,
            )
        }
        Command::FitPattern(cmd) => {
            commands::fit_pattern::run(&commands::fit_pattern::FitPatternArgs {
                input: cmd.input,
                out: cmd.out,
                coverage: cmd.coverage,
                rings: cmd.rings,
                around: cmd.around,
            })
        }
        Command::Bench(cmd) => {
            let given = if cmd.scene.is_demo() {
                None
            } else {
                Some(("given".to_string(), load_scene(&cmd.scene)?))
            };
            let args = commands::bench::BenchArgs {
                json: cmd.json,
                plot: cmd.plot,
                data_dir: cmd.data,
                peers: cmd.peers,
            };
            commands::bench::run(&args, given)
        }
    }
}

impl SceneArgs {
    /// No files named: the embedded demo scene.
    fn is_demo(&self) -> bool {
        self.patterns.is_empty() && self.samples.is_empty() && self.meshes.is_empty()
    }
}

/// The scene the SCENE arguments name; load warnings go to stderr.
fn load_scene(args: &SceneArgs) -> anyhow::Result<Scene> {
    Ok(load_scene_with_tables(args)?.scene)
}

fn load_scene_with_tables(args: &SceneArgs) -> anyhow::Result<scene::LoadedScene> {
    let source = SceneSource {
        patterns: args.patterns.clone(),
        samples: args.samples.clone(),
        meshes: args.meshes.clone(),
        sample_solid: SampleSolidOptions {
            domain: args.domain.into(),
            coverage: args.coverage,
            reach: args.reach,
            margin: args.margin,
            ..SampleSolidOptions::default()
        },
        ..SceneSource::default()
    };
    let loaded = scene::load(&source)?;
    report_warnings(&loaded.warnings);
    Ok(loaded)
}

/// Prints load warnings, at most a screenful, then a count of the rest.
fn report_warnings(warnings: &[String]) {
    const SHOWN: usize = 20;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("prismview: warning: {w}");
    }
    if warnings.len() > SHOWN {
        eprintln!("prismview: … and {} more warnings", warnings.len() - SHOWN);
    }
}

/// The image size when neither `--size` nor a camera file gives one.
const DEFAULT_SIZE: (u32, u32) = (1600, 1200);

/// The camera and render options that the VIEW arguments describe: at `size` if given, else
/// at the camera file's size, else at [`DEFAULT_SIZE`].
fn view_of(args: &ViewArgs, size: Option<(u32, u32)>) -> anyhow::Result<(Camera, RenderOptions)> {
    let camera = match &args.camera {
        Some(path) => {
            let camera = Camera::from_json_file(path)?;
            let (w, h) = size.unwrap_or((camera.width, camera.height));
            camera.with_size(w, h)
        }
        None => {
            let (w, h) = size.unwrap_or(DEFAULT_SIZE);
            orbit_of(args)?.camera(w, h)
        }
    };
    let options = RenderOptions {
        mode: args.mode.into(),
        specular: args.specular,
        max_error: args.max_error.map(commands::check_max_error).transpose()?,
        ..RenderOptions::default()
    };
    Ok((camera, options))
}

fn orbit_of(args: &ViewArgs) -> anyhow::Result<OrbitView> {
    if !(args.yaw.is_finite() && args.pitch.is_finite()) {
        return Err(UsageError("--yaw and --pitch must be finite".into()).into());
    }
    let (lo, hi) = OrbitView::ZOOM_LIMITS;
    if !(lo..=hi).contains(&args.zoom) {
        return Err(UsageError(format!("--zoom {} must lie in [{lo}, {hi}]", args.zoom)).into());
    }
    Ok(OrbitView {
        yaw_deg: args.yaw,
        pitch_deg: args.pitch,
        zoom: args.zoom,
        orthographic: args.ortho,
    })
}

#[cfg(test)]
mod tests {
    use clap::ValueEnum;
    use prismview::analysis::voxel::VOXEL_ENGINE_RES;

    use super::EngineArg;

    #[test]
    fn voxel_engine_help_names_its_resolution() {
        let help = EngineArg::Voxels
            .to_possible_value()
            .and_then(|v| v.get_help().map(|h| h.to_string()))
            .unwrap_or_default();
        assert!(
            help.contains(&format!(" {VOXEL_ENGINE_RES} voxels a side")),
            "{help}"
        );
    }
}
