//! Real data: the 550 Norilsk–Talnakh spinels of Schoneveld et al. (2020), recalculated from
//! their oxides, classified against the demo pattern fitted from the same data.

use std::sync::Arc;

use crate::common::real::SCHONEVELD;
use crate::common::shared_data;
use prismview::analysis::classified::inputs_from_tables;
use prismview::analysis::classify::{classify_inputs, DecidedBy, CLASSIFY_MAX_ERROR};
use prismview::analysis::PatternIndex;
use prismview::composition::{read_samples, ReadOptions};
use prismview::solid::{PatternSolid, Surface};

const DEMO: &str = include_str!("../../data/demo-pattern.toml");

#[test]
fn schoneveld_against_the_pattern_fitted_from_it() {
    let Some(data) = shared_data(SCHONEVELD) else {
        return;
    };
    let table = read_samples(&data, &ReadOptions::default()).unwrap();
    let input = inputs_from_tables(std::slice::from_ref(&table)).remove(0);
    let (solid, meta, _) = PatternSolid::from_toml_str("demo-pattern.toml", DEMO).unwrap();
    let solid: Arc<dyn Surface> = Arc::new(solid);
    let tess = solid.tessellate(CLASSIFY_MAX_ERROR);
    let idx = PatternIndex::new(&meta.name, solid.clone(), &tess);
    let verdicts = classify_inputs(std::slice::from_ref(&idx), std::slice::from_ref(&input));
    let rows = &verdicts[0];
    let inside = rows.iter().filter(|v| v[0].inside).count();
    let by_surface = rows
        .iter()
        .filter(|v| v[0].decided_by == DecidedBy::Surface)
        .count();
    println!(
        "{} rows read ({} skipped): {inside} inside ({:.1} %), {by_surface} decided on the spline",
        input.rows.len(),
        table.skipped.len(),
        100.0 * inside as f64 / input.rows.len() as f64
    );
    assert!(input.rows.len() > 400);
    for (row, v) in input.rows.iter().zip(rows) {
        // The spline's own test, where it is reliable (clear of the surface).
        if v[0].distance.abs() > 1e-3 {
            assert_eq!(
                v[0].inside,
                solid.contains(row.position),
                "line {}",
                row.line
            );
        }
    }
    // The pattern encloses 90 % of the published-apfu compositions; recalculated from the
    // oxides (Droop Fe³⁺, not the authors' own), most stay inside.
    let fraction = inside as f64 / input.rows.len() as f64;
    assert!(fraction > 0.6 && fraction < 0.98, "{fraction}");
}
