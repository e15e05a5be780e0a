//! Every integration test in one binary (one link instead of one per file): one module per
//! area, and `common` for what they share. Run one area with `cargo test --test it AREA::`.

mod common;

mod bench_accuracy;
mod classify_command;
mod classify_demo;
mod classify_points;
mod classify_real;
mod cli_errors;
mod clip_mesh;
mod composition_csv;
mod composition_data;
mod composition_formula;
mod dms_basis;
mod dms_simplex;
mod layers;
mod pattern_file;
mod pattern_fit;
mod pattern_fit_command;
mod pattern_io;
mod pattern_surface;
mod raster_coverage;
mod recalc;
mod reference_exact;
mod render_frame;
mod render_thickness;
mod sample_solid_degenerate;
mod sample_solid_demo;
mod sample_solid_reach;
mod sample_solid_real;
mod tui_app;
mod tui_encoders;
mod tui_tmux;
mod voxel_caster;
mod voxel_nrrd;
mod voxel_render_command;
mod voxel_scan;
mod voxel_volumes;
