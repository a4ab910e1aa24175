//! Which meshes can hide others: those whose triangles exactly fill their own bounding box's
//! surface (a box) or its one face (a flat rectangle, e.g. a wall or a floor).
//!
//! Occlusion culling (see [`occlusion`](crate::occlusion)) must never hide anything visible,
//! so an occluder's coverage has to be known exactly. For these two shapes it is: the box or
//! the rectangle itself, whatever the triangulation. Every other mesh is drawn but never
//! occludes.

use glam::{DVec3, Vec3};

use crate::Aabb;

/// How a mesh fills its local bounding box, when it does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OccluderShape {
    /// A closed box: the six faces of its bounds, every triangle facing outwards.
    Box,
    /// A flat rectangle (its bounds have zero size along `axis`) whose triangles all face
    /// `+axis` (`positive`) or all face `−axis`.
    Rectangle {
        /// The axis the rectangle is flat along (0, 1 or 2).
        axis: usize,
        /// Whether its front faces `+axis`.
        positive: bool,
    },
}

/// Relative tolerance of the face-plane and area checks.
const TOLERANCE: f64 = 1e-4;

/// The shape of the mesh `positions`/`indices` with bounds `aabb`, if it is a box or a
/// rectangle exactly filled by its triangles.
///
/// Every triangle must lie in one face plane of the bounds and face out of the box; each
/// face's triangle areas must add up to the face's area. (Triangles that overlap and leave a
/// hole of the same area elsewhere would pass; no mesh builder makes such a thing.)
///
/// ```
/// use eyelet_scene::{Mesh, OccluderShape};
/// assert_eq!(Mesh::cube(1.0).occluder(), Some(OccluderShape::Box));
/// assert_eq!(Mesh::uv_sphere(1.0, 8, 4).occluder(), None);
/// ```
#[must_use]
pub fn occluder_shape(positions: &[Vec3], indices: &[u32], aabb: &Aabb) -> Option<OccluderShape> {
    if indices.is_empty() {
        return None;
    }
    let (min, max) = (aabb.min.as_dvec3(), aabb.max.as_dvec3());
    let size = max - min;
    let scale = size.max_element();
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return None;
    }
    let flat: Vec<usize> = (0..3).filter(|&a| size[a] <= TOLERANCE * scale).collect();
    // Area per face: index 2·axis for the min face, 2·axis + 1 for the max face.
    let mut area = [0.0f64; 6];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k] as usize].as_dvec3());
        let cross = (b - a).cross(c - a);
        let face = face_of(a, b, c, min, max, scale)?;
        let axis = face / 2;
        let outward = if face % 2 == 1 { 1.0 } else { -1.0 };
        if flat.is_empty() && cross[axis] * outward <= 0.0 {
            return None;
        }
        area[face] += cross.length() * 0.5;
    }
    let face_area = |axis: usize| size[(axis + 1) % 3] * size[(axis + 2) % 3];
    let close = |got: f64, want: f64| (got - want).abs() <= TOLERANCE * want;
    match flat.as_slice() {
        [] => (0..6)
            .all(|f| close(area[f], face_area(f / 2)))
            .then_some(OccluderShape::Box),
        &[axis] => {
            // Both "faces" of a flat box are the same plane: every triangle was filed under
            // the min one. All must face the same way, and together fill the rectangle.
            let total = area[2 * axis] + area[2 * axis + 1];
            let facing: Vec<f64> = indices
                .chunks_exact(3)
                .map(|tri| {
                    let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k] as usize].as_dvec3());
                    (b - a).cross(c - a)[axis]
                })
                .collect();
            let positive = facing.iter().all(|&f| f > 0.0);
            let negative = facing.iter().all(|&f| f < 0.0);
            ((positive || negative) && close(total, face_area(axis)))
                .then_some(OccluderShape::Rectangle { axis, positive })
        }
        _ => None,
    }
}

/// The face of the bounds all three corners lie on (2·axis, or 2·axis + 1 for the max side).
fn face_of(a: DVec3, b: DVec3, c: DVec3, min: DVec3, max: DVec3, scale: f64) -> Option<usize> {
    let eps = TOLERANCE * scale;
    (0..3).find_map(|axis| {
        let on = |v: f64| [a, b, c].iter().all(|p| (p[axis] - v).abs() <= eps);
        if on(min[axis]) {
            Some(2 * axis)
        } else if on(max[axis]) {
            Some(2 * axis + 1)
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    fn shape(positions: &[Vec3], indices: &[u32]) -> Option<OccluderShape> {
        occluder_shape(positions, indices, &Aabb::from_points(positions))
    }

    #[test]
    fn cube_is_a_box_occluder() {
        assert_eq!(Mesh::cube(0.3).occluder(), Some(OccluderShape::Box));
    }

    #[test]
    fn plane_is_a_rectangle_facing_up() {
        assert_eq!(
            Mesh::plane(4.0).occluder(),
            Some(OccluderShape::Rectangle {
                axis: 1,
                positive: true
            })
        );
    }

    #[test]
    fn quad_is_a_rectangle_facing_plus_z() {
        assert_eq!(
            Mesh::quad(2.0, 1.0).occluder(),
            Some(OccluderShape::Rectangle {
                axis: 2,
                positive: true
            })
        );
    }

    #[test]
    fn sphere_is_not_an_occluder() {
        assert_eq!(Mesh::uv_sphere(1.0, 16, 8).occluder(), None);
    }

    #[test]
    fn cube_missing_a_face_is_not_an_occluder() {
        let cube = Mesh::cube(1.0);
        let indices = &cube.indices()[..cube.indices().len() - 6];
        assert_eq!(shape(cube.positions(), indices), None);
    }

    #[test]
    fn cube_with_an_inward_face_is_not_an_occluder() {
        let cube = Mesh::cube(1.0);
        let mut indices = cube.indices().to_vec();
        indices[..3].reverse();
        assert_eq!(shape(cube.positions(), &indices), None);
    }

    #[test]
    fn half_covered_rectangle_is_not_an_occluder() {
        // One triangle of a unit square: half its area.
        let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        assert_eq!(shape(&p, &[0, 1, 2]), None);
    }

    #[test]
    fn rectangle_with_mixed_facing_is_not_an_occluder() {
        let p = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        assert_eq!(shape(&p, &[0, 1, 2, 0, 3, 2]), None);
        assert!(shape(&p, &[0, 1, 2, 0, 2, 3]).is_some());
    }

    #[test]
    fn triangle_off_the_faces_is_not_an_occluder() {
        let cube = Mesh::cube(1.0);
        let mut positions = cube.positions().to_vec();
        positions.push(Vec3::ZERO);
        let mut indices = cube.indices().to_vec();
        indices.extend([0, 1, positions.len() as u32 - 1]);
        assert_eq!(shape(&positions, &indices), None);
    }

    #[test]
    fn empty_and_degenerate_meshes_are_not_occluders() {
        assert_eq!(shape(&[], &[]), None);
        assert_eq!(shape(&[Vec3::ONE; 3], &[0, 1, 2]), None);
    }
}
