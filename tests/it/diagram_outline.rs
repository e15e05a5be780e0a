//! The outline of a solid in the binary diagrams is the projection of the whole solid clipped
//! to the prism: the cells the rasterized tessellation covers are, to a cell, those in which
//! some composition inside the demo pattern lies, for Cr# and Fe3# against Mg#. The truth is
//! sampled in ratio space (each cell's column of compositions, the third ratio from 0 to 1),
//! where the Cr# of points near the Fe³⁺ corner spreads over the whole diagram; the demo
//! pattern reaches out of the prism and up to that corner, so clipping and the corner are
//! tested too.

use prismview::analysis::outline::DiagramAxes;
use prismview::composition::Ratios;
use prismview::solid::{PatternSolid, Surface};

use crate::common::Rng;

const DEMO: &str = include_str!("../../data/demo-pattern.toml");
const RES: usize = 32;
/// Compositions tried in each cell's column.
const PER_CELL: usize = 60;

#[test]
fn the_outline_region_is_the_projection_of_the_solid() {
    let (solid, _, _) = PatternSolid::from_toml_str("demo-pattern.toml", DEMO).unwrap();
    let mesh = solid.tessellate(2.5e-3).mesh;
    let n = RES as i64;
    let mut rng = Rng(7);
    for axes in [DiagramAxes::CrMg, DiagramAxes::Fe3Mg] {
        let covered = axes.cover(&mesh, |p| solid.contains(p), RES);
        // A cell holds the solid where some composition in its column is inside it.
        let hit: Vec<bool> = (0..RES * RES)
            .map(|cell| {
                let (i, j) = ((cell % RES) as f64, (cell / RES) as f64);
                (0..PER_CELL).any(|k| {
                    let mg = (i + rng.next()) / RES as f64;
                    let y = (j + rng.next()) / RES as f64;
                    let third = (k as f64 + rng.next()) / PER_CELL as f64;
                    let (cr_num, fe3_num) = match axes {
                        DiagramAxes::CrMg => (y, third),
                        DiagramAxes::Fe3Mg => (third, y),
                    };
                    let r = Ratios {
                        cr_num,
                        fe3_num,
                        fe2_num: 1.0 - mg,
                    };
                    solid.contains(r.to_prism())
                })
            })
            .collect();
        let get = |cells: &[bool], i: i64, j: i64| {
            (0..n).contains(&i) && (0..n).contains(&j) && cells[(j * n + i) as usize]
        };
        let near = |cells: &[bool], i: i64, j: i64| {
            (-1..=1).any(|di| (-1..=1).any(|dj| get(cells, i + di, j + dj)))
        };
        let (mut outlined, mut held) = (0, 0);
        for (i, j) in (0..n).flat_map(|j| (0..n).map(move |i| (i, j))) {
            if get(&hit, i, j) {
                held += 1;
                assert!(
                    near(&covered.cells, i, j),
                    "{axes:?}: the solid holds compositions in cell ({i}, {j}), outside its outline"
                );
            }
            if covered.get(i, j) {
                outlined += 1;
                assert!(
                    near(&hit, i, j),
                    "{axes:?}: cell ({i}, {j}) is outlined but holds no composition of the solid"
                );
            }
        }
        assert!(held > 20, "{axes:?}: {held}");
        let ratio = outlined as f64 / held as f64;
        assert!(
            (0.8..1.25).contains(&ratio),
            "{axes:?}: {outlined} cells outlined, {held} held"
        );
        let outline = covered.outline();
        assert!(!outline.is_empty());
        assert!(outline.iter().all(|c| c.first() == c.last() && c.len() > 3));
    }
}
