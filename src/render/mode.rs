//! The modes of DESIGN.md §7: how the media of overlapping solids are shown.

/// How overlapping solids are shown (DESIGN.md §7; the paper's figure 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Media add (9a).
    #[default]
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

impl Mode {
    pub const ALL: [Mode; 5] = [
        Mode::Physical,
        Mode::PatternFirst,
        Mode::SamplesFirst,
        Mode::Intersection,
        Mode::Thickness,
    ];

    /// The name used on the command line and in the status line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Physical => "physical",
            Mode::PatternFirst => "pattern-first",
            Mode::SamplesFirst => "samples-first",
            Mode::Intersection => "intersection",
            Mode::Thickness => "thickness",
        }
    }

    pub fn next(self) -> Mode {
        let i = Mode::ALL.iter().position(|&m| m == self).unwrap_or(0);
        Mode::ALL[(i + 1) % Mode::ALL.len()]
    }
}
