//! `XR_KHR_visibility_mask`: the hidden-area mesh of each eye (the pixels the lenses never
//! show) as an [`eyelet_scene::HiddenArea`], read at the start of the session and again when
//! the runtime sends `XrEventDataVisibilityMaskChangedKHR`.
//!
//! The spec gives the mesh "in the view's coordinate space", on the plane z = −1: each
//! vertex is `(x, y)` with x the tangent of the angle to the right and y the tangent of the
//! angle up, which is exactly what [`HiddenMesh`] holds.

use eyelet_scene::{HiddenArea, HiddenMesh};
use glam::Vec2;
use openxr as xr;

use super::instance::VIEW_TYPE;
use super::loader::xr_err;
use crate::XrError;

/// The hidden triangles of one eye as a [`HiddenMesh`]; a mesh the runtime gets wrong (an
/// index past the vertices, a count not a multiple of 3, a non-finite vertex) is refused.
pub fn hidden_mesh(vertices: &[xr::Vector2f], indices: &[u32]) -> Result<HiddenMesh, XrError> {
    let v = vertices.iter().map(|p| Vec2::new(p.x, p.y)).collect();
    HiddenMesh::new(v, indices.to_vec()).map_err(|e| {
        XrError::OpenXrUnsupported(format!("the runtime's hidden-area mesh is unusable: {e}"))
    })
}

/// Both eyes' hidden-area meshes of `session`.
pub fn read(session: &xr::Session<xr::Vulkan>) -> Result<HiddenArea, XrError> {
    let mut eyes: [HiddenMesh; 2] = Default::default();
    for (i, eye) in eyes.iter_mut().enumerate() {
        let mask = session
            .get_visibility_mask_khr(
                VIEW_TYPE,
                i as u32,
                xr::VisibilityMaskTypeKHR::HIDDEN_TRIANGLE_MESH,
            )
            .map_err(xr_err("xrGetVisibilityMaskKHR"))?;
        *eye = hidden_mesh(&mask.vertices, &mask.indices)?;
    }
    tracing::debug!(
        "hidden area: {} + {} triangles",
        eyes[0].triangle_count(),
        eyes[1].triangle_count()
    );
    Ok(HiddenArea { eyes })
}

/// Whether a visibility-mask change event concerns the engine's views (the stereo
/// configuration; every eye is re-read).
#[must_use]
pub fn concerns_us(event: &xr::VisibilityMaskChangedKHR<'_>) -> bool {
    event.view_configuration_type() == VIEW_TYPE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runtime_meshes_become_hidden_meshes_or_a_clear_error() {
        let v = |x, y| xr::Vector2f { x, y };
        let verts = [v(-1.0, -1.0), v(-0.6, -1.0), v(-1.0, -0.6)];
        let mesh = hidden_mesh(&verts, &[0, 1, 2]).unwrap();
        assert_eq!(mesh.triangle_count(), 1);
        assert_eq!(mesh.vertices()[1], Vec2::new(-0.6, -1.0));
        let err = hidden_mesh(&verts, &[0, 1, 3]).unwrap_err().to_string();
        assert!(err.contains("hidden-area mesh is unusable"), "{err}");
        assert!(hidden_mesh(&verts, &[0, 1]).is_err());
    }
}
