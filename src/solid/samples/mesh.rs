//! Watertight tessellation of a sample solid (DESIGN.md §4, §5).
//!
//! The domain is covered by a quadtree whose roots are the active support cells (those where
//! W may be positive; elsewhere W ≤ 0 is certain). Each leaf is a fan of triangles from its
//! centre to its boundary — its corners and every corner of a finer neighbour on its edges, so
//! neighbouring leaves share edges exactly and nothing cracks. Each fan triangle is clipped to
//! W > 0 (marching triangles): vertices where W > 0 carry a top (c + √W) and a bottom (c − √W)
//! sheet vertex; an edge whose ends differ carries one rim vertex at the root of W on it,
//! shared by both sheets and by both triangles of the edge, so the two sheets close along the
//! rim (a root at a lattice point where W is exactly 0 is that point's, see [`VKey`]). Leaves split while their chordal error, measured on the exact surface, exceeds the
//! request; a split marks same-size or larger neighbours for re-measurement (they gain
//! boundary vertices), so the reported error is that of the final mesh.
//!
//! Leaves also split around every sample inside the solid until some vertex near it is
//! inside, so no part of the solid that holds a sample is lost between lattice points.
//!
//! Chordal error is measured on the exact surface ([`super::probe`]) at each triangle's
//! centroid and edge midpoints, for both sheets at once; every edge and triangle is measured
//! once (cached by its vertices), so re-measuring a neighbour after a split only probes the
//! triangles that changed. Leaves are measured in parallel against the caches of earlier
//! rounds and the new entries merged in leaf order: the mesh does not depend on the thread
//! count.

use std::collections::{HashMap, HashSet};

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::probe::{distance_bound, rim_root, Rim};
use super::{ClusterSolid, Field};
use crate::solid::{Tessellation, TriangleMesh};

/// Deepest split of a root cell: leaves down to cell/2^MAX_DEPTH.
const MAX_DEPTH: u32 = 11;
/// Triangles whose exact normals turn by more than this (|n₁ − n₂|, about radians) get
/// three more probes: on the strongly curved parts next to the rim, the distance between the
/// centroid and edge-midpoint probes rose up to 30% over theirs at 1 in 5,000 random points
/// of the demo mesh at 2e-3; with them, none did.
const MORE_PROBES_TURN: f64 = 0.5;
/// Splitting stops past this many leaves (the error reached is then reported as it is).
const MAX_LEAVES: usize = 300_000;

/// Hash maps and sets keyed by lattice points and vertices (fixed seed: nothing depends on
/// their order, and runs stay alike).
type Map<K, V> = HashMap<K, V, foldhash::fast::FixedState>;
type Set<K> = HashSet<K, foldhash::fast::FixedState>;

/// A lattice point in units of cell / 2^(MAX_DEPTH+1) from the support grid's origin.
type P = (i64, i64);

/// A mesh vertex: on the top (`true`) or bottom sheet over a lattice point, or on the rim
/// of a lattice edge (ends in ascending order), shared by both sheets. An edge whose outside
/// end has W exactly 0 (where the support of every basis function ends, W is 0 over whole
/// regions) has its root at that end: its rim vertex is `Rim(p, p)` of that lattice point,
/// shared by every edge that ends there, so no two rim vertices coincide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum VKey {
    Sheet(P, bool),
    Rim(P, P),
}

impl VKey {
    /// The same vertex on the other sheet (rim vertices are on both).
    fn mirror(self) -> VKey {
        match self {
            VKey::Sheet(p, top) => VKey::Sheet(p, !top),
            rim => rim,
        }
    }
}

/// A mesh edge between two top-sheet (or rim) vertices, ends in ascending order; it stands
/// for its bottom mirror too.
type EKey = (VKey, VKey);

fn edge_key(a: VKey, b: VKey) -> EKey {
    (a.min(b), a.max(b))
}

#[derive(Debug, Clone, Copy)]
struct Leaf {
    x: i64,
    y: i64,
    size: i64,
    alive: bool,
}

struct LeafResult {
    /// Top-sheet triangles, counter-clockwise seen from outside; each stands for its bottom
    /// mirror too.
    triangles: Vec<[VKey; 3]>,
    error: f64,
    /// No vertex of the fan has W > 0.
    empty: bool,
}

struct Mesher<'a> {
    solid: &'a ClusterSolid,
    unit: f64,
    origin: DVec2,
    leaves: Vec<Leaf>,
    index: Map<(i64, i64, i64), usize>,
    corners: Set<P>,
    values: Map<P, Field>,
    rims: Map<(P, P), Rim>,
    results: Vec<Option<LeafResult>>,
    /// Chordal error bounds at edge midpoints and at top triangles (with their mirrors):
    /// each the largest over both sheets, and a triangle's over its centroid and edges.
    edge_errors: Map<EKey, f64>,
    triangle_errors: Map<[VKey; 3], f64>,
}

/// Errors a leaf measured that the caches did not hold yet.
#[derive(Default)]
struct NewErrors {
    edges: Vec<(EKey, f64)>,
    triangles: Vec<([VKey; 3], f64)>,
}

pub(super) fn tessellate(solid: &ClusterSolid, max_error: f64) -> Tessellation {
    let max_error = if max_error > 0.0 { max_error } else { 0.0 };
    let grid = solid.space.grid();
    let root = 1i64 << (MAX_DEPTH + 1);
    let mut m = Mesher {
        solid,
        unit: grid.cell / root as f64,
        origin: grid.origin,
        leaves: vec![],
        index: Map::default(),
        corners: Set::default(),
        values: Map::default(),
        rims: Map::default(),
        results: vec![],
        edge_errors: Map::default(),
        triangle_errors: Map::default(),
    };
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            if solid.cell_bound(i, j).is_some_and(|b| b.active()) {
                m.add_leaf(i as i64 * root, j as i64 * root, root);
            }
        }
    }
    loop {
        m.measure_dirty(max_error, false);
        if !m.split_over(max_error) {
            break;
        }
    }
    // Leaves left over the error (at the depth or leaf limit) were measured only until
    // they failed: measure them in full, so the reported error is the mesh's.
    for k in 0..m.leaves.len() {
        if m.results[k].as_ref().is_some_and(|r| r.error > max_error) {
            m.results[k] = None;
        }
    }
    m.measure_dirty(max_error, true);
    m.assemble()
}

impl Mesher<'_> {
    fn add_leaf(&mut self, x: i64, y: i64, size: i64) {
        self.index.insert((x, y, size), self.leaves.len());
        self.leaves.push(Leaf {
            x,
            y,
            size,
            alive: true,
        });
        self.results.push(None);
        for c in [(x, y), (x + size, y), (x + size, y + size), (x, y + size)] {
            self.corners.insert(c);
        }
    }

    fn domain(&self, p: P) -> DVec2 {
        self.origin + DVec2::new(p.0 as f64, p.1 as f64) * self.unit
    }

    /// The leaf's boundary, counter-clockwise from its lower-left corner, with the corners of
    /// finer neighbours on its edges.
    fn cycle(&self, l: &Leaf) -> Vec<P> {
        let c = [
            (l.x, l.y),
            (l.x + l.size, l.y),
            (l.x + l.size, l.y + l.size),
            (l.x, l.y + l.size),
        ];
        let mut out = Vec::with_capacity(8);
        for k in 0..4 {
            out.push(c[k]);
            self.hanging(c[k], c[(k + 1) % 4], &mut out);
        }
        out
    }

    fn hanging(&self, a: P, b: P, out: &mut Vec<P>) {
        let mid = ((a.0 + b.0) / 2, (a.1 + b.1) / 2);
        if (b.0 - a.0).abs() + (b.1 - a.1).abs() >= 2 && self.corners.contains(&mid) {
            self.hanging(a, mid, out);
            out.push(mid);
            self.hanging(mid, b, out);
        }
    }

    fn centre(l: &Leaf) -> P {
        (l.x + l.size / 2, l.y + l.size / 2)
    }

    /// Fan triangles of a leaf, counter-clockwise in the domain.
    fn fan(&self, l: &Leaf) -> Vec<[P; 3]> {
        let cyc = self.cycle(l);
        let c = Self::centre(l);
        (0..cyc.len())
            .map(|k| [c, cyc[k], cyc[(k + 1) % cyc.len()]])
            .collect()
    }

    fn inside(&self, p: P) -> bool {
        self.values[&p].w > 0.0
    }

    /// The key of the rim vertex on lattice edge a–b (`a_inside` says which end is inside): the
    /// ends in ascending order, or the outside end twice where W is exactly 0 there (see
    /// [`VKey`]).
    fn rim_key(&self, a: P, b: P, a_inside: bool) -> (P, P) {
        let outside = if a_inside { b } else { a };
        if self.values[&outside].w == 0.0 {
            (outside, outside)
        } else {
            (a.min(b), a.max(b))
        }
    }

    /// Measures the leaves without a result; unless `exhaustive`, a leaf's measuring stops
    /// at its first probe over the error (it will be split).
    fn measure_dirty(&mut self, max_error: f64, exhaustive: bool) {
        let dirty: Vec<usize> = (0..self.leaves.len())
            .filter(|&k| self.leaves[k].alive && self.results[k].is_none())
            .collect();
        let fans: Vec<Vec<[P; 3]>> = dirty
            .par_iter()
            .map(|&k| self.fan(&self.leaves[k]))
            .collect();
        // Vertex fields, each evaluated once.
        let mut need: Vec<P> = fans
            .iter()
            .flatten()
            .flatten()
            .filter(|p| !self.values.contains_key(p))
            .copied()
            .collect();
        need.sort_unstable();
        need.dedup();
        let us: Vec<DVec2> = need.iter().map(|&p| self.domain(p)).collect();
        for (p, f) in need.into_iter().zip(self.solid.fields(&us)) {
            self.values.insert(p, f);
        }
        // Rim roots, each found once on the edge in canonical order.
        let mesher = &*self;
        let mut edges: Vec<(P, P)> = fans
            .par_iter()
            .flat_map_iter(|fan| {
                fan.iter().flat_map(move |t| {
                    (0..3).filter_map(move |e| {
                        let (a, b) = (t[e], t[(e + 1) % 3]);
                        let a_inside = mesher.inside(a);
                        let key =
                            (a_inside != mesher.inside(b)).then(|| mesher.rim_key(a, b, a_inside));
                        key.filter(|k| !mesher.rims.contains_key(k))
                    })
                })
            })
            .collect();
        edges.par_sort_unstable();
        edges.dedup();
        let roots: Vec<Rim> = edges
            .par_iter()
            .map(|&(a, b)| {
                let (fa, fb) = (&self.values[&a], &self.values[&b]);
                if a == b {
                    Rim {
                        u: self.domain(a),
                        field: *fa,
                    }
                } else {
                    rim_root(
                        self.solid,
                        (self.domain(a), fa),
                        (self.domain(b), fb),
                        max_error,
                    )
                }
            })
            .collect();
        for (e, r) in edges.into_iter().zip(roots) {
            self.rims.insert(e, r);
        }
        // In two passes, checkerboard by leaf position, so that neighbours of one size are
        // measured in different passes and the second finds their shared edges cached.
        for colour in 0..2 {
            let group: Vec<usize> = (0..dirty.len())
                .filter(|&i| {
                    let l = &self.leaves[dirty[i]];
                    (l.x / l.size + l.y / l.size).rem_euclid(2) == colour
                })
                .collect();
            let results: Vec<(LeafResult, NewErrors)> = group
                .par_iter()
                .map(|&i| self.clip_and_measure(&fans[i], max_error, !exhaustive))
                .collect();
            let (measured, new): (Vec<LeafResult>, Vec<NewErrors>) = results.into_iter().unzip();
            // Entries two leaves both measured are equal (each is a function of its key), so
            // the two caches take theirs side by side.
            let (edge_errors, triangle_errors) = (&mut self.edge_errors, &mut self.triangle_errors);
            rayon::join(
                || {
                    for (key, e) in new.iter().flat_map(|n| &n.edges) {
                        edge_errors.entry(*key).or_insert(*e);
                    }
                },
                || {
                    for (key, e) in new.iter().flat_map(|n| &n.triangles) {
                        triangle_errors.entry(*key).or_insert(*e);
                    }
                },
            );
            for (i, r) in group.into_iter().zip(measured) {
                self.results[dirty[i]] = Some(r);
            }
        }
    }

    /// Position (u, s) in the domain of a mesh vertex.
    fn position(&self, v: VKey) -> (DVec2, f64) {
        match v {
            VKey::Sheet(p, top) => {
                let f = self.values[&p];
                let r = f.w.max(0.0).sqrt();
                (self.domain(p), if top { f.c + r } else { f.c - r })
            }
            VKey::Rim(a, b) => {
                let r = &self.rims[&(a.min(b), a.max(b))];
                (r.u, r.field.c)
            }
        }
    }

    /// Clips a leaf's fan to W > 0 and measures its triangles; unless exhaustive, stops at
    /// the first triangle over the error (the leaf will be split).
    fn clip_and_measure(
        &self,
        fan: &[[P; 3]],
        max_error: f64,
        stop_early: bool,
    ) -> (LeafResult, NewErrors) {
        let mut triangles = Vec::new();
        for t in fan {
            // The clipped polygon on the top sheet.
            let mut poly: Vec<VKey> = Vec::with_capacity(4);
            let inside = t.map(|p| self.inside(p));
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if inside[e] {
                    poly.push(VKey::Sheet(a, true));
                }
                if inside[e] != inside[(e + 1) % 3] {
                    let (p, q) = self.rim_key(a, b, inside[e]);
                    poly.push(VKey::Rim(p, q));
                }
            }
            // Two edges ending at the same point rim give it twice in a row.
            poly.dedup();
            if poly.len() > 1 && poly.first() == poly.last() {
                poly.pop();
            }
            for k in 1..poly.len().saturating_sub(1) {
                triangles.push([poly[0], poly[k], poly[k + 1]]);
            }
        }
        // A leaf that fails is split and its triangles dropped: measuring the likeliest to
        // fail first (by the normals' turn, which costs no evaluation) wastes the least.
        let turns: Vec<(f64, f64)> = triangles.iter().map(|&t| self.turn(t)).collect();
        let mut order: Vec<usize> = (0..triangles.len()).collect();
        if stop_early {
            order.sort_by(|&a, &b| turns[b].0.total_cmp(&turns[a].0).then(a.cmp(&b)));
        }
        let mut new = NewErrors::default();
        let mut error: f64 = 0.0;
        for k in order {
            let e = self.triangle_error(triangles[k], turns[k].1, max_error, &mut new);
            error = error.max(e);
            if stop_early && error > max_error {
                break;
            }
        }
        let empty = !fan.iter().flatten().any(|&p| self.inside(p));
        (
            LeafResult {
                triangles,
                error,
                empty,
            },
            new,
        )
    }

    /// How far a top triangle's exact normals turn, over its edges and both sheets: the
    /// largest L·|n₁ − n₂| (8 times a circular arc's deviation from the chord L) and the
    /// largest |n₁ − n₂| (about the angle).
    fn turn(&self, top: [VKey; 3]) -> (f64, f64) {
        let mut worst = (0.0f64, 0.0f64);
        for sheet in [top, top.map(VKey::mirror)] {
            let at = sheet.map(|v| self.vertex(v));
            for k in 0..3 {
                let (a, b) = (at[k], at[(k + 1) % 3]);
                let angle = a.1.distance(b.1);
                worst.0 = worst.0.max(a.0.distance(b.0) * angle);
                worst.1 = worst.1.max(angle);
            }
        }
        worst
    }

    /// A mesh vertex as (u₁, u₂, s) and the unit outward normal there, in domain components,
    /// of the exact surface: −∇F normalized (straight up on the top sheet, down elsewhere,
    /// where ∇F vanishes).
    fn vertex(&self, v: VKey) -> (DVec3, DVec3) {
        let (u, s, field, fallback) = match v {
            VKey::Sheet(p, top) => {
                let f = &self.values[&p];
                let r = f.w.max(0.0).sqrt();
                let (s, up) = if top { (f.c + r, 1.0) } else { (f.c - r, -1.0) };
                (self.domain(p), s, f, up)
            }
            VKey::Rim(a, b) => {
                let r = &self.rims[&(a.min(b), a.max(b))];
                (r.u, r.field.c, &r.field, -1.0)
            }
        };
        let (gu, gs) = field.grad_f(s);
        let length = (gu.length_squared() + gs * gs).sqrt();
        let normal = if length > 0.0 && length.is_finite() {
            DVec3::new(-gu.x, -gu.y, -gs) / length
        } else {
            DVec3::new(0.0, 0.0, fallback)
        };
        (DVec3::new(u.x, u.y, s), normal)
    }

    /// The error bound of a top triangle and its bottom mirror: the largest at its centroid
    /// and edge midpoints, and where the exact normals turn by more than
    /// [`MORE_PROBES_TURN`] (`turn`, from [`Mesher::turn`]) also halfway from the centroid to
    /// each vertex.
    fn triangle_error(
        &self,
        top: [VKey; 3],
        turn: f64,
        max_error: f64,
        new: &mut NewErrors,
    ) -> f64 {
        if let Some(&e) = self.triangle_errors.get(&top) {
            return e;
        }
        let mut worst = self.probe(top, [1.0 / 3.0; 3], max_error);
        if turn > MORE_PROBES_TURN {
            for k in 0..3 {
                let mut w = [1.0 / 6.0; 3];
                w[k] = 2.0 / 3.0;
                worst = worst.max(self.probe(top, w, max_error));
            }
        }
        for k in 0..3 {
            let key = edge_key(top[k], top[(k + 1) % 3]);
            let e = match self.edge_errors.get(&key) {
                Some(&e) => e,
                None => match new.edges.iter().find(|(k, _)| *k == key) {
                    Some(&(_, e)) => e,
                    None => {
                        let e = self.probe([key.0, key.1], [0.5; 2], max_error);
                        new.edges.push((key, e));
                        e
                    }
                },
            };
            worst = worst.max(e);
        }
        new.triangles.push((top, worst));
        worst
    }

    /// The larger error bound, over both sheets, at the point with barycentric `weights` on
    /// the top vertices `top` and on their bottom mirrors.
    fn probe<const N: usize>(&self, top: [VKey; N], weights: [f64; N], max_error: f64) -> f64 {
        let pt = top.map(|v| self.position(v));
        let u = (0..N).fold(DVec2::ZERO, |acc, k| acc + pt[k].0 * weights[k]);
        let field = self.solid.field(u);
        let mut worst: f64 = 0.0;
        for (sheet, p) in [(1.0, pt), (-1.0, top.map(|v| self.position(v.mirror())))] {
            let s = (0..N).fold(0.0, |acc, k| acc + p[k].1 * weights[k]);
            let verts = p.map(|(uv, sv)| DVec3::new(uv.x, uv.y, sv));
            let d = distance_bound(self.solid, u, s, &field, sheet, &verts, max_error);
            worst = worst.max(d);
        }
        worst
    }

    /// Splits every measured leaf over the error, and every leaf around a seed (a sample
    /// inside the solid) where no fan vertex is inside yet; returns whether any was split.
    fn split_over(&mut self, max_error: f64) -> bool {
        let splittable = |k: usize| self.leaves[k].alive && self.leaves[k].size > 2;
        let mut over: Vec<usize> = (0..self.leaves.len())
            .filter(|&k| {
                splittable(k)
                    && self.results[k]
                        .as_ref()
                        .is_some_and(|r| r.error > max_error)
            })
            .collect();
        for u in &self.solid.seeds {
            let q = ((*u - self.origin) / self.unit).floor();
            if let Some(k) = self.leaf_at(q.x as i64, q.y as i64) {
                if splittable(k) && self.results[k].as_ref().is_some_and(|r| r.empty) {
                    over.push(k);
                }
            }
        }
        over.sort_unstable();
        over.dedup();
        let alive = self.leaves.iter().filter(|l| l.alive).count();
        if over.is_empty() || alive + 3 * over.len() > MAX_LEAVES {
            return false;
        }
        for k in over {
            let l = self.leaves[k];
            self.leaves[k].alive = false;
            self.results[k] = None;
            self.index.remove(&(l.x, l.y, l.size));
            let h = l.size / 2;
            for (dx, dy) in [(0, 0), (h, 0), (h, h), (0, h)] {
                self.add_leaf(l.x + dx, l.y + dy, h);
            }
            // Neighbours across each edge gain a boundary vertex at its midpoint.
            for (px, py) in [
                (l.x + h, l.y - 1),
                (l.x + l.size + 1, l.y + h),
                (l.x + h, l.y + l.size + 1),
                (l.x - 1, l.y + h),
            ] {
                if let Some(n) = self.leaf_at(px, py) {
                    if self.leaves[n].size >= l.size {
                        self.results[n] = None;
                    }
                }
            }
        }
        true
    }

    /// The live leaf containing lattice point (px, py).
    fn leaf_at(&self, px: i64, py: i64) -> Option<usize> {
        (0..=MAX_DEPTH + 1).find_map(|d| {
            let size = 1i64 << (MAX_DEPTH + 1 - d);
            let (x, y) = (px.div_euclid(size) * size, py.div_euclid(size) * size);
            self.index.get(&(x, y, size)).copied()
        })
    }

    fn assemble(self) -> Tessellation {
        let mut order: Vec<usize> = (0..self.leaves.len())
            .filter(|&k| self.leaves[k].alive)
            .collect();
        order.sort_by_key(|&k| (self.leaves[k].y, self.leaves[k].x));
        let mut ids: Map<VKey, u32> = Map::default();
        let mut keys: Vec<VKey> = Vec::new();
        let mut mesh = TriangleMesh::default();
        let mut error: f64 = 0.0;
        for k in order {
            let r = self.results[k]
                .as_ref()
                .expect("every live leaf is measured");
            error = error.max(r.error);
            for t in &r.triangles {
                let bottom = [t[0].mirror(), t[2].mirror(), t[1].mirror()];
                for tri in [*t, bottom] {
                    mesh.triangles.push(tri.map(|v| {
                        *ids.entry(v).or_insert_with(|| {
                            keys.push(v);
                            keys.len() as u32 - 1
                        })
                    }));
                }
            }
        }
        if mesh.triangles.is_empty() {
            return Tessellation::empty();
        }
        // Each vertex's position and exact normal, in parallel (in key order: the mesh does
        // not depend on the thread count).
        let frame = self.solid.frame;
        let vertices: Vec<(DVec3, DVec3)> = keys
            .par_iter()
            .map(|&v| {
                let (u, s) = self.position(v);
                let n = self.vertex(v).1;
                (
                    frame.to_prism(u, s),
                    frame.vector_to_prism(n.truncate(), n.z),
                )
            })
            .collect();
        (mesh.positions, mesh.normals) = vertices.into_iter().unzip();
        Tessellation {
            mesh,
            chordal_error: error,
        }
    }
}
