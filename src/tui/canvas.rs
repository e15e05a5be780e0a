//! The view's picture: a render fitted to the encoder's pixel grid, and for the image
//! protocols the escape sequence that shows it.
//!
//! The renderer draws square pixels: the render is as wide as the encoder's grid and as tall
//! as the area's shape in terminal pixels asks (cells are not square, nor are sextants), then
//! divided by the preview factor while the view moves. Cell encoders get it resampled to their
//! grid; kitty gets it as rendered and scales it to the cells itself.

use std::cell::Cell;
use std::io::{self, Write};
use std::time::{Duration, Instant};

use crossterm::cursor::{MoveTo, RestorePosition, SavePosition};
use crossterm::queue;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

use super::encode::kitty::KittyEncoder;
use super::encode::resample::Resampler;
use super::encode::sixel::SixelEncoder;
use super::encode::{halfblock, sextant, ColorDepth, Graphics, RgbaImage};
use crate::render::pipeline::BACKGROUND;
use crate::render::{Frame, RenderOptions, RenderStats};
use crate::scene::{Camera, Scene};

/// The renderer as the app sees it: the crate's `render::render`, or a test double.
pub type RenderFn = fn(&Scene, &Camera, &RenderOptions) -> Frame;

/// Where and how a picture is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaintTarget {
    pub graphics: Graphics,
    pub area: Rect,
    /// Cell size in terminal pixels (width, height).
    pub cell_px: (u16, u16),
    /// Render at 1/factor of the resolution in each direction (1 = full).
    pub factor: u32,
}

impl PaintTarget {
    /// The size to render at: [`render_size`] divided by the factor (at least 1×1).
    pub fn render_size(&self) -> (u32, u32) {
        let (w, h) = render_size(self.graphics, self.area, self.cell_px);
        let f = self.factor.max(1);
        ((w / f).max(1), (h / f).max(1))
    }
}

/// The render size (square pixels) for an area, before the preview factor.
pub fn render_size(graphics: Graphics, area: Rect, cell_px: (u16, u16)) -> (u32, u32) {
    let (gw, gh) = graphics.pixel_grid(area.width, area.height, cell_px);
    let (cw, ch) = (cell_px.0.max(1) as f64, cell_px.1.max(1) as f64);
    // Terminal pixels the grid covers: the whole area, except sixel's whole bands.
    let (pw, ph) = match graphics {
        Graphics::Sixel => (gw as f64, gh as f64),
        _ => (area.width as f64 * cw, area.height as f64 * ch),
    };
    let h = (gw as f64 * ph / pw.max(1.0)).round() as u32;
    (gw, h.min(4 * gh.max(1)))
}

/// The last picture and the encoders' state.
#[derive(Default)]
pub struct Canvas {
    area: Rect,
    graphics: Option<Graphics>,
    /// RGBA in the encoder's grid (cell graphics) or as rendered (image graphics).
    pixels: Vec<u8>,
    pixels_size: (u32, u32),
    camera: Option<Camera>,
    stats: RenderStats,
    factor: u32,
    render_time: Duration,
    encode_time: Cell<Duration>,
    resampler: Resampler,
    sixel: Option<SixelEncoder>,
    kitty: Option<KittyEncoder>,
    /// Image-protocol bytes not yet written.
    escape: Vec<u8>,
    pending: bool,
    kitty_shown: bool,
}

impl Canvas {
    /// Takes `frame`, rendered with `camera` in `render_time`, as the picture for `target`,
    /// and for the image protocols encodes it.
    pub fn paint(
        &mut self,
        frame: &Frame,
        camera: Camera,
        render_time: Duration,
        target: &PaintTarget,
    ) {
        let t1 = Instant::now();
        self.render_time = render_time;
        self.area = target.area;
        self.graphics = Some(target.graphics);
        self.stats = frame.stats.clone();
        self.factor = target.factor.max(1);
        self.camera = Some(camera);
        self.escape.clear();
        self.pending = false;
        let Some(image) = RgbaImage::new(frame.width, frame.height, &frame.rgba) else {
            self.pixels_size = (0, 0);
            return;
        };
        let (gw, gh) = match target.graphics {
            Graphics::Kitty => (frame.width, frame.height),
            g => g.pixel_grid(target.area.width, target.area.height, target.cell_px),
        };
        let fitted = self.resampler.resample(image, gw, gh);
        self.pixels.clear();
        self.pixels.extend_from_slice(fitted.data());
        self.pixels_size = (fitted.width(), fitted.height());
        let image = RgbaImage::new(gw, gh, &self.pixels);
        match (target.graphics, image) {
            (Graphics::Sixel, Some(image)) => {
                let sixel = self
                    .sixel
                    .get_or_insert_with(|| SixelEncoder::with_exact_colors(&[BACKGROUND.0]));
                self.escape.extend_from_slice(sixel.encode(image));
                self.pending = true;
            }
            (Graphics::Kitty, Some(image)) => {
                let kitty = self
                    .kitty
                    .get_or_insert_with(|| KittyEncoder::new(image_id()));
                let bytes = kitty.encode(image, target.area.width, target.area.height);
                self.escape.extend_from_slice(bytes);
                self.kitty_shown = true;
                self.pending = true;
            }
            _ => {}
        }
        self.encode_time.set(t1.elapsed());
    }

    /// Writes the picture into `buf` for the cell encoders, or marks the area's cells as
    /// drawn by the image protocol so ratatui leaves them alone. A picture for another area
    /// or graphics is not drawn.
    pub fn draw_cells(&self, area: Rect, graphics: Graphics, color: ColorDepth, buf: &mut Buffer) {
        if self.area != area || self.graphics != Some(graphics) {
            return;
        }
        let t0 = Instant::now();
        let Some(image) = RgbaImage::new(self.pixels_size.0, self.pixels_size.1, &self.pixels)
        else {
            return;
        };
        match graphics {
            Graphics::Halfblock => halfblock::encode(image, color, area, buf),
            Graphics::Sextant => sextant::encode(image, color, area, buf),
            Graphics::Sixel | Graphics::Kitty => {
                for y in area.top()..area.bottom() {
                    for x in area.left()..area.right() {
                        if let Some(cell) = buf.cell_mut((x, y)) {
                            cell.set_diff_option(ratatui::buffer::CellDiffOption::Skip);
                        }
                    }
                }
                return;
            }
        }
        self.encode_time.set(t0.elapsed());
    }

    /// Writes the pending image-protocol bytes (the picture at the area's top-left cell, or
    /// the removal of a kitty image) and flushes. Returns whether anything was written.
    pub fn write_pending(&mut self, out: &mut impl Write) -> io::Result<bool> {
        if !self.pending {
            return Ok(false);
        }
        self.pending = false;
        queue!(out, SavePosition, MoveTo(self.area.x, self.area.y))?;
        out.write_all(&self.escape)?;
        queue!(out, RestorePosition)?;
        out.flush()?;
        Ok(true)
    }

    /// Removes a kitty image from the screen (with the next [`write_pending`]): when the help
    /// covers the view, the graphics change, or the app ends.
    ///
    /// [`write_pending`]: Canvas::write_pending
    pub fn hide_image(&mut self) {
        if let (true, Some(kitty)) = (self.kitty_shown, &self.kitty) {
            self.escape.clear();
            self.escape.extend_from_slice(&kitty.delete());
            self.pending = true;
            self.kitty_shown = false;
        }
        // A sixel picture is pixels on the screen: clearing the screen removes it.
        self.graphics = None;
    }

    /// Counts and timings of the last render.
    pub fn stats(&self) -> &RenderStats {
        &self.stats
    }

    /// Render plus encode time of the last picture.
    pub fn frame_time(&self) -> Duration {
        self.render_time + self.encode_time.get()
    }

    /// Height in pixels of the last render (0 before the first).
    pub fn render_height(&self) -> u32 {
        self.camera.as_ref().map_or(0, |c| c.height)
    }

    /// Whether a picture has been painted yet.
    pub fn is_painted(&self) -> bool {
        self.camera.is_some()
    }

    pub fn factor(&self) -> u32 {
        self.factor
    }

    /// Whether there is a picture for `area` in `graphics`.
    pub fn shows(&self, area: Rect, graphics: Graphics) -> bool {
        self.area == area && self.graphics == Some(graphics)
    }

    /// The camera of the last picture (at the render's size).
    pub fn camera(&self) -> Option<&Camera> {
        self.camera.as_ref()
    }

    /// The mean colour of the pixels a cell of the area shows (cell graphics; `None` for a
    /// cell outside the picture or for image protocols).
    pub fn cell_color(&self, column: u16, row: u16) -> Option<[u8; 3]> {
        let per_cell = match self.graphics? {
            Graphics::Halfblock => (1, 2),
            Graphics::Sextant => (2, 3),
            Graphics::Sixel | Graphics::Kitty => return None,
        };
        let (c, r) = (
            column.checked_sub(self.area.x)?,
            row.checked_sub(self.area.y)?,
        );
        let (x0, y0) = (u32::from(c) * per_cell.0, u32::from(r) * per_cell.1);
        if x0 + per_cell.0 > self.pixels_size.0 || y0 + per_cell.1 > self.pixels_size.1 {
            return None;
        }
        let mut sum = [0u32; 3];
        for y in y0..y0 + per_cell.1 {
            for x in x0..x0 + per_cell.0 {
                let i = 4 * (y * self.pixels_size.0 + x) as usize;
                for (s, &v) in sum.iter_mut().zip(&self.pixels[i..i + 3]) {
                    *s += u32::from(v);
                }
            }
        }
        let n = per_cell.0 * per_cell.1;
        Some(sum.map(|s| ((s + n / 2) / n) as u8))
    }

    /// Where a prism-space point falls in the area's cells (column, row, fractional), with its
    /// view depth; `None` before the first picture.
    pub fn cell_of(&self, p: glam::DVec3) -> Option<(f64, f64, f64)> {
        let c = self.camera.as_ref()?;
        let (x, y, depth) = c.project(p);
        Some((
            self.area.x as f64 + x / c.width as f64 * self.area.width as f64,
            self.area.y as f64 + y / c.height as f64 * self.area.height as f64,
            depth,
        ))
    }
}

/// A kitty image id that stays the same for this process and differs between processes
/// sharing a terminal.
fn image_id() -> u32 {
    0x0050_0000 | (std::process::id() & 0xFFFF)
}
