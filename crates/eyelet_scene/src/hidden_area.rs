//! The parts of each eye's view the headset's lenses never show (OpenXR's
//! `XR_KHR_visibility_mask` hidden mesh). Both renderers cover them with depth at the near
//! plane before the scene, so those pixels are never shaded and stay at the clear colour.

use bevy_ecs::resource::Resource;
use eyelet_shading::Fov;
use glam::Vec2;

/// One eye's hidden triangles, in the view's tangent plane: a vertex `(x, y)` is the
/// direction `(x, y, −1)` in view space (x = tan of the angle to the right, y = tan up), as
/// OpenXR gives visibility-mask vertices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HiddenMesh {
    vertices: Vec<Vec2>,
    indices: Vec<u32>,
}

/// Why a hidden-area mesh was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HiddenAreaError {
    /// A vertex coordinate is NaN or infinite.
    #[error("hidden-area vertex {0} is not finite")]
    NonFiniteVertex(usize),
    /// The index count is not a multiple of 3.
    #[error("hidden-area index count {0} is not a multiple of 3")]
    Incomplete(usize),
    /// An index points past the vertices.
    #[error("hidden-area index {index} at position {at} is past the {vertices} vertices")]
    IndexOutOfRange {
        /// Where in the index list.
        at: usize,
        /// The index.
        index: u32,
        /// How many vertices there are.
        vertices: usize,
    },
}

impl HiddenMesh {
    /// A triangle list over `vertices`. Refused when a vertex is not finite, the index count
    /// is not a multiple of 3, or an index is out of range.
    ///
    /// ```
    /// use eyelet_scene::HiddenMesh;
    /// use glam::Vec2;
    /// let corner = HiddenMesh::new(vec![Vec2::new(-2.0, 2.0), Vec2::new(-1.0, 2.0), Vec2::new(-2.0, 1.0)], vec![0, 1, 2])?;
    /// assert_eq!(corner.triangle_count(), 1);
    /// # Ok::<(), eyelet_scene::HiddenAreaError>(())
    /// ```
    pub fn new(vertices: Vec<Vec2>, indices: Vec<u32>) -> Result<Self, HiddenAreaError> {
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(HiddenAreaError::NonFiniteVertex(i));
        }
        if !indices.len().is_multiple_of(3) {
            return Err(HiddenAreaError::Incomplete(indices.len()));
        }
        if let Some((at, &index)) = indices
            .iter()
            .enumerate()
            .find(|(_, i)| **i as usize >= vertices.len())
        {
            return Err(HiddenAreaError::IndexOutOfRange {
                at,
                index,
                vertices: vertices.len(),
            });
        }
        Ok(Self { vertices, indices })
    }

    /// The vertices, tangent plane.
    #[must_use]
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// The triangle list's indices.
    #[must_use]
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// How many triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The triangles as a flat list of normalized-device-coordinate corners for an eye
    /// with field of view `fov`: the projection's x and y of each direction (the same
    /// mapping as [`eyelet_shading::projection::reverse_z_infinite`]), three per triangle.
    #[must_use]
    pub fn ndc_triangles(&self, fov: &Fov) -> Vec<Vec2> {
        let mut out = Vec::new();
        self.ndc_triangles_into(fov, &mut out);
        out
    }

    /// [`ndc_triangles`](Self::ndc_triangles) into `out` (cleared first), reusing its
    /// allocation: gather calls this every frame.
    pub fn ndc_triangles_into(&self, fov: &Fov, out: &mut Vec<Vec2>) {
        let (l, r) = (fov.angle_left.tan(), fov.angle_right.tan());
        let (d, u) = (fov.angle_down.tan(), fov.angle_up.tan());
        out.clear();
        out.extend(self.indices.iter().map(|&i| {
            let v = self.vertices[i as usize].as_dvec2();
            glam::DVec2::new(
                (2.0 * v.x - (r + l)) / (r - l),
                (2.0 * v.y - (u + d)) / (u - d),
            )
            .as_vec2()
        }));
    }
}

/// The hidden area of both eyes, written by the headset when it starts and whenever the
/// runtime changes it; empty (the default) when the headset has none.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct HiddenArea {
    /// Left and right eye.
    pub eyes: [HiddenMesh; 2],
}

impl HiddenArea {
    /// Whether neither eye hides anything.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.eyes.iter().all(|m| m.indices.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ndc_of_the_fov_edges_are_plus_minus_one_for_asymmetric_angles() {
        let fov = Fov {
            angle_left: -0.9,
            angle_right: 0.5,
            angle_up: 0.7,
            angle_down: -0.4,
        };
        let v = vec![
            Vec2::new(fov.angle_left.tan() as f32, fov.angle_down.tan() as f32),
            Vec2::new(fov.angle_right.tan() as f32, fov.angle_up.tan() as f32),
            Vec2::ZERO,
        ];
        let ndc = HiddenMesh::new(v, vec![0, 1, 2])
            .unwrap()
            .ndc_triangles(&fov);
        assert!(
            (ndc[0] - Vec2::new(-1.0, -1.0)).abs().max_element() < 1e-6,
            "{ndc:?}"
        );
        assert!(
            (ndc[1] - Vec2::new(1.0, 1.0)).abs().max_element() < 1e-6,
            "{ndc:?}"
        );
        let p = eyelet_shading::projection::reverse_z_infinite(&fov, 0.1)
            * glam::DVec4::new(0.0, 0.0, -1.0, 1.0);
        assert!(
            (ndc[2].as_dvec2() - p.truncate().truncate() / p.w)
                .abs()
                .max_element()
                < 1e-6
        );
    }

    #[test]
    fn bad_meshes_are_refused_naming_the_fault() {
        let v = || vec![Vec2::ZERO; 3];
        assert_eq!(
            HiddenMesh::new(vec![Vec2::NAN], vec![]),
            Err(HiddenAreaError::NonFiniteVertex(0))
        );
        assert_eq!(
            HiddenMesh::new(v(), vec![0, 1]),
            Err(HiddenAreaError::Incomplete(2))
        );
        assert!(matches!(
            HiddenMesh::new(v(), vec![0, 1, 3]),
            Err(HiddenAreaError::IndexOutOfRange {
                at: 2,
                index: 3,
                ..
            })
        ));
    }
}
