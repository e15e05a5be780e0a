//! What `describe` reports of each solid (DESIGN.md §4): its volume, surface area and mean
//! chord inside the prism, its pieces, and for a sample solid how well it hugs its samples.
//!
//! Area, and the volume of patterns and meshes, come from the solid's mesh clipped to the
//! scene's clip region (the prism) and capped ([`crate::solid::clip`]), at two tessellation
//! levels: the figures are the finer level's, and each error is the change from the coarser
//! level (chordal errors [`DESCRIBE_MAX_ERROR`] or just under it, and twice that). A mesh
//! inside its surface by the chordal error e misses a volume about proportional to e, so
//! halving e halves the miss: the change between the levels is the finer level's own error.
//! A sample solid's volume, far share, clipped share, pieces and samples per piece come from
//! the solid itself ([`SampleSolid::figures`]: fibre quadrature, its error from two lattices).
//! The mean chord 4V/S is Cauchy's mean length of the chords of random lines through the
//! solid; its error adds the relative errors of V and S.

use std::sync::Arc;

use serde::Serialize;

use crate::scene::Scene;
use crate::solid::clip::{clip_mesh, ConvexPolyhedron};
use crate::solid::samples::SampleSolid;
use crate::solid::{Level, SolidKind, TriangleMesh};

/// Chordal error (prism units) the finer of the two tessellations must meet.
pub const DESCRIBE_MAX_ERROR: f64 = 1e-3;

/// One solid's figures, as `describe --json` prints them (volumes in prism units³, areas in
/// prism units², lengths in prism units, shares as fractions). Keys that only a sample solid
/// has are `None` (null) for the others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolidDescription {
    pub name: String,
    /// `pattern`, `samples` or `mesh`.
    pub kind: &'static str,
    /// Volume inside the clip region (the whole solid with `--no-clip`), and its error.
    pub volume: f64,
    pub volume_error: f64,
    /// Area of the clipped solid's surface (the cut faces included), and its error.
    pub area: f64,
    pub area_error: f64,
    /// 4·volume/area, and its error.
    pub mean_chord: f64,
    pub mean_chord_error: f64,
    /// Measured chordal error of the finer tessellation (the area's, and for patterns and
    /// meshes the volume's).
    pub chordal_error: f64,
    /// Pieces (connected components): of the clipped mesh for patterns and meshes, the
    /// pieces kept for a sample solid.
    pub components: usize,
    /// Per piece, the set's samples inside it (duplicates counted).
    pub samples_per_component: Option<Vec<usize>>,
    /// Pieces left out of the sample solid for holding no sample within the reach.
    pub dropped_pieces: Option<usize>,
    /// How far the sample solid may reach from its samples.
    pub reach: Option<f64>,
    /// Share of the volume farther than the reach from every sample, and its error.
    pub far_share: Option<f64>,
    pub far_share_error: Option<f64>,
    /// Share of the whole solid's volume outside the prism, and its error (computed even with
    /// `--no-clip`).
    pub clipped_share: f64,
    pub clipped_share_error: f64,
    /// Share of the set's samples inside its own solid.
    pub inside: Option<f64>,
}

/// The figures of every solid of `scene`, in scene order; `sample_solids` are the scene's
/// sample solids with their indices in `scene.solids` (the figures of a sample solid not
/// among them come from its mesh alone, its sample-only keys `None`).
pub fn describe(
    scene: &Scene,
    sample_solids: &[(usize, Arc<SampleSolid>)],
) -> Vec<SolidDescription> {
    // What the scene clips to when it clips (the prism, faces held with a margin).
    let prism = ConvexPolyhedron::clip_region();
    let fine = Level::for_error(DESCRIBE_MAX_ERROR);
    let coarse = Level::new(fine.index().saturating_sub(1));
    scene
        .solids
        .iter()
        .enumerate()
        .map(|(k, solid)| {
            let [(f, tess), (c, _)] = [fine, coarse].map(|level| {
                let t = solid.levels.get(level);
                let figures = MeshFigures::of(&t.mesh, scene.clip.as_ref(), &prism);
                (figures, t)
            });
            let error = |x: fn(&MeshFigures) -> f64| (x(&f) - x(&c)).abs();
            let mut d = SolidDescription {
                name: solid.name.clone(),
                kind: solid.kind.as_str(),
                volume: f.volume,
                volume_error: error(|m| m.volume),
                area: f.area,
                area_error: error(|m| m.area),
                mean_chord: 0.0,
                mean_chord_error: 0.0,
                chordal_error: tess.chordal_error,
                components: f.components,
                samples_per_component: None,
                dropped_pieces: None,
                reach: None,
                far_share: None,
                far_share_error: None,
                clipped_share: f.clipped_share,
                clipped_share_error: error(|m| m.clipped_share),
                inside: None,
            };
            let sample_solid = sample_solids.iter().find(|(i, _)| *i == k);
            if let (SolidKind::Samples, Some((_, s))) = (solid.kind, sample_solid) {
                let g = s.figures(Some(&prism));
                let (volume, far) = match scene.clip {
                    Some(_) => (g.clipped_volume, g.clipped_far_share),
                    None => (g.volume, g.far_share),
                };
                d.volume = volume.value;
                d.volume_error = volume.error;
                d.components = g.components;
                d.samples_per_component = Some(g.samples_per_component);
                d.dropped_pieces = Some(g.dropped_pieces);
                d.reach = Some(g.reach);
                d.far_share = Some(far.value);
                d.far_share_error = Some(far.error);
                d.clipped_share = g.clipped_share.value;
                d.clipped_share_error = g.clipped_share.error;
                d.inside = Some(g.inside);
            }
            (d.mean_chord, d.mean_chord_error) =
                mean_chord(d.volume, d.volume_error, d.area, d.area_error);
            d
        })
        .collect()
}

/// Cauchy's mean chord 4V/S and its error from those of V and S (relative errors added); 0
/// for a solid without area.
fn mean_chord(volume: f64, volume_error: f64, area: f64, area_error: f64) -> (f64, f64) {
    if area > 0.0 && volume > 0.0 {
        let chord = 4.0 * volume / area;
        (chord, chord * (volume_error / volume + area_error / area))
    } else {
        (0.0, 0.0)
    }
}

/// Figures of one tessellation of a solid.
struct MeshFigures {
    volume: f64,
    area: f64,
    /// Share of the whole mesh's volume outside the prism.
    clipped_share: f64,
    /// The clipped mesh's connected pieces.
    components: usize,
}

impl MeshFigures {
    /// The figures of `mesh` clipped to `region` (whole where there is none); its clipped
    /// share against `prism`.
    fn of(
        mesh: &TriangleMesh,
        region: Option<&ConvexPolyhedron>,
        prism: &ConvexPolyhedron,
    ) -> Self {
        let in_prism = clip_mesh(mesh, prism);
        let whole = mesh.volume();
        let clipped_share = if whole > 0.0 {
            ((whole - in_prism.volume()) / whole).max(0.0)
        } else {
            0.0
        };
        let kept = match region {
            Some(r) if r == prism => in_prism,
            Some(r) => clip_mesh(mesh, r),
            None => mesh.clone(),
        };
        MeshFigures {
            volume: kept.volume(),
            area: kept.area(),
            clipped_share,
            components: kept.components().len(),
        }
    }
}
