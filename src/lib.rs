//! prismview: spinel analyses and compositional trends as translucent solids in the spinel prism.
//!
//! The library follows the one-way data flow of DESIGN.md §1:
//!
//! ```text
//! composition ──► spline ──► solid (closed solids, tessellation) ──► scene
//!      ──► render (camera, clip, scan conversion, fragments, optics) ──► io | tui
//!                                                    └──► analysis
//! ```
//!
//! Each module knows only the stages before it; the terminal app (`tui`) is one consumer among
//! `render`, `analysis` and `io`, and nothing else depends on it.

pub mod analysis;
pub mod commands;
pub mod composition;
pub mod io;
pub mod render;
pub mod scene;
pub mod solid;
pub mod spline;
pub mod tui;
