//! The figures of docs/sample-solid.md: for each sample CSV given, the sample solid at
//! default options over each domain (principal axes, base), with its build time, its
//! tessellation at a chordal error of 1e-3 and the `describe` figures of
//! [`SampleSolid::figures`], clipped to the prism.
//!
//! `cargo run --release --example sample_solid_figures -- FILE.csv… [--reach R]`

use std::path::Path;
use std::time::Instant;

use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::clip::ConvexPolyhedron;
use prismview::solid::samples::{Domain, SampleSolid, SampleSolidOptions};
use prismview::solid::Surface;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reach = args
        .iter()
        .position(|a| a == "--reach")
        .map(|k| args[k + 1].parse::<f64>().expect("--reach R"));
    let files = args
        .iter()
        .enumerate()
        .filter(|(k, a)| !a.starts_with("--") && (*k == 0 || args[k - 1] != "--reach"))
        .map(|(_, a)| a);
    for path in files {
        let table = read_samples(Path::new(path), &ReadOptions::default()).expect("a sample file");
        let points: Vec<_> = table.rows.iter().map(|r| r.prism).collect();
        for domain in [Domain::PrincipalAxes, Domain::Base] {
            let opts = SampleSolidOptions {
                domain,
                reach,
                ..Default::default()
            };
            let t = Instant::now();
            let solid = SampleSolid::build(&points, &opts).expect("a solid");
            let built = t.elapsed();
            let t = Instant::now();
            let tess = solid.tessellate(1e-3);
            let meshed = t.elapsed();
            let f = solid.figures(Some(&ConvexPolyhedron::prism()));
            let r = solid.report();
            println!(
                "{path} {domain:?}: {} samples ({} distinct), R {:.4}, δ {:.4}, h {:.4}, {} clusters \
                 ({} merged), {} knots + {} others, {} unknowns, {} rounds, {} beyond R; \
                 build {built:.1?}; tessellation 1e-3: {} triangles in {meshed:.1?}\n  \
                 inside {:.4}, components {} {:?}, dropped {}, volume {:.3e} ± {:.1e}, \
                 far {:.4} ± {:.4}, clipped share {:.4} ± {:.4}, clipped volume {:.3e}, \
                 clipped far {:.4}; warnings {:?}",
                r.samples,
                r.distinct,
                r.reach,
                r.margin,
                r.spacing,
                r.clusters,
                r.merged_clusters,
                r.knots,
                r.ghost_knots,
                r.unknowns,
                r.rounds,
                r.positive_beyond_reach,
                tess.mesh.triangles.len(),
                f.inside,
                f.components,
                f.samples_per_component,
                f.dropped_pieces,
                f.volume.value,
                f.volume.error,
                f.far_share.value,
                f.far_share.error,
                f.clipped_share.value,
                f.clipped_share.error,
                f.clipped_volume.value,
                f.clipped_far_share.value,
                r.warnings
            );
        }
    }
}
