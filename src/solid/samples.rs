//! Sample solids (DESIGN.md §4): scattered samples made into the closed solid
//! {(u, s) : (s − c(u))² ≤ W(u)} over a domain plane, with c (the centre) and W (the squared
//! half-width) DMS splines fitted by regularized least squares.
//!
//! The surface is F(u, s) = W(u) − (s − c(u))² = 0: two sheets s = c ± √W meeting on the rim
//! W = 0, where the surface turns vertical. Inside means F ≥ 0 with W > 0 (the second
//! condition only removes the plane s = c where W vanishes identically, far from the data).
//!
//! # Guarantees
//! - [`SampleSolid::tessellate`] gives a closed, outward mesh ([`TriangleMesh::check`] holds)
//!   whose chordal error is measured on the exact surface; rim vertices lie on W = 0 and are
//!   shared by both sheets; normals come from ∇F.
//! - [`SampleSolid::crossings`] finds the ray's crossings of the exact surface to 1e-9.
//! - Building never panics: degenerate sample sets give a small solid or a named error.

mod cluster;
mod continuity;
mod domain;
mod figures;
mod fit;
mod layout;
mod mesh;
mod pieces;
mod probe;
mod rays;
mod reach;
mod system;

use std::sync::OnceLock;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::{Aabb, Surface, Tessellation, TriangleMesh};
use crate::spline::dms::DmsError;
use crate::spline::lsq::NotPositiveDefinite;

pub use cluster::{ClusterSolid, PieceMask};
pub use domain::{Domain, DomainFrame, FLAT_SPREAD};
pub use figures::{Estimate, SolidFigures};
pub use pieces::{Lattice, Pieces, NO_PIECE};
pub use reach::{default_reach, MAX_DEFAULT_REACH, MIN_DEFAULT_REACH, REACH_PER_NEIGHBOUR};

/// The margin δ is the reach over this, unless given.
pub const REACH_PER_MARGIN: f64 = 4.0;
/// Clusters are single-linkage groups of samples at this many reaches (DESIGN.md §4).
pub const LINK_PER_REACH: f64 = 2.0;
/// Default cap on the number of data knots of one cluster.
pub const DEFAULT_MAX_KNOTS: usize = 400;
/// The largest reach accepted, prism units: a tenth of the prism's height and more is no
/// longer an envelope of analyses.
pub const MAX_REACH: f64 = 0.2;

/// Chordal error of the tessellation whose bounds, grown by twice its error, are the
/// solid's (`Surface::bounds`: the voxel grid's extent; coarse, as they come before the work).
const BOUNDS_ERROR: f64 = 5e-3;

/// How a sample solid is built. Every field has a documented unit and default.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSolidOptions {
    /// Domain plane of every cluster. Default [`Domain::PrincipalAxes`] (each cluster's own).
    pub domain: Domain,
    /// Reach R, prism units: how far the solid may extend from its samples; clusters are
    /// linked at [`LINK_PER_REACH`]·R, the knot spacing is R/2 and the default margin R/4.
    /// Default `None`: [`default_reach`] of the data (a few median nearest-neighbour
    /// distances, clamped to [0.02, 0.05]). At most [`MAX_REACH`].
    pub reach: Option<f64>,
    /// Margin δ, prism units: the solid's half-thickness at a lone sample, and the depth W
    /// reaches (−δ²) away from the data. Default `None`: R/[`REACH_PER_MARGIN`].
    pub margin: Option<f64>,
    /// Fraction of the samples (0 < f ≤ 1) the solid must contain. Default 1.0.
    pub coverage: f64,
    /// Spline degree, 2 (default) or 3.
    pub degree: usize,
    /// Most data knots of one cluster after thinning (other vertices come on top); more
    /// widen its knot spacing beyond R/2. Default [`DEFAULT_MAX_KNOTS`] (400).
    pub max_knots: usize,
}

impl Default for SampleSolidOptions {
    fn default() -> Self {
        SampleSolidOptions {
            domain: Domain::PrincipalAxes,
            reach: None,
            margin: None,
            coverage: 1.0,
            degree: 2,
            max_knots: DEFAULT_MAX_KNOTS,
        }
    }
}

/// Why no sample solid could be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleSolidError {
    #[error("no samples: a sample solid needs at least one point")]
    NoSamples,
    #[error("sample {index} has a coordinate that is not finite")]
    NonFinite { index: usize },
    #[error("reach must be a positive number of prism units up to {MAX_REACH}, not {0}")]
    Reach(f64),
    #[error("margin must be a positive number of prism units up to {MAX_REACH}, not {0}")]
    Margin(f64),
    #[error("coverage must be in (0, 1], not {0}")]
    Coverage(f64),
    #[error("degree must be 2 or 3, not {0}")]
    Degree(usize),
    #[error("max_knots must be at least 1")]
    MaxKnots,
    /// The cause is the source, not repeated in this message.
    #[error("the spline space could not be made")]
    Spline(#[from] DmsError),
    /// The cause is the source, not repeated in this message.
    #[error("the least-squares system could not be solved")]
    Solve(#[from] NotPositiveDefinite),
}

/// What building did: figures and warnings for the user. Sums are over the clusters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    pub samples: usize,
    /// Samples after merging exact duplicates (the fit sees each composition once).
    pub distinct: usize,
    /// Reach R and margin δ used, prism units.
    pub reach: f64,
    pub margin: f64,
    /// Clusters, each with its own domain plane, c and W; and how many of them were
    /// merged because their solids might have met.
    pub clusters: usize,
    pub merged_clusters: usize,
    /// Data knots after thinning, and the other vertices (rim knots, fill, ghost rings).
    pub knots: usize,
    pub ghost_knots: usize,
    /// Largest knot spacing h of a cluster, prism units (thinning radius).
    pub spacing: f64,
    pub triangles: usize,
    pub basis_functions: usize,
    /// Coefficients fitted (the others are fixed far from the samples), for c and for W.
    pub unknowns: usize,
    /// Most rounds of the coverage and reach iteration (fits of W) in a cluster.
    pub rounds: usize,
    /// Samples inside the final solid (duplicates counted), and their fraction.
    pub inside: usize,
    pub fraction_inside: f64,
    /// Pieces kept (connected components of the solid) and dropped (no sample within R).
    pub pieces: usize,
    pub dropped_pieces: usize,
    /// Quadrature nodes farther than R from every sample where W stayed > 0.
    pub positive_beyond_reach: usize,
    /// Non-zeros of the Cholesky factors of the systems for c and W.
    pub factor_nonzeros: [usize; 2],
    /// Human-readable warnings: moved knots, unmet coverage, …
    pub warnings: Vec<String>,
}

/// The exact fields at a domain point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Field {
    pub w: f64,
    pub grad_w: DVec2,
    pub c: f64,
    pub grad_c: DVec2,
}

impl Field {
    /// F(u, s) = W − (s − c)².
    pub fn f(&self, s: f64) -> f64 {
        self.w - (s - self.c).powi(2)
    }

    /// ∇F = (∇W + 2(s − c)∇c, −2(s − c)) in domain coordinates.
    pub fn grad_f(&self, s: f64) -> (DVec2, f64) {
        let r = s - self.c;
        (self.grad_w + 2.0 * r * self.grad_c, -2.0 * r)
    }
}

/// Per support cell: bounds of the fields from the convex-hull property of the basis
/// (N ≥ 0, ΣN ≤ 1), used to skip empty space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CellBound {
    /// W ≤ `w_max` in the cell; the cell is certainly outside when it is ≤ 0.
    pub w_max: f64,
    /// The solid's s-range over the cell lies in [s_min, s_max].
    pub s_min: f64,
    pub s_max: f64,
}

impl CellBound {
    pub fn active(&self) -> bool {
        self.w_max > 0.0
    }
}

/// A closed solid around scattered samples: the union of its clusters' solids, which do not
/// meet (see [`SampleSolid::build`]).
pub struct SampleSolid {
    clusters: Vec<ClusterSolid>,
    /// The distinct samples, and how many input rows each stands for.
    points: Vec<DVec3>,
    multiplicity: Vec<usize>,
    report: BuildReport,
    bounds: OnceLock<Aabb>,
}

impl SampleSolid {
    /// The reach R the solid of `points` is built with: the options' or [`default_reach`]
    /// of the distinct points.
    pub fn reach(points: &[DVec3], opts: &SampleSolidOptions) -> f64 {
        reach_of(&reach::distinct(points).0, opts)
    }

    /// Builds the solid around `points` (prism coordinates).
    ///
    /// Exact duplicates are merged; the reach R comes from the options or the data; the
    /// samples are split into single-linkage clusters at 2R and each gets its own fit
    /// ([`ClusterSolid`]). Each cluster's solid lies in boxes certified by the support cells'
    /// bounds (W ≤ w_max and the s-range there), and two clusters' solids cannot meet where
    /// spheres around those boxes do not overlap. The reach keeps them apart: clusters are
    /// more than 2R apart and each solid stays within about R of its samples; clusters
    /// whose spheres do overlap anyway are merged and fitted together, until none do.
    pub fn build(
        points: &[DVec3],
        opts: &SampleSolidOptions,
    ) -> Result<SampleSolid, SampleSolidError> {
        validate(points, opts)?;
        let (distinct, map) = reach::distinct(points);
        let mut multiplicity = vec![0usize; distinct.len()];
        map.iter().for_each(|&k| multiplicity[k] += 1);
        let reach = reach_of(&distinct, opts);
        let params = fit::FitParams {
            reach,
            margin: opts.margin.unwrap_or(reach / REACH_PER_MARGIN),
            degree: opts.degree,
            max_knots: opts.max_knots,
            coverage: opts.coverage,
        };
        let mut groups = reach::clusters(&distinct, LINK_PER_REACH * reach);
        let mut built: Vec<Option<(ClusterSolid, fit::FitStats)>> = Vec::new();
        let mut merged = 0;
        loop {
            let fresh: Vec<usize> = (0..groups.len())
                .filter(|&c| built.get(c).is_none_or(Option::is_none))
                .collect();
            built.resize_with(groups.len(), || None);
            let results: Vec<_> = fresh
                .par_iter()
                .map(|&c| {
                    let members = groups[c].clone();
                    let cluster: Vec<DVec3> = members.iter().map(|&k| distinct[k]).collect();
                    let frame = DomainFrame::for_cluster(&cluster, opts.domain, reach);
                    fit::fit_cluster(&cluster, members, frame, &params)
                })
                .collect();
            for (c, r) in fresh.into_iter().zip(results) {
                built[c] = Some(r?);
            }
            let solids: Vec<&ClusterSolid> = built
                .iter()
                .map(|b| &b.as_ref().expect("fitted").0)
                .collect();
            let joined = cluster::meeting(&solids);
            if joined.iter().all(|j| j.len() == 1) {
                break;
            }
            let mut next_groups = Vec::new();
            let mut next_built = Vec::new();
            for j in joined {
                if j.len() == 1 {
                    next_groups.push(std::mem::take(&mut groups[j[0]]));
                    next_built.push(built[j[0]].take());
                } else {
                    merged += j.len();
                    let mut members: Vec<usize> =
                        j.iter().flat_map(|&c| groups[c].iter().copied()).collect();
                    members.sort_unstable();
                    next_groups.push(members);
                    next_built.push(None);
                }
            }
            groups = next_groups;
            built = next_built;
        }
        let (clusters, stats): (Vec<ClusterSolid>, Vec<fit::FitStats>) =
            built.into_iter().map(|b| b.expect("fitted")).unzip();
        let inside: usize = clusters
            .iter()
            .zip(&stats)
            .map(|(c, _)| {
                c.members
                    .iter()
                    .filter(|&&k| c.contains(distinct[k]))
                    .map(|&k| multiplicity[k])
                    .sum::<usize>()
            })
            .sum();
        let mut report = BuildReport {
            samples: points.len(),
            distinct: distinct.len(),
            reach,
            margin: params.margin,
            clusters: clusters.len(),
            merged_clusters: merged,
            inside,
            fraction_inside: inside as f64 / points.len() as f64,
            ..Default::default()
        };
        for s in &stats {
            report.knots += s.knots;
            report.ghost_knots += s.ghost_knots;
            report.spacing = report.spacing.max(s.spacing);
            report.triangles += s.triangles;
            report.basis_functions += s.basis_functions;
            report.unknowns += s.unknowns;
            report.rounds = report.rounds.max(s.rounds);
            report.pieces += s.pieces;
            report.dropped_pieces += s.dropped_pieces;
            report.positive_beyond_reach += s.positive_beyond_reach;
            report.factor_nonzeros[0] += s.factor_nonzeros[0];
            report.factor_nonzeros[1] += s.factor_nonzeros[1];
            report.warnings.extend(s.warnings.iter().cloned());
        }
        Ok(SampleSolid {
            clusters,
            points: distinct,
            multiplicity,
            report,
            bounds: OnceLock::new(),
        })
    }

    pub fn report(&self) -> &BuildReport {
        &self.report
    }

    /// The clusters' solids, whose union this solid is.
    pub fn clusters(&self) -> &[ClusterSolid] {
        &self.clusters
    }

    /// The distinct samples (exact duplicates merged), in order of first appearance.
    pub fn distinct_points(&self) -> &[DVec3] {
        &self.points
    }

    /// How many input samples each distinct point stands for.
    pub fn multiplicity(&self) -> &[usize] {
        &self.multiplicity
    }

    /// F(p) = the largest of the clusters' W̃(u) − (s − c(u))² at a prism point (positive
    /// inside).
    pub fn implicit(&self, p: DVec3) -> f64 {
        self.clusters
            .iter()
            .map(|c| c.implicit(p))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

impl Surface for SampleSolid {
    /// Every cluster's mesh, side by side, in cluster order.
    fn tessellate(&self, max_error: f64) -> Tessellation {
        let parts: Vec<Tessellation> = self
            .clusters
            .par_iter()
            .map(|c| mesh::tessellate(c, max_error))
            .collect();
        let mut mesh = TriangleMesh::default();
        let mut chordal_error: f64 = 0.0;
        for t in parts {
            let base = mesh.positions.len() as u32;
            mesh.positions.extend(t.mesh.positions);
            mesh.normals.extend(t.mesh.normals);
            mesh.triangles
                .extend(t.mesh.triangles.iter().map(|tri| tri.map(|v| v + base)));
            chordal_error = chordal_error.max(t.chordal_error);
        }
        Tessellation {
            mesh,
            chordal_error,
        }
    }

    fn contains(&self, p: DVec3) -> bool {
        self.clusters.iter().any(|c| c.contains(p))
    }

    fn bounds(&self) -> Aabb {
        *self
            .bounds
            .get_or_init(|| self.tessellate(BOUNDS_ERROR).grown_bounds())
    }

    fn bounds_need_tessellation(&self) -> bool {
        true
    }

    fn crossings(&self, origin: DVec3, direction: DVec3) -> Vec<(f64, bool)> {
        rays::union(
            self.clusters
                .iter()
                .map(|c| rays::crossings(c, origin, direction))
                .collect(),
        )
    }
}

/// A reach R the builder accepts: positive, at most [`MAX_REACH`] prism units (the command
/// line checks `--reach` with this before any file is read).
pub fn check_reach(r: f64) -> Result<f64, SampleSolidError> {
    if r > 0.0 && r <= MAX_REACH {
        Ok(r)
    } else {
        Err(SampleSolidError::Reach(r))
    }
}

/// A margin δ the builder accepts: positive, at most [`MAX_REACH`] prism units (a margin
/// beyond the largest reach is no envelope either).
pub fn check_margin(m: f64) -> Result<f64, SampleSolidError> {
    if m > 0.0 && m <= MAX_REACH {
        Ok(m)
    } else {
        Err(SampleSolidError::Margin(m))
    }
}

/// A coverage the builder accepts: a fraction in (0, 1].
pub fn check_coverage(f: f64) -> Result<f64, SampleSolidError> {
    if f > 0.0 && f <= 1.0 {
        Ok(f)
    } else {
        Err(SampleSolidError::Coverage(f))
    }
}

fn validate(points: &[DVec3], opts: &SampleSolidOptions) -> Result<(), SampleSolidError> {
    if points.is_empty() {
        return Err(SampleSolidError::NoSamples);
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(SampleSolidError::NonFinite { index });
    }
    opts.reach.map(check_reach).transpose()?;
    opts.margin.map(check_margin).transpose()?;
    check_coverage(opts.coverage)?;
    if !(2..=3).contains(&opts.degree) {
        return Err(SampleSolidError::Degree(opts.degree));
    }
    if opts.max_knots == 0 {
        return Err(SampleSolidError::MaxKnots);
    }
    Ok(())
}

/// The reach R of a solid of the `distinct` points: the options', else [`default_reach`].
fn reach_of(distinct: &[DVec3], opts: &SampleSolidOptions) -> f64 {
    opts.reach.unwrap_or_else(|| default_reach(distinct))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapped_error_is_the_source_and_not_repeated() {
        let inner = NotPositiveDefinite {
            unknown: 3,
            pivot: -1.0,
        };
        let chain = format!(
            "{:#}",
            anyhow::Error::from(SampleSolidError::from(inner.clone()))
        );
        assert_eq!(
            chain,
            format!("the least-squares system could not be solved: {inner}")
        );
    }
}
