//! `prismview [view]`: the interactive terminal view (DESIGN.md §9).

use crate::render::RenderOptions;
use crate::scene::{Camera, OrbitView, Scene};
use crate::tui::{self, ColorChoice, GraphicsChoice, Launch};

/// The default size of the PNG that `s` saves.
pub const DEFAULT_PNG_SIZE: (u32, u32) = (1600, 1200);
/// The default frame-rate cap.
pub const DEFAULT_FPS: u32 = 30;

/// What `prismview view` is called with.
#[derive(Debug, Clone)]
pub struct ViewArgs {
    /// The starting orbit (`--yaw --pitch --zoom --ortho`); `r` returns to it.
    pub view: OrbitView,
    /// A camera JSON (`--camera`), shown until the user steers; it overrides `view`.
    pub camera: Option<Camera>,
    pub options: RenderOptions,
    pub graphics: GraphicsChoice,
    pub color: ColorChoice,
    /// Size in pixels of the PNGs that `s` saves (`--png-size`, default 1600×1200).
    pub png_size: (u32, u32),
    /// Most pictures a second (`--fps`, default 30).
    pub fps: u32,
}

impl Default for ViewArgs {
    fn default() -> Self {
        ViewArgs {
            view: OrbitView::default(),
            camera: None,
            options: RenderOptions::default(),
            graphics: GraphicsChoice::Auto,
            color: ColorChoice::Auto,
            png_size: DEFAULT_PNG_SIZE,
            fps: DEFAULT_FPS,
        }
    }
}

/// Runs the terminal view of `scene` until the user quits (or a signal stops it, which is
/// an error: [`tui::run::Stopped`]).
pub fn run(args: &ViewArgs, scene: Scene) -> anyhow::Result<()> {
    let (w, h) = args.png_size;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(super::UsageError(format!(
            "--png-size {}x{} is outside 1x1 … 16384x16384",
            args.png_size.0, args.png_size.1
        ))
        .into());
    }
    if args.fps == 0 {
        return Err(super::UsageError("--fps must be at least 1".into()).into());
    }
    tui::run(
        scene,
        crate::render::render,
        Launch {
            view: args.view,
            camera: args.camera.clone(),
            options: args.options.clone(),
            graphics: args.graphics,
            color: args.color,
            png_size: args.png_size,
            fps: args.fps,
        },
    )
}
