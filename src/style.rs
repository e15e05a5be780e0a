//! How solids and samples look before any stage draws them: sRGB colours, the two sides of the
//! comparison (pattern and samples), the colour-blind-safe palette each set takes its colour
//! from, and the marker shape of each sample set. A leaf: it uses no other module, so every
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

/// The colour-blind-safe palette of Okabe & Ito (2008), "Color Universal Design": eight
/// colours told apart under every common colour-vision deficiency.
pub mod okabe_ito {
    use super::Rgb;
    pub const ORANGE: Rgb = Rgb([0xe6, 0x9f, 0x00]);
    pub const SKY_BLUE: Rgb = Rgb([0x56, 0xb4, 0xe9]);
    pub const BLUISH_GREEN: Rgb = Rgb([0x00, 0x9e, 0x73]);
    pub const YELLOW: Rgb = Rgb([0xf0, 0xe4, 0x42]);
    pub const BLUE: Rgb = Rgb([0x00, 0x72, 0xb2]);
    pub const VERMILLION: Rgb = Rgb([0xd5, 0x5e, 0x00]);
    pub const REDDISH_PURPLE: Rgb = Rgb([0xcc, 0x79, 0xa7]);
}

/// The colours patterns take in order (the cool half of the palette).
pub const PATTERN_COLORS: [Rgb; 3] = [
    okabe_ito::BLUE,
    okabe_ito::BLUISH_GREEN,
    okabe_ito::SKY_BLUE,
];
/// The colours sample sets take in order (the warm half); none is a pattern's.
pub const SAMPLES_COLORS: [Rgb; 3] = [okabe_ito::ORANGE, okabe_ito::VERMILLION, okabe_ito::YELLOW];
/// The medium of the overlap in the intersection mode: the palette's one colour no set takes.
pub const HIGHLIGHT_COLOR: Rgb = okabe_ito::REDDISH_PURPLE;

/// The default colour of the `nth` solid (from 0) of `group`: the group's palette in order,
/// starting again after its third (sample sets are then still told apart by their markers).
pub fn default_color(group: Group, nth: usize) -> Rgb {
    let palette = match group {
        Group::Pattern => &PATTERN_COLORS,
        Group::Samples => &SAMPLES_COLORS,
    };
    palette[nth % palette.len()]
}

/// The shape of a sample set's markers: each set has its own, in this order, starting again
/// after the fifth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Marker {
    #[default]
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
}

impl Marker {
    pub const ALL: [Marker; 5] = [
        Marker::Circle,
        Marker::Square,
        Marker::TriangleUp,
        Marker::Diamond,
        Marker::TriangleDown,
    ];

    /// The marker of the `nth` sample set (from 0).
    pub fn for_set(nth: usize) -> Marker {
        Self::ALL[nth % Self::ALL.len()]
    }

    /// The character that draws this marker in a terminal cell: filled for a sample inside a
    /// pattern (or of a scene without one), hollow for one outside. Geometric shapes of
    /// U+25A0–U+25FF, one cell wide in the usual terminal fonts; each leaves most of its cell's
    /// background (the picture) showing.
    pub fn glyph(self, filled: bool) -> char {
        match (self, filled) {
            (Marker::Circle, true) => '●',
            (Marker::Circle, false) => '○',
            (Marker::Square, true) => '■',
            (Marker::Square, false) => '□',
            (Marker::TriangleUp, true) => '▲',
            (Marker::TriangleUp, false) => '△',
            (Marker::Diamond, true) => '◆',
            (Marker::Diamond, false) => '◇',
            (Marker::TriangleDown, true) => '▼',
            (Marker::TriangleDown, false) => '▽',
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_sets_of_both_groups_have_distinct_colours() {
        let mut all: Vec<Rgb> = (0..3)
            .flat_map(|k| {
                [
                    default_color(Group::Pattern, k),
                    default_color(Group::Samples, k),
                ]
            })
            .collect();
        all.push(HIGHLIGHT_COLOR);
        let n = all.len();
        all.sort_by_key(|c| c.0);
        all.dedup();
        assert_eq!(all.len(), n);
        assert_eq!(
            default_color(Group::Samples, 3),
            default_color(Group::Samples, 0)
        );
    }

    #[test]
    fn each_marker_has_its_own_glyphs() {
        let mut glyphs: Vec<char> = Marker::ALL
            .iter()
            .flat_map(|m| [m.glyph(true), m.glyph(false)])
            .collect();
        glyphs.sort_unstable();
        glyphs.dedup();
        assert_eq!(glyphs.len(), 2 * Marker::ALL.len());
        assert_eq!(Marker::for_set(5), Marker::Circle);
    }
}
