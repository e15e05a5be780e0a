//! The `prismview` command line (DESIGN.md §10): parse, build the scene and the view, call a
//! command of the library, and map errors to exit codes (0 done, 1 failed, 2 bad usage).
//!
//! clap lives here only: the library's enums (mode, engine, graphics, colour, domain) have
//! mirrors below that clap derives its parsers and help from, converted with `From`. Values
//! are checked by the library's own check functions (the sample solid's and the fit's
//! options, `--max-error`, `--res`, `--fps`, the view's angles), which clap calls as value
//! parsers through [`checked`], so bad usage is found before any file is read; the checks
//! of the outputs that need no file (`commands::*::check_outputs`) run before loading too.
//! This file maps the errors to exit codes.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use prismview::commands::{self, render::Engine, ReportTarget, UsageError};
use prismview::composition::ReadOptions;
use prismview::render::{lod::LodPolicy, Mode, RenderOptions};
use prismview::scene::{self, Camera, Focus, OrbitView, Scene, SceneSource};
use prismview::solid::pattern::file::DEFAULT_DEGREE;
use prismview::solid::pattern::fit;
use prismview::solid::samples::{self, Domain, SampleSolidOptions};
use prismview::style::Rgb;
use prismview::text;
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
    /// Each solid's volume, area, mean chord and pieces inside the prism; for sample solids
    /// also how far they reach from their samples.
    Describe(DescribeCmd),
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
    /// Sample CSV or spreadsheet (oxide wt% or ratios) made into a DMS-spline solid;
    /// repeatable.
    #[arg(long = "samples", value_name = "FILE.csv|xlsx|xls|ods")]
    samples: Vec<PathBuf>,
    /// The sheet to read of every spreadsheet among --samples [default: each one's first].
    #[arg(long, value_name = "NAME", requires = "samples")]
    sheet: Option<String>,
    /// Use every solid whole, not clipped to the prism (in pictures, volumes, voxels and
    /// exported meshes).
    #[arg(long)]
    no_clip: bool,
    /// Closed mesh (PLY or OBJ) loaded as a solid; repeatable.
    #[arg(long = "mesh", value_name = "FILE.ply|obj")]
    meshes: Vec<PathBuf>,
    /// Domain plane of sample solids: the sample cloud's two largest principal axes, or the
    /// prism base.
    #[arg(long, value_enum, default_value_t = DomainArg::Principal)]
    domain: DomainArg,
    /// Fraction of samples each sample solid must contain, (0, 1].
    #[arg(long, value_name = "F", default_value_t = 1.0, value_parser = checked(samples::check_coverage))]
    coverage: f64,
    /// Reach R of sample solids, prism units: how far a solid may extend from its samples
    /// (at most 0.2) [default: from the data, 3.5 median nearest-neighbour distances clamped to
    /// 0.02–0.05].
    #[arg(long, value_name = "R", allow_negative_numbers = true, value_parser = checked(samples::check_reach))]
    reach: Option<f64>,
    /// Margin δ of sample solids around their samples, prism units, at most 0.2
    /// [default: R/4].
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = checked(samples::check_margin))]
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
    /// DEC sixel graphics (foot, mlterm, WezTerm, xterm -ti vt340; inside tmux only where
    /// tmux says it has sixel, ≥ 3.4, else half blocks with a notice).
    Sixel,
    /// The kitty graphics protocol (kitty, Ghostty, WezTerm; inside tmux half blocks with a
    /// notice).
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
    /// Turn about the prism's z axis, degrees, -360 … 360 (0: looking at the Al–Cr face).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 30.0,
        allow_negative_numbers = true,
        value_parser = checked(|v| commands::check_within("--yaw", v, commands::YAW_LIMITS))
    )]
    yaw: f64,
    /// Raise the eye above the base, degrees, -89 … 89.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 20.0,
        allow_negative_numbers = true,
        value_parser = checked(|v| commands::check_within("--pitch", v, commands::PITCH_LIMITS))
    )]
    pitch: f64,
    /// Zoom factor, 0.001 … 1000; 1 fits the data (the visible solids inside the prism and
    /// the samples), and zooming keeps the data's centre in the middle.
    #[arg(
        long,
        value_name = "Z",
        default_value_t = 1.0,
        allow_negative_numbers = true,
        value_parser = checked(|v| commands::check_within("--zoom", v, OrbitView::ZOOM_LIMITS))
    )]
    zoom: f64,
    /// Orthographic instead of perspective projection.
    #[arg(long)]
    ortho: bool,
    /// Aim the --camera file's view at the data and move it along its line of sight until the
    /// data fits, keeping its direction, projection and field of view (views from --yaw,
    /// --pitch and --zoom always look at the data).
    #[arg(long)]
    fit: bool,
    /// Factor on every solid's density (at 1 each solid's mean chord has one optical depth,
    /// so every solid shows alike whatever its size; a pattern file's `density` multiplies in).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true,
        value_parser = checked(commands::check_density)
    )]
    density: f64,
    /// Colour of the solid named NAME (a pattern's `name`, a sample file's stem, a mesh's
    /// solid), as #rrggbb; repeatable. Its sample markers take it too.
    #[arg(long = "solid-color", value_name = "NAME=#rrggbb", value_parser = parse_solid_color)]
    solid_colors: Vec<(String, Rgb)>,
    /// How overlapping solids are shown.
    #[arg(long, value_enum, default_value_t = ModeArg::Physical)]
    mode: ModeArg,
    /// Blinn–Phong highlights on the outer surfaces.
    #[arg(long)]
    specular: bool,
    /// Fix the tessellation's chordal error (prism units, 1e-6 … 1) instead of choosing it
    /// per view.
    #[arg(long, value_name = "E", allow_negative_numbers = true, value_parser = checked(commands::check_max_error))]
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
    /// Frame-rate cap, 1 … 240 frames a second.
    #[arg(long, default_value_t = 30, value_parser = checked(commands::view::check_fps))]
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
    /// Analyses as CSV (comma, semicolon or tab; UTF-8 or UTF-16) or a spreadsheet (.xlsx,
    /// .xls, .ods).
    #[arg(value_name = "FILE.csv|xlsx|xls|ods")]
    input: PathBuf,
    /// The sheet of a spreadsheet to read [default: its first].
    #[arg(long, value_name = "NAME")]
    sheet: Option<String>,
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
struct DescribeCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print `{"solids": [...]}` as JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct VoxelizeCmd {
    #[command(flatten)]
    scene: SceneArgs,
    /// Voxels along each prism axis, 1 … 2048.
    #[arg(long, value_name = "N", value_parser = checked(commands::voxelize::check_res))]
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
    /// Chordal error of the tessellation, prism units, 1e-6 … 1.
    #[arg(long, value_name = "E", default_value_t = 1e-3, allow_negative_numbers = true, value_parser = checked(commands::check_max_error))]
    max_error: f64,
}

#[derive(Args, Debug)]
struct FitPatternCmd {
    /// Historical analyses (oxide wt% or ratios), CSV or a spreadsheet.
    #[arg(value_name = "FILE.csv|xlsx|xls|ods")]
    input: PathBuf,
    /// The sheet of a spreadsheet to read [default: its first].
    #[arg(long, value_name = "NAME")]
    sheet: Option<String>,
    /// The pattern TOML to write.
    #[arg(long, value_name = "FILE.toml")]
    out: PathBuf,
    /// Fraction of the samples the pattern's surface must enclose, (0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.9, allow_negative_numbers = true, value_parser = checked(fit::check_coverage))]
    coverage: f64,
    /// Rings of control points along the principal axis, poles and cap rings included,
    /// 5 … 64.
    #[arg(long, default_value_t = 8, value_parser = checked(|r| fit::check_rings(r, DEGREE[1])))]
    rings: usize,
    /// Control points around each ring, 4 … 64.
    #[arg(long, default_value_t = 8, value_parser = checked(|a| fit::check_around(a, DEGREE[0])))]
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

/// Parses `NAME=#rrggbb` (the name may hold `=`: the colour follows the last).
fn parse_solid_color(s: &str) -> Result<(String, Rgb), String> {
    let (name, hex) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("`{s}` is not NAME=#rrggbb"))?;
    let color =
        Rgb::parse_hex(hex.trim()).ok_or_else(|| format!("`{hex}` is not a colour #rrggbb"))?;
    Ok((name.to_string(), color))
}

/// The fit's degree (around, along): fit-pattern has no flag for it.
const DEGREE: [usize; 2] = DEFAULT_DEGREE;

/// A value parser for a number that the library's own `check` accepts (the check the library
/// applies where it uses the value), so the message names the flag and comes before any file
/// is read.
fn checked<T, E>(check: fn(T) -> Result<T, E>) -> impl Fn(&str) -> Result<T, String> + Clone
where
    T: std::str::FromStr,
    E: std::fmt::Display,
{
    move |s| {
        let v: T = s
            .trim()
            .parse()
            .map_err(|_| format!("{s:?} is not a number"))?;
        check(v).map_err(|e| e.to_string())
    }
}

/// Parses `WxH`, such as `1600x1200`.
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
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // clap's errors quote the value given, which may hold escapes: printed plain and
        // sanitized. Help and version go out as clap writes them.
        Err(e) if e.use_stderr() => {
            eprint!("{}", text::message(&e.render().to_string()));
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            text::eprintln(format_args!("prismview: {e:#}"));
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
    let command = cli.command.unwrap_or(Command::View(cli.view));
    if !matches!(command, Command::View(_)) {
        // The terminal view catches these signals itself (to restore the terminal first).
        prismview::io::output::end_cleanly_on_signals()?;
    }
    match command {
        Command::View(cmd) => {
            // The view's arguments first: a bad camera should not wait for the scene.
            check_view(&cmd.view)?;
            let source = scene_source(&cmd.scene);
            // The sample solids are built while the view shows the rest (the first picture
            // need not wait for their fits); the view frames where they will be.
            let (mut loaded, pending) = scene::load_deferred(&source)?;
            // The view lists the skipped rows itself (`!`); the other warnings are said here.
            report_warnings(&warnings_besides_skipped_rows(&loaded));
            let held: Vec<_> = pending.iter().flat_map(|p| p.reach_points()).collect();
            let focus = loaded.scene.focus_holding(&held);
            let (camera, options) =
                view_of(&cmd.view, Some(cmd.png_size), &mut loaded.scene, focus)?;
            let view = orbit_of(&cmd.view, focus);
            let args = commands::view::ViewArgs {
                view,
                camera: cmd.view.camera.is_some().then_some(camera),
                options,
                graphics: cmd.graphics.into(),
                color: cmd.color.into(),
                png_size: cmd.png_size,
                fps: cmd.fps,
                open: source,
            };
            commands::view::run(&args, loaded, pending)
        }
        Command::Render(cmd) => {
            let stats = cmd.stats.map(ReportTarget::from_arg);
            commands::render::check_outputs(
                &cmd.out,
                cmd.thickness_out.as_deref(),
                stats.as_ref(),
            )?;
            check_view(&cmd.view)?;
            let mut scene = load_scene(&cmd.scene)?;
            let focus = scene.focus();
            let (camera, options) = view_of(&cmd.view, cmd.size, &mut scene, focus)?;
            let args = commands::render::RenderArgs {
                out: cmd.out,
                camera,
                options,
                thickness_out: cmd.thickness_out,
                stats,
                engine: cmd.view.engine.into(),
            };
            commands::render::run(&args, &scene)
        }
        Command::Recalc(cmd) => commands::recalc::run(&commands::recalc::RecalcArgs {
            input: cmd.input,
            out: cmd.out,
            strict: cmd.strict,
            sheet: cmd.sheet,
        }),
        Command::Classify(cmd) => {
            let args = commands::classify::ClassifyArgs {
                out: cmd.out,
                summary: cmd.summary.map(ReportTarget::from_arg),
            };
            commands::classify::check_outputs(args.out.as_deref(), args.summary.as_ref())?;
            let loaded = load_scene_with_tables(&cmd.scene)?;
            let inputs = prismview::analysis::classified::inputs_from_tables(&loaded.sample_tables);
            commands::classify::run(&args, &loaded.scene, &inputs)
        }
        Command::Describe(cmd) => {
            let loaded = load_scene_with_tables(&cmd.scene)?;
            let args = commands::describe::DescribeArgs { json: cmd.json };
            commands::describe::run(&args, &loaded.scene, &loaded.sample_solids)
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
            commands::export_mesh::check_out(&cmd.out)?;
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
                sheet: cmd.sheet,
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
    let loaded = scene::load(&scene_source(args))?;
    report_warnings(&loaded.warnings);
    Ok(loaded)
}

/// What the SCENE arguments name, with the sample solid's options.
fn scene_source(args: &SceneArgs) -> SceneSource {
    SceneSource {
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
        read: ReadOptions {
            sheet: args.sheet.clone(),
            ..ReadOptions::default()
        },
        no_clip: args.no_clip,
    }
}

/// The load warnings other than the skipped rows, and a line that counts those.
fn warnings_besides_skipped_rows(loaded: &scene::LoadedScene) -> Vec<String> {
    let rows: std::collections::HashSet<String> = loaded
        .sample_tables
        .iter()
        .flat_map(|t| t.skipped.iter().map(|i| i.in_file(&t.source).to_string()))
        .collect();
    let mut rest: Vec<String> = loaded
        .warnings
        .iter()
        .filter(|w| !rows.contains(*w))
        .cloned()
        .collect();
    if !rows.is_empty() {
        rest.push(format!(
            "{} rows skipped (the view lists them: press !)",
            rows.len()
        ));
    }
    rest
}

/// Prints every load warning (each skipped row is named: a user fixing a file needs them all).
fn report_warnings(warnings: &[String]) {
    for w in warnings {
        text::eprintln(format_args!("prismview: warning: {w}"));
    }
}

/// mimalloc (Cargo.toml says why).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The image size when neither `--size` nor a camera file gives one.
const DEFAULT_SIZE: (u32, u32) = (1600, 1200);

/// Checks the VIEW arguments that need no scene and that the parser cannot: the camera file
/// (bad usage, exit 2, before the scene is loaded). The numbers were checked as they were
/// parsed.
fn check_view(args: &ViewArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.camera {
        Camera::from_json_file(path)?;
    }
    Ok(())
}

/// The camera and render options that the VIEW arguments describe for `scene` (given its
/// `--solid-color`s): at `size` if given, else at the camera file's size, else at
/// [`DEFAULT_SIZE`]. An orbit frames `focus` (the scene's data, and where solids still being
/// built will be); a camera file is kept as it is, unless `--fit` aims it there.
fn view_of(
    args: &ViewArgs,
    size: Option<(u32, u32)>,
    scene: &mut Scene,
    focus: Focus,
) -> anyhow::Result<(Camera, RenderOptions)> {
    for (name, color) in &args.solid_colors {
        scene
            .set_color(name, *color)
            .map_err(|m| UsageError(format!("--solid-color: {m}")))?;
    }
    let camera = match &args.camera {
        Some(path) => {
            let camera = Camera::from_json_file(path)?;
            let (w, h) = size.unwrap_or((camera.width, camera.height));
            let camera = camera.with_size(w, h);
            if args.fit {
                camera.fitted(focus)
            } else {
                camera
            }
        }
        None => {
            let (w, h) = size.unwrap_or(DEFAULT_SIZE);
            orbit_of(args, focus).camera(w, h)
        }
    };
    let options = RenderOptions {
        mode: args.mode.into(),
        specular: args.specular,
        // --max-error was checked as it was parsed.
        lod: args
            .max_error
            .map_or(LodPolicy::Automatic, LodPolicy::max_error),
        density_scale: args.density,
        ..RenderOptions::default()
    };
    Ok((camera, options))
}

/// The orbit the VIEW arguments give about `focus` (their values checked as they were
/// parsed).
fn orbit_of(args: &ViewArgs, focus: Focus) -> OrbitView {
    OrbitView {
        yaw_deg: args.yaw,
        pitch_deg: args.pitch,
        zoom: args.zoom,
        orthographic: args.ortho,
        focus,
    }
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
