//! Knot clouds for DMS splines and the validator of the knot conditions (DESIGN.md §4).
//!
//! Each vertex i of a triangulation gets a cloud tᵢ,₀ = vertex, tᵢ,₁ … tᵢ,ₙ. For a triangle
//! I = (i₀, i₁, i₂) (counter-clockwise) and |β| = n the DMS basis needs:
//! 1. every triangle (tᵢ₀,β₀, tᵢ₁,β₁, tᵢ₂,β₂) non-degenerate and counter-clockwise like I;
//! 2. the intersection Ω_I of their interiors non-empty;
//! 3. the knots of I's three clouds in general position: no three collinear (in particular no
//!    vertex and two of its own cloud knots, and no two knots equal).
//!
//! [`KnotClouds::golden`] places cloud knots at golden-angle steps around the vertex, at radii
//! between 1/8 and 1/4 of its shortest incident edge — the construction that was checked
//! numerically — or of twice the smallest inradius of its triangles where that is shorter
//! (slivers). [`KnotClouds::validate`] checks the three conditions with exact predicates and
//! [`KnotClouds::repair`] moves the knots of offending vertices (and says so).

use glam::DVec2;
use rayon::prelude::*;

use super::simplex::orient;

/// The golden angle π(3 − √5), in radians.
pub const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// Cloud radii as fractions of the vertex's shortest incident edge.
pub const INNER_RADIUS: f64 = 0.125;
pub const OUTER_RADIUS: f64 = 0.25;

/// How often [`KnotClouds::repair`] moves a vertex's cloud before giving up.
const REPAIR_ATTEMPTS: u32 = 12;

/// Knot clouds of degree n: n + 1 knots per vertex, the vertex first.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotClouds {
    degree: usize,
    knots: Vec<DVec2>,
    /// Shortest incident edge per vertex (the clouds' length scale).
    scale: Vec<f64>,
}

/// A violated knot condition, located by triangle (index into the triangle list).
#[derive(Debug, Clone, PartialEq)]
pub enum KnotProblem {
    /// Condition 1: (tᵢ₀,β₀, tᵢ₁,β₁, tᵢ₂,β₂) is degenerate or clockwise.
    Flipped { triangle: usize, beta: [usize; 3] },
    /// Condition 2: the β triangles of I have no common interior point.
    EmptyIntersection { triangle: usize },
    /// Condition 3: three knots of I's clouds are collinear; each knot as (vertex, cloud index).
    Collinear {
        triangle: usize,
        knots: [(u32, usize); 3],
    },
}

impl std::fmt::Display for KnotProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KnotProblem::Flipped { triangle, beta } => write!(
                f,
                "triangle {triangle}: the knot triangle for β = {beta:?} is degenerate or \
                 oriented against the triangle"
            ),
            KnotProblem::EmptyIntersection { triangle } => write!(
                f,
                "triangle {triangle}: the knot triangles of its β have no common interior point"
            ),
            KnotProblem::Collinear { triangle, knots } => write!(
                f,
                "triangle {triangle}: knots {knots:?} (vertex, cloud index) are collinear"
            ),
        }
    }
}

/// A cloud that [`KnotClouds::repair`] moved, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct MovedKnots {
    pub vertex: u32,
    pub reason: String,
}

/// The knot conditions could not be met by moving knots.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "knot clouds violate the DMS conditions after {attempts} repairs: {first} ({count} problems)"
)]
pub struct KnotError {
    pub attempts: u32,
    pub first: String,
    pub count: usize,
}

impl KnotClouds {
    /// Golden-angle clouds of `degree` over the triangulation (`triangles` counter-clockwise
    /// vertex triples).
    pub fn golden(vertices: &[DVec2], triangles: &[[u32; 3]], degree: usize) -> KnotClouds {
        let mut scale = vec![f64::INFINITY; vertices.len()];
        for t in triangles {
            let p = t.map(|i| vertices[i as usize]);
            let lengths = [0, 1, 2].map(|e| p[e].distance(p[(e + 1) % 3]));
            // Twice the inradius: on slivers the shortest edge overstates the room a cloud
            // has before a β triangle flips.
            let area = 0.5 * (p[1] - p[0]).perp_dot(p[2] - p[0]).abs();
            let room = 4.0 * area / lengths.iter().sum::<f64>();
            for e in 0..3 {
                let (a, b) = (t[e] as usize, t[(e + 1) % 3] as usize);
                let len = lengths[e].min(room);
                scale[a] = scale[a].min(len);
                scale[b] = scale[b].min(len);
            }
        }
        for s in &mut scale {
            if !s.is_finite() {
                *s = 0.0; // an isolated vertex carries no basis function
            }
        }
        let mut clouds = KnotClouds {
            degree,
            knots: vec![DVec2::ZERO; vertices.len() * (degree + 1)],
            scale,
        };
        for (i, &v) in vertices.iter().enumerate() {
            clouds.place(i, v, 0);
        }
        clouds
    }

    /// Places vertex i's cloud; `attempt` > 0 turns it and draws it in towards the vertex.
    fn place(&mut self, i: usize, v: DVec2, attempt: u32) {
        let n = self.degree;
        let shrink = 0.8f64.powi(attempt as i32);
        let turn = attempt as f64 * 0.713;
        let base = i * (n + 1);
        self.knots[base] = v;
        for j in 1..=n {
            let f = if n == 1 {
                0.5
            } else {
                (j - 1) as f64 / (n - 1) as f64
            };
            let r = self.scale[i] * (INNER_RADIUS + f * (OUTER_RADIUS - INNER_RADIUS)) * shrink;
            // A global knot counter, so neighbouring clouds are not rotated copies.
            let theta = ((i * n + j) as f64) * GOLDEN_ANGLE + turn;
            self.knots[base + j] = v + r * DVec2::new(theta.cos(), theta.sin());
        }
    }

    /// Clouds given knot by knot: vertex i's cloud is `knots[i(n+1)..(i+1)(n+1)]`, vertex first
    /// (the length must be a multiple of n + 1). Used as they are; call
    /// [`KnotClouds::validate`].
    pub fn from_knots(degree: usize, knots: Vec<DVec2>) -> KnotClouds {
        let count = knots.len() / (degree + 1);
        KnotClouds {
            degree,
            knots,
            scale: vec![0.0; count],
        }
    }

    /// Every knot, vertex by vertex.
    pub fn knots(&self) -> &[DVec2] {
        &self.knots
    }

    pub fn degree(&self) -> usize {
        self.degree
    }

    pub fn vertex_count(&self) -> usize {
        self.knots.len() / (self.degree + 1)
    }

    /// Vertex i's cloud tᵢ,₀ … tᵢ,ₙ.
    pub fn cloud(&self, i: usize) -> &[DVec2] {
        &self.knots[i * (self.degree + 1)..(i + 1) * (self.degree + 1)]
    }

    /// Every violated condition, in triangle order.
    pub fn validate(&self, triangles: &[[u32; 3]]) -> Vec<KnotProblem> {
        // Triangle by triangle in parallel, the problems in triangle order.
        triangles
            .par_iter()
            .enumerate()
            .flat_map_iter(|(t, tri)| {
                let mut problems = Vec::new();
                self.validate_triangle(t, *tri, &mut problems);
                problems
            })
            .collect()
    }

    fn validate_triangle(&self, t: usize, tri: [u32; 3], out: &mut Vec<KnotProblem>) {
        let n = self.degree;
        let clouds = tri.map(|i| self.cloud(i as usize));
        let mut knot_triangles = Vec::new();
        let mut flipped = false;
        for b0 in 0..=n {
            for b1 in 0..=(n - b0) {
                let beta = [b0, b1, n - b0 - b1];
                let k = [clouds[0][beta[0]], clouds[1][beta[1]], clouds[2][beta[2]]];
                if orient(k[0], k[1], k[2]) <= 0.0 {
                    out.push(KnotProblem::Flipped { triangle: t, beta });
                    flipped = true;
                }
                knot_triangles.push(k);
            }
        }
        if !flipped && !common_interior_point(&knot_triangles) {
            out.push(KnotProblem::EmptyIntersection { triangle: t });
        }
        let all: Vec<((u32, usize), DVec2)> = (0..3)
            .flat_map(|s| (0..=n).map(move |j| (s, j)))
            .map(|(s, j)| ((tri[s], j), clouds[s][j]))
            .collect();
        for c in 2..all.len() {
            for b in 1..c {
                for a in 0..b {
                    if orient(all[a].1, all[b].1, all[c].1) == 0.0 {
                        out.push(KnotProblem::Collinear {
                            triangle: t,
                            knots: [all[a].0, all[b].0, all[c].0],
                        });
                    }
                }
            }
        }
    }

    /// Moves the clouds of vertices named by problems until [`KnotClouds::validate`] is clean.
    /// Returns one entry per move (the caller reports them); fails after a bounded number of
    /// attempts per vertex.
    pub fn repair(
        &mut self,
        vertices: &[DVec2],
        triangles: &[[u32; 3]],
    ) -> Result<Vec<MovedKnots>, KnotError> {
        let mut moved = Vec::new();
        let mut attempts = vec![0u32; vertices.len()];
        let mut round = 0;
        loop {
            let problems = self.validate(triangles);
            if problems.is_empty() {
                return Ok(moved);
            }
            round += 1;
            let mut culprits: Vec<(u32, String)> = Vec::new();
            for p in &problems {
                let vs: Vec<u32> = match p {
                    KnotProblem::Flipped { triangle, .. }
                    | KnotProblem::EmptyIntersection { triangle } => triangles[*triangle].to_vec(),
                    KnotProblem::Collinear { knots, .. } => knots
                        .iter()
                        .filter(|(_, j)| *j > 0)
                        .map(|(v, _)| *v)
                        .collect(),
                };
                for v in vs {
                    if !culprits.iter().any(|(c, _)| *c == v) {
                        culprits.push((v, p.to_string()));
                    }
                }
            }
            let exhausted = culprits.is_empty()
                || culprits
                    .iter()
                    .any(|(v, _)| attempts[*v as usize] >= REPAIR_ATTEMPTS);
            if exhausted {
                return Err(KnotError {
                    attempts: round - 1,
                    first: problems[0].to_string(),
                    count: problems.len(),
                });
            }
            culprits.sort_by_key(|(v, _)| *v);
            for (v, reason) in culprits {
                let i = v as usize;
                attempts[i] += 1;
                self.place(i, vertices[i], attempts[i]);
                moved.push(MovedKnots { vertex: v, reason });
            }
        }
    }
}

/// Whether the open triangles (all counter-clockwise) share an interior point: their
/// intersection is clipped in f64 and its centroid certified with exact predicates.
fn common_interior_point(triangles: &[[DVec2; 3]]) -> bool {
    let mut poly: Vec<DVec2> = triangles[0].to_vec();
    for t in &triangles[1..] {
        for e in 0..3 {
            poly = clip(&poly, t[e], t[(e + 1) % 3]);
            if poly.len() < 3 {
                return false;
            }
        }
    }
    let centroid = poly.iter().copied().sum::<DVec2>() / poly.len() as f64;
    triangles
        .iter()
        .all(|t| (0..3).all(|e| orient(t[e], t[(e + 1) % 3], centroid) > 0.0))
}

/// The part of a convex polygon left of the directed line a→b (Sutherland–Hodgman).
fn clip(poly: &[DVec2], a: DVec2, b: DVec2) -> Vec<DVec2> {
    let side = |p: DVec2| (b - a).perp_dot(p - a);
    let mut out = Vec::with_capacity(poly.len() + 1);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<DVec2>, Vec<[u32; 3]>) {
        let v = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        (v, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn golden_clouds_are_valid() {
        let (v, t) = square();
        for n in 1..=3 {
            let c = KnotClouds::golden(&v, &t, n);
            assert_eq!(c.validate(&t), vec![], "degree {n}");
            for (i, &vi) in v.iter().enumerate() {
                assert_eq!(c.cloud(i)[0], vi);
                // Right isosceles triangles with unit legs: twice the inradius, 2 − √2, is
                // shorter than any edge.
                let scale = 2.0 - 2f64.sqrt();
                for k in &c.cloud(i)[1..] {
                    let r = k.distance(vi) / scale;
                    assert!((0.125 - 1e-12..=0.25 + 1e-12).contains(&r), "{r}");
                }
            }
        }
    }

    #[test]
    fn opposite_knots_are_found_and_moved() {
        let (v, t) = square();
        let mut c = KnotClouds::golden(&v, &t, 2);
        // Vertex 0's two cloud knots opposite each other across it: collinear with it.
        c.knots[1] = DVec2::new(0.1, 0.1);
        c.knots[2] = DVec2::new(-0.1, -0.1);
        let problems = c.validate(&t);
        assert!(problems.iter().any(|p| matches!(
            p,
            KnotProblem::Collinear { knots, .. } if knots.contains(&(0, 0)) && knots.contains(&(0, 1))
        )));
        let moved = c.repair(&v, &t).unwrap();
        assert!(moved.iter().any(|m| m.vertex == 0));
        assert_eq!(c.validate(&t), vec![]);
    }

    #[test]
    fn a_flipped_knot_triangle_is_named() {
        let (v, t) = square();
        let mut c = KnotClouds::golden(&v, &t, 1);
        // Vertex 2's knot thrown far across the diagonal flips (t₀,₀, t₁,₀, t₂,₁).
        c.knots[5] = DVec2::new(-3.0, -2.9);
        assert!(c
            .validate(&t)
            .iter()
            .any(|p| matches!(p, KnotProblem::Flipped { triangle: 0, .. })));
    }
}
