//! prismview: spinel analyses and compositional trends as translucent solids in the spinel prism.
//!
//! The library follows the one-way data flow of DESIGN.md §1. Layers, from the top: each
//! module uses only those below it, and two in one line do not use each other (the test
//! `layers` checks every `crate::` path against this list, which README's map repeats):
//!
//! ```text
//! commands     one file per subcommand: plain options and a `run`
//! bench | tui  the speed-against-error bench and the peers | the terminal app
//! analysis     classification, volumes, describe, voxels, diagram outlines, the reference engine
//! render       the thickness renderer: camera, scan conversion, optics, overlay, the frame
//! scene        solids with their styles, the camera and classic views, loading files or the demo
//! io           PLY, OBJ, PNG, NPY, NRRD, and output files written whole or not at all
//! solid        closed solids (patterns, sample solids, meshes), prism clipping, tessellation levels
//! spline       tensor-product B-splines, simplex and DMS splines, least squares
//! composition  oxides, the Droop recalculation, prism coordinates, the sample file readers
//! style | text  colours, groups and markers | terminal-safe text (leaves)
//! ```
//!
//! The terminal app (`tui`) is one consumer of the pipeline among the commands; nothing in the
//! library depends on it.
#![doc = include_str!("../docs/formats.md")]

pub mod analysis;
pub mod bench;
pub mod commands;
pub mod composition;
pub mod io;
pub mod render;
pub mod scene;
pub mod solid;
pub mod spline;
pub mod style;
pub mod text;
pub mod tui;
