//! The mean chord of a closed solid: by Cauchy's formula, the mean length of the segments that
//! lines of isotropic uniform random direction and position cut from a body of volume V and
//! surface area S is L̄ = 4V/S (for a non-convex body each segment counts on its own). Its
//! mean over the pixels of any one view is the solid's volume over its projected area, whose
//! mean over directions is the same 4V/S: the typical length a view ray runs inside the solid.

use rayon::prelude::*;

use super::clip::clip_to_prism;
use super::TriangleMesh;

/// One connected piece of a closed mesh and the mean chord of its part inside the prism.
#[derive(Debug, Clone)]
pub struct Piece {
    pub mesh: TriangleMesh,
    /// L̄ of the piece clipped to the prism ([`clip_to_prism`], the cut capped); `None` when
    /// nothing of it (of positive volume) lies inside.
    pub mean_chord: Option<f64>,
    /// L̄ of the whole piece, for scenes drawn unclipped (`--no-clip`).
    pub whole_mean_chord: Option<f64>,
}

impl Piece {
    /// The mean chord of what is drawn: of the part inside the prism where `clipped`, else
    /// of the whole piece (`--no-clip`), as [`crate::scene::SceneSolid::mean_chord`] for a
    /// whole solid.
    pub fn drawn_mean_chord(&self, clipped: bool) -> Option<f64> {
        if clipped {
            self.mean_chord
        } else {
            self.whole_mean_chord
        }
    }
}

/// The connected pieces of a closed, outward mesh ([`TriangleMesh::components`], in order of
/// their first triangle), each with the mean chord of its part inside the prism and of the
/// whole of it.
pub fn pieces(mesh: &TriangleMesh) -> Vec<Piece> {
    mesh.components()
        .into_par_iter()
        .map(|mesh| {
            let (clipped, whole) = (mean_chord(&clip_to_prism(&mesh)), mean_chord(&mesh));
            Piece {
                mesh,
                mean_chord: clipped,
                whole_mean_chord: whole,
            }
        })
        .collect()
}

/// L̄ = 4V/S of a closed, outward mesh (prism units); `None` for a mesh that encloses
/// nothing (no area, or a volume that is not positive).
pub fn mean_chord(mesh: &TriangleMesh) -> Option<f64> {
    let (v, s) = (mesh.volume(), mesh.area());
    let l = 4.0 * v / s;
    (l.is_finite() && l > 0.0).then_some(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::shapes::icosphere;
    use glam::DVec3;

    #[test]
    fn a_sphere_and_a_cube_have_their_known_mean_chords() {
        // Sphere of radius r: 4·(4/3 π r³)/(4 π r²) = 4r/3 (the mesh a little less).
        let r = 0.2;
        let l = mean_chord(&icosphere(5, DVec3::splat(0.5), r)).unwrap();
        assert!((l / (4.0 * r / 3.0) - 1.0).abs() < 2e-3, "{l}");
        // Unit cube: 4·1/6 = 2/3.
        let l = mean_chord(&crate::solid::shapes::cuboid(DVec3::ZERO, DVec3::ONE)).unwrap();
        assert!((l - 2.0 / 3.0).abs() < 1e-12, "{l}");
        assert_eq!(mean_chord(&TriangleMesh::default()), None);
    }

    #[test]
    fn pieces_have_the_chords_of_their_parts_inside_the_prism() {
        // A large sphere inside, a small one inside, and one halved by the face y = 0.
        let (big, small, cut) = (0.2, 0.03, 0.05);
        let mut mesh = icosphere(5, DVec3::new(0.5, 0.4, 0.5), big);
        mesh.append(&icosphere(4, DVec3::new(0.2, 0.1, 0.9), small));
        mesh.append(&icosphere(4, DVec3::new(0.5, 0.0, 0.1), cut));
        let pieces = pieces(&mesh);
        assert_eq!(pieces.len(), 3);
        let chord = |k: usize| pieces[k].mean_chord.unwrap();
        assert!((chord(0) / (4.0 * big / 3.0) - 1.0).abs() < 2e-3);
        assert!((chord(1) / (4.0 * small / 3.0) - 1.0).abs() < 5e-3);
        // A half ball: 4·(2/3 π r³)/(2 π r² + π r²) = 8r/9.
        assert!(
            (chord(2) / (8.0 * cut / 9.0) - 1.0).abs() < 5e-3,
            "{}",
            chord(2)
        );
        let triangles: usize = pieces.iter().map(|p| p.mesh.triangles.len()).sum();
        assert_eq!(triangles, mesh.triangles.len());
    }
}
