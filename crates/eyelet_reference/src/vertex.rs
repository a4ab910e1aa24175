//! The vertex stage: each mesh vertex placed in the world (shared by both eyes) and then in
//! each eye's clip space, all in f64.
//!
//! `world = world_from_local · position`, `clip = clip_from_world · world`; the normal is
//! `normal_from_local · normal` (the inverse-transpose, so non-uniform and negative scale
//! keep it perpendicular), left unnormalized as the GPU's vertex shader leaves it. A tangent
//! is a direction along the surface, so it takes the linear part itself; its handedness is
//! negated under a mirroring placement (the cross product `N × T` of transformed vectors
//! flips with the determinant, and the bitangent must not).

use eyelet_scene::{DrawItem, Mesh};
use glam::{DMat4, DVec2, DVec4};

use crate::interpolate::Varyings;

/// Every vertex of `mesh` as `item` places it in the world. Vertices without UVs get
/// `(0, 0)`, without colours white, without tangents zero, so the fragment stage need not branch on them.
#[must_use]
pub fn world_vertices(item: &DrawItem, mesh: &Mesh) -> Vec<Varyings> {
    let uvs = mesh.uvs();
    let colors = mesh.colors();
    let tangents = mesh.tangents();
    let linear = item.world_from_local.matrix3;
    let handedness = if item.features.mirrored { -1.0 } else { 1.0 };
    mesh.positions()
        .iter()
        .zip(mesh.normals())
        .enumerate()
        .map(|(i, (p, n))| Varyings {
            position: item.world_from_local.transform_point3(p.as_dvec3()),
            normal: item.normal_from_local * n.as_dvec3(),
            uv: uvs
                .and_then(|uv| uv.get(i))
                .map_or(DVec2::ZERO, |uv| uv.as_dvec2()),
            color: colors
                .and_then(|c| c.get(i))
                .map_or(DVec4::ONE, |c| c.as_dvec4()),
            tangent: tangents.and_then(|t| t.get(i)).map_or(DVec4::ZERO, |t| {
                (linear * t.truncate().as_dvec3()).extend(t.w as f64 * handedness)
            }),
        })
        .collect()
}

/// The clip-space positions of `world` vertices seen through `clip_from_world`.
#[must_use]
pub fn clip_positions(world: &[Varyings], clip_from_world: &DMat4) -> Vec<DVec4> {
    world
        .iter()
        .map(|v| *clip_from_world * v.position.extend(1.0))
        .collect()
}
