//! What a render produces and what it is asked for.

use super::lod::LodPolicy;
use super::mode::Mode;
use super::pool::Recycled;

/// How to render a view.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    pub mode: Mode,
    /// Blinn–Phong highlights on the outer surfaces.
    pub specular: bool,
    /// Draw sample markers (each set's colour and shape; filled inside a pattern, hollow
    /// outside).
    pub icons: bool,
    /// Draw the prism's edges and, with `labels`, its corner labels and ticks.
    pub prism: bool,
    /// Draw text in the picture: the corner labels and the ticks' values (with `prism`). The
    /// terminal's cell graphics write them in cells instead.
    pub labels: bool,
    /// Draw the legend and, in thickness mode, the scale bar.
    pub legend: bool,
    /// How each solid's tessellation level is chosen (default: the level the view needs).
    pub lod: LodPolicy,
    /// Density multiplier applied to every solid, on top of each solid's automatic density and
    /// its own factor (`--density`, the terminal's `[` and `]` with no solid selected).
    pub density_scale: f64,
    /// Fill [`Frame::thickness`]. A frame that is only looked at does without: at 1080p the
    /// channels of two solids are 25 MB to fill.
    pub thickness_channels: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            mode: Mode::Physical,
            specular: false,
            icons: true,
            prism: true,
            labels: true,
            legend: true,
            lod: LodPolicy::Automatic,
            density_scale: 1.0,
            thickness_channels: true,
        }
    }
}

/// Timings and counts of one render, as `--stats` reports them (seconds).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct RenderStats {
    pub width: u32,
    pub height: u32,
    pub triangles: usize,
    pub fragments: usize,
    pub unbalanced_pixels: usize,
    pub nan_pixels: usize,
    pub tessellate_s: f64,
    pub raster_s: f64,
    pub composite_s: f64,
    pub total_s: f64,
}

/// A rendered view.
///
/// # Guarantees
/// - `rgba.len() == 4 · width · height`, sRGB, row 0 at the top, alpha 255;
/// - `thickness.len() == (solids + 1) · width · height`, laid out (row, column, channel):
///   channel k is the length (prism units) inside solid k along the pixel's ray, channel
///   `solids` the length inside two or more solids — the NPY layout of DESIGN.md §11; empty
///   when [`RenderOptions::thickness_channels`] was not asked for (an invalid camera's
///   channels are all NaN).
///
/// A rendered frame's buffers go back to the renderer's pools when it is dropped, for the next
/// frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Recycled<u8>,
    pub solids: usize,
    pub thickness: Recycled<f32>,
    /// In the thickness mode, the length (prism units) at the top of the colour map: a "nice"
    /// ceiling of the largest length of a pixel's ray inside the union of the solids. `None`
    /// in the other modes.
    pub color_top: Option<f64>,
    pub stats: RenderStats,
}

impl Frame {
    /// The sRGB colour of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// Thickness of channel `k` at pixel (x, y).
    pub fn thickness_at(&self, x: u32, y: u32, k: usize) -> f32 {
        let c = self.solids + 1;
        self.thickness[(y as usize * self.width as usize + x as usize) * c + k]
    }
}
