//! The terminal app (DESIGN.md §9).
pub mod encode;
