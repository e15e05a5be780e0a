//! Interchange formats (DESIGN.md §11).

pub mod nrrd;
