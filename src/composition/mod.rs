//! Spinel compositions: from oxide weight percent (or ratios) to the three ratios and to prism
//! coordinates (DESIGN.md §2).

pub mod prism;

pub use prism::{Ratios, PRISM};
