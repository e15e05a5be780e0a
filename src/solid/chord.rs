//! The mean chord of a closed solid: by Cauchy's formula, the mean length of the segments that
//! lines of isotropic uniform random direction and position cut from a body of volume V and
//! surface area S is L̄ = 4V/S (for a non-convex body each segment counts on its own). Its
//! mean over the pixels of any one view is the solid's volume over its projected area, whose
//! mean over directions is the same 4V/S: the typical length a view ray runs inside the solid.

use super::TriangleMesh;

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
}
