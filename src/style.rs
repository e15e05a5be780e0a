//! How solids look before any stage draws them: sRGB colours, the two sides of the comparison
//! (pattern and samples) and their default colours. A leaf: it uses no other module, so every
//! stage that names a colour (pattern files, the scene, the renderer, the terminal) can.

/// An sRGB colour, 8 bits a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub [u8; 3]);

impl Rgb {
    /// Parses `#rrggbb`.
    pub fn parse_hex(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#')?;
        if h.len() != 6 || !h.is_ascii() {
            return None;
        }
        let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Rgb([c(0)?, c(2)?, c(4)?]))
    }
}

/// Which side of the comparison a solid is on; the overlap modes of DESIGN.md §7 are defined
/// between the pattern group and the samples group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Group {
    Pattern,
    Samples,
}

/// Default colours: blue for patterns, orange for samples.
pub fn default_color(group: Group) -> Rgb {
    match group {
        Group::Pattern => Rgb([0x3b, 0x82, 0xf6]),
        Group::Samples => Rgb([0xf5, 0x9e, 0x0b]),
    }
}
