//! File formats (DESIGN.md §11): PNG images and NPY thickness arrays.

pub mod npy;
pub mod png;
