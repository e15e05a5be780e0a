//! Graphics encoders: how the view's pixels reach the terminal (DESIGN.md §9).
//!
//! Two kinds. *Cell* encoders (`halfblock`, `sextant`) write block characters with
//! foreground and background colours into the ratatui [`Buffer`](ratatui::buffer::Buffer), so
//! ratatui's diff sends only the cells that changed. *Image* encoders (`sixel`, `kitty`) produce
//! one escape sequence for the whole view, written around ratatui's draw.
//!
//! Every encoder reads an [`RgbaImage`] (sRGB, row 0 at the top) whose size is the encoder's
//! pixel grid for the area ([`Graphics::pixel_grid`]); encoders keep their buffers between
//! frames so a steady stream of frames allocates nothing.

pub mod ansi256;
pub mod halfblock;
pub mod kitty;
pub mod resample;
pub mod sextant;
pub mod sixel;

/// A borrowed sRGB image, 4 bytes a pixel, row 0 at the top.
///
/// # Guarantees
/// `data.len() == 4 · width · height` (checked by [`RgbaImage::new`]).
#[derive(Debug, Clone, Copy)]
pub struct RgbaImage<'a> {
    width: u32,
    height: u32,
    data: &'a [u8],
}

impl<'a> RgbaImage<'a> {
    /// `None` when `data` does not hold exactly `width · height` pixels.
    pub fn new(width: u32, height: u32, data: &'a [u8]) -> Option<Self> {
        (data.len() == 4 * width as usize * height as usize).then_some(RgbaImage {
            width,
            height,
            data,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn data(&self) -> &'a [u8] {
        self.data
    }

    /// The RGB of pixel (x, y); the caller keeps (x, y) inside the image.
    #[inline]
    pub fn rgb(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }
}

/// A concrete way to draw the view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Graphics {
    /// `▀` with truecolor (or 256-colour) foreground and background: 1×2 pixels a cell.
    Halfblock,
    /// Unicode 13 sextants, the best two-colour fit per cell: 2×3 pixels a cell.
    Sextant,
    /// DEC sixel graphics at the terminal's pixel resolution.
    Sixel,
    /// The kitty graphics protocol (chunked base64, zlib), scaled by the terminal to the area.
    Kitty,
}

impl Graphics {
    pub const ALL: [Graphics; 4] = [
        Graphics::Halfblock,
        Graphics::Sextant,
        Graphics::Sixel,
        Graphics::Kitty,
    ];

    /// The name on the command line and in the status line.
    pub fn name(self) -> &'static str {
        match self {
            Graphics::Halfblock => "halfblock",
            Graphics::Sextant => "sextant",
            Graphics::Sixel => "sixel",
            Graphics::Kitty => "kitty",
        }
    }

    /// Whether the encoder writes cells of the ratatui buffer (as opposed to an escape
    /// sequence drawn over skipped cells).
    pub fn is_cells(self) -> bool {
        matches!(self, Graphics::Halfblock | Graphics::Sextant)
    }

    /// The encoder's pixel grid for an area of `cols × rows` cells whose cells measure
    /// `cell_px` (width, height) terminal pixels. Sixel heights are whole bands of six rows
    /// that never reach below the area.
    pub fn pixel_grid(self, cols: u16, rows: u16, cell_px: (u16, u16)) -> (u32, u32) {
        let (c, r) = (cols as u32, rows as u32);
        let (cw, ch) = (cell_px.0.max(1) as u32, cell_px.1.max(1) as u32);
        match self {
            Graphics::Halfblock => (c, 2 * r),
            Graphics::Sextant => (2 * c, 3 * r),
            Graphics::Sixel => (c * cw, (r * ch / 6) * 6),
            Graphics::Kitty => (c * cw, r * ch),
        }
    }
}

/// Colours a cell encoder may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorDepth {
    /// 24-bit `38;2;r;g;b`.
    Truecolor,
    /// The xterm 256-colour palette (cube and grey ramp), for terminals and links without
    /// truecolor (SSH forwards TERM but not COLORTERM).
    Ansi256,
}

impl ColorDepth {
    /// The ratatui colour for an sRGB triple at this depth.
    #[inline]
    pub fn color(self, rgb: [u8; 3]) -> ratatui::style::Color {
        match self {
            ColorDepth::Truecolor => ratatui::style::Color::Rgb(rgb[0], rgb[1], rgb[2]),
            ColorDepth::Ansi256 => ratatui::style::Color::Indexed(ansi256::nearest(rgb)),
        }
    }
}
