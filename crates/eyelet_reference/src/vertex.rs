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
use eyelet_shading::lighting::f64::{self as l64, VertexLight};
use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::interpolate::Varyings;
use crate::shade::Shader;

/// Every vertex of `mesh` as `item` places it in the world. Vertices without UVs get
/// `(0, 0)`, without colours white, without tangents zero, so the fragment stage need not branch on them.
#[must_use]
pub fn world_vertices(item: &DrawItem, mesh: &Mesh) -> Vec<Varyings> {
    let uvs = mesh.uvs();
    let colors = mesh.colors();
    let tangents = mesh.tangents();
    let linear = item.world_from_local.matrix3;
    let normal_from_local = item.normal_from_local();
    let handedness = if item.features.mirrored { -1.0 } else { 1.0 };
    mesh.positions()
        .iter()
        .zip(mesh.normals())
        .enumerate()
        .map(|(i, (p, n))| Varyings {
            position: item.world_from_local.transform_point3(p.as_dvec3()),
            normal: normal_from_local * n.as_dvec3(),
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

/// Per-vertex (Gouraud) lighting: each vertex of `world` lit by `shader`'s lights as seen
/// from `eye`, on its front (the normal as it is) and its back (negated, for the back of a
/// double-sided face), with the material's own colours; the fragment stage multiplies in the
/// texture and vertex colour ([`eyelet_shading::LightingRate::PerVertex`]).
#[must_use]
pub fn vertex_lights(world: &[Varyings], shader: &Shader, eye: DVec3) -> Vec<[VertexLight; 2]> {
    let surface = shader.material.surface(DVec3::ONE);
    world
        .iter()
        .map(|v| {
            let view = eye - v.position;
            let light = |n: DVec3| {
                l64::vertex_light(
                    shader.model,
                    &surface,
                    n,
                    view,
                    v.position,
                    shader.ambient,
                    &shader.lights,
                )
            };
            [light(v.normal), light(-v.normal)]
        })
        .collect()
}
