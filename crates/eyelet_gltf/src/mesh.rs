//! Mesh primitives into [`eyelet_scene::Mesh`]es: triangle lists, strips and fans (converted
//! to lists, keeping the winding), u8/u16/u32 or no indices, sparse and normalized
//! attributes, `COLOR_0` (RGB or RGBA), one texture coordinate set, flat normals computed
//! when `NORMAL` is absent (the spec's rule: the face normal, so vertices are unwelded).
//!
//! Tangents only where the primitive's material has a normal map: `TANGENT` (VEC4, w the
//! handedness) when the file has it and also has `NORMAL` (the spec ignores tangents beside
//! computed flat normals), computed otherwise by [`eyelet_scene::generate_tangents`] from
//! the positions, normals and the (transformed) UVs the map reads.
//!
//! Points and lines are refused by name (eyelet draws triangles only); a primitive without
//! `POSITION` or without a whole triangle is skipped with a warning.

use eyelet_scene::Mesh;
use glam::{Vec2, Vec3, Vec4};
use gltf::mesh::Mode;

use crate::accessor::{read_floats, read_indices};
use crate::error::{At, ErrorKind, fail};
use crate::material::UvTransform;

/// A primitive ready to store: its mesh and the glTF material it names.
#[derive(Clone, Debug)]
pub struct Primitive {
    /// The triangles, in the node's local space.
    pub mesh: Mesh,
    /// Index into [`GltfScene::materials`](crate::GltfScene::materials); `None`: glTF's
    /// default material.
    pub material: Option<usize>,
}

/// How a primitive's texture coordinates are read: which set, and the
/// `KHR_texture_transform` baked into them.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct UvUse {
    pub set: u32,
    pub transform: UvTransform,
    /// The material has a normal map, so the mesh needs tangents.
    pub tangents: bool,
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// Reads primitive `p` of `mesh`; `Ok(None)` when it is skipped (with a warning).
pub(crate) fn load_primitive(
    mesh: &gltf::Mesh<'_>,
    prim: &gltf::Primitive<'_>,
    buffers: &[Vec<u8>],
    uv: UvUse,
) -> Result<Option<Primitive>, At> {
    let ptr = format!("/meshes/{}/primitives/{}", mesh.index(), prim.index());
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return fail(
            ErrorKind::Mesh,
            format!("{ptr}/mode"),
            format!(
                "mode {} is not drawable: eyelet draws triangles only",
                mode_name(mode)
            ),
        );
    }
    let Some(position) = prim.get(&gltf::Semantic::Positions) else {
        tracing::warn!("{ptr}: primitive has no POSITION attribute; skipped");
        return Ok(None);
    };
    let n = position.count();
    for (semantic, acc) in prim.attributes() {
        if acc.count() != n {
            return fail(
                ErrorKind::Mesh,
                format!("{ptr}/attributes/{}", semantic.to_string()),
                format!(
                    "unequal accessor counts: {} has {} elements but POSITION has {n} (all accessors of a primitive must have the same count)",
                    semantic.to_string(),
                    acc.count()
                ),
            );
        }
    }
    let attr =
        |name: &str, want: &[usize], acc: &gltf::Accessor<'_>| -> Result<(Vec<f32>, usize), At> {
            let (v, k) = read_floats(acc, buffers)?;
            if !want.contains(&k) {
                return fail(
                    ErrorKind::Mesh,
                    format!("{ptr}/attributes/{name}"),
                    format!("{name} has {k} components, expected {want:?}"),
                );
            }
            Ok((v, k))
        };
    let (p, _) = attr("POSITION", &[3], &position)?;
    let positions: Vec<Vec3> = p.chunks_exact(3).map(Vec3::from_slice).collect();

    let list: Vec<u32> = match prim.indices() {
        Some(acc) => {
            let idx = read_indices(&acc, buffers)?;
            if let Some((k, &v)) = idx.iter().enumerate().find(|&(_, &v)| v as usize >= n) {
                return fail(
                    ErrorKind::Mesh,
                    format!("{ptr}/indices"),
                    format!(
                        "index out of range: indices element {k} is {v}, but POSITION has only {n} vertices"
                    ),
                );
            }
            idx
        }
        None => (0..n as u32).collect(),
    };
    let indices = triangulate(mode, &list, &ptr);
    if indices.is_empty() {
        tracing::warn!("{ptr}: primitive has no whole triangle; skipped");
        return Ok(None);
    }

    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(acc) => Some(
            attr("NORMAL", &[3], &acc)?
                .0
                .chunks_exact(3)
                .map(Vec3::from_slice)
                .collect::<Vec<_>>(),
        ),
        None => None,
    };
    let colors = match prim.get(&gltf::Semantic::Colors(0)) {
        Some(acc) => {
            let (c, k) = attr("COLOR_0", &[3, 4], &acc)?;
            Some(
                c.chunks_exact(k)
                    .map(|c| {
                        if k == 3 {
                            Vec3::from_slice(c).extend(1.0)
                        } else {
                            Vec4::from_slice(c)
                        }
                    })
                    .collect::<Vec<_>>(),
            )
        }
        None => None,
    };
    let uvs = match prim.get(&gltf::Semantic::TexCoords(uv.set)) {
        Some(acc) => {
            let name = format!("TEXCOORD_{}", uv.set);
            let (t, _) = attr(&name, &[2], &acc)?;
            Some(
                t.chunks_exact(2)
                    .map(|t| uv.transform.apply(Vec2::from_slice(t)))
                    .collect::<Vec<_>>(),
            )
        }
        None => None,
    };

    let tangents = match prim.get(&gltf::Semantic::Tangents) {
        Some(acc) if uv.tangents && normals.is_some() => Some(
            attr("TANGENT", &[4], &acc)?
                .0
                .chunks_exact(4)
                .map(Vec4::from_slice)
                .collect::<Vec<_>>(),
        ),
        _ => None,
    };
    let (positions, normals, colors, uvs, indices) = match normals {
        Some(normals) => (positions, normals, colors, uvs, indices),
        None => flat(&positions, colors.as_deref(), uvs.as_deref(), &indices),
    };
    let asset = |e: eyelet_scene::AssetError| At::new(ErrorKind::Mesh, ptr.clone(), e.to_string());
    let mut built = Mesh::new(positions, normals, indices).map_err(asset)?;
    if let Some(c) = colors {
        built = built.with_colors(c).map_err(asset)?;
    }
    if let Some(t) = uvs {
        built = built.with_uvs(t).map_err(asset)?;
    }
    match tangents {
        Some(t) => built = built.with_tangents(t).map_err(asset)?,
        None if uv.tangents && built.uvs().is_some() => {
            built = built.with_generated_tangents().map_err(asset)?;
        }
        None => {}
    }
    Ok(Some(Primitive {
        mesh: built,
        material: prim.material().index(),
    }))
}

/// Triangle-list indices for `mode`; strips alternate their winding as the spec says
/// (`{v_i, v_{i+1+i%2}, v_{i+2−i%2}}`), fans turn around the first vertex. A list whose
/// length is not a multiple of 3 loses its last partial triangle (with a warning).
fn triangulate(mode: Mode, v: &[u32], ptr: &str) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (0..v.len().saturating_sub(2))
            .flat_map(|i| [v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]])
            .collect(),
        Mode::TriangleFan => (1..v.len().saturating_sub(1))
            .flat_map(|i| [v[i], v[i + 1], v[0]])
            .collect(),
        _ => {
            let whole = v.len() / 3 * 3;
            if whole != v.len() {
                tracing::warn!(
                    "{ptr}: {} indices is not a whole number of triangles; the last {} dropped",
                    v.len(),
                    v.len() - whole
                );
            }
            v[..whole].to_vec()
        }
    }
}

type Unwelded = (
    Vec<Vec3>,
    Vec<Vec3>,
    Option<Vec<Vec4>>,
    Option<Vec<Vec2>>,
    Vec<u32>,
);

/// Flat shading: every triangle gets its own three vertices with its face normal (zero for
/// a degenerate triangle, which then shades as a zero normal does).
fn flat(
    positions: &[Vec3],
    colors: Option<&[Vec4]>,
    uvs: Option<&[Vec2]>,
    indices: &[u32],
) -> Unwelded {
    let mut p = Vec::with_capacity(indices.len());
    let mut n = Vec::with_capacity(indices.len());
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        p.extend([a, b, c]);
        n.extend([normal; 3]);
    }
    let c = colors.map(|c| gather(c, indices));
    let u = uvs.map(|u| gather(u, indices));
    (p, n, c, u, (0..indices.len() as u32).collect())
}

fn gather<T: Copy>(src: &[T], indices: &[u32]) -> Vec<T> {
    indices.iter().map(|&i| src[i as usize]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_alternate_winding_and_fans_turn_around_the_first_vertex() {
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 3], ""),
            vec![0, 1, 2, 1, 3, 2]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &[0, 1, 2, 3], ""),
            vec![1, 2, 0, 2, 3, 0]
        );
        assert_eq!(
            triangulate(Mode::Triangles, &[0, 1, 2, 3], ""),
            vec![0, 1, 2]
        );
    }

    #[test]
    fn flat_normals_face_the_counter_clockwise_side() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let (pos, n, _, _, idx) = flat(&p, None, None, &[0, 1, 2]);
        assert_eq!(pos.len(), 3);
        assert_eq!(n, vec![Vec3::Z; 3]);
        assert_eq!(idx, vec![0, 1, 2]);
    }
}
