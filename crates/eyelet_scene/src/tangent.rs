//! Tangents for normal mapping, computed from positions, normals and UVs when a file has none.
//!
//! What is done, per vertex (MikkTSpace in spirit, not its exact splitting of vertices):
//!
//! 1. For each triangle, the UV gradients of position: with edges `e1 = p1 − p0`,
//!    `e2 = p2 − p0` and UV edges `(du1, dv1)`, `(du2, dv2)`, `det = du1·dv2 − du2·dv1`,
//!    `∂p/∂u = (e1·dv2 − e2·dv1) / det` and `∂p/∂v = (e2·du1 − e1·du2) / det`. A triangle
//!    whose UVs are degenerate (`|det|` below 1e-20 of its UV scale, or non-finite) or whose
//!    area is zero gives nothing.
//! 2. Each vertex accumulates the unit `∂p/∂u` (the tangent) and the unit `−∂p/∂v` (the
//!    bitangent: glTF's v grows down the image, while a normal map's +Y is up the image),
//!    weighted by the triangle's angle at that vertex, as MikkTSpace weights.
//! 3. The tangent is Gram-Schmidt orthogonalised against the vertex normal,
//!    `t = normalize(T − N(N·T))`, and its handedness is `w = sign((N × t)·B)` (+1 for 0).
//!
//! A vertex that got no usable tangent (all its triangles degenerate in UV, or a tangent
//! parallel to its normal) gets a fallback perpendicular to its normal, and a zero normal
//! gets +X: never NaN. Triangles mirrored in UV flip only the bitangent, so a vertex shared
//! by mirrored and unmirrored triangles keeps a good tangent and takes the handedness of the
//! larger weight (MikkTSpace would split such a vertex; meshes here keep their vertices).

use glam::{DVec3, Vec2, Vec3, Vec4};

/// One tangent per vertex (xyz unit, w = ±1 handedness) for a triangle list: see the module
/// docs. `normals` and `uvs` must have one entry per position; indices out of range are
/// skipped.
///
/// ```
/// use eyelet_scene::{Mesh, generate_tangents};
/// let quad = Mesh::quad(1.0, 1.0);
/// let t = generate_tangents(quad.positions(), quad.normals(), quad.uvs().unwrap(), quad.indices());
/// assert_eq!(t[0], glam::Vec4::new(1.0, 0.0, 0.0, 1.0)); // u runs along +X, v down
/// ```
#[must_use]
pub fn generate_tangents(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    indices: &[u32],
) -> Vec<Vec4> {
    let n = positions.len();
    let mut tan = vec![DVec3::ZERO; n];
    let mut bit = vec![DVec3::ZERO; n];
    for tri in indices.chunks_exact(3) {
        let idx = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if idx.iter().any(|&i| i >= n || i >= uvs.len()) {
            continue;
        }
        let p = idx.map(|i| positions[i].as_dvec3());
        let uv = idx.map(|i| uvs[i].as_dvec2());
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        let uv_scale = d1.length_squared().max(d2.length_squared());
        if !det.is_finite() || det.abs() <= 1e-20 * uv_scale || uv_scale.is_nan() {
            continue;
        }
        let dpdu = ((e1 * d2.y - e2 * d1.y) / det).normalize_or_zero();
        let up = (-(e2 * d1.x - e1 * d2.x) / det).normalize_or_zero();
        if dpdu == DVec3::ZERO {
            continue;
        }
        for k in 0..3 {
            let a = p[(k + 1) % 3] - p[k];
            let b = p[(k + 2) % 3] - p[k];
            let angle = a.angle_between(b);
            let w = if angle.is_finite() { angle } else { 0.0 };
            tan[idx[k]] += dpdu * w;
            bit[idx[k]] += up * w;
        }
    }
    (0..n)
        .map(|i| {
            let normal = normals.get(i).map_or(DVec3::ZERO, |v| v.as_dvec3());
            let normal = normal.normalize_or_zero();
            frame(normal, tan[i], bit[i])
        })
        .collect()
}

/// The orthogonalised unit tangent with its handedness, or the fallback.
fn frame(n: DVec3, t: DVec3, b: DVec3) -> Vec4 {
    if n == DVec3::ZERO {
        return Vec4::new(1.0, 0.0, 0.0, 1.0);
    }
    let ortho = (t - n * n.dot(t)).normalize_or_zero();
    let t = if ortho == DVec3::ZERO {
        n.any_orthonormal_vector()
    } else {
        ortho
    };
    let w = if n.cross(t).dot(b) < 0.0 { -1.0 } else { 1.0 };
    t.as_vec3().extend(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn a_quad_gets_plus_x_tangents_right_handed() {
        let q = Mesh::quad(2.0, 1.0);
        let t = generate_tangents(q.positions(), q.normals(), q.uvs().unwrap(), q.indices());
        for (i, t) in t.iter().enumerate() {
            assert!(
                close(*t, Vec4::new(1.0, 0.0, 0.0, 1.0)),
                "vertex {i}: expected (1, 0, 0, 1), got {t}"
            );
        }
    }

    #[test]
    fn mirrored_u_flips_the_tangent_and_keeps_the_handedness() {
        // u runs along −X: the tangent follows u, and N × T = −Y while "up the image" is +Y
        // (v still runs down), so the frame is left-handed: w = −1.
        let q = Mesh::quad(1.0, 1.0);
        let uvs: Vec<Vec2> = q
            .uvs()
            .unwrap()
            .iter()
            .map(|uv| Vec2::new(1.0 - uv.x, uv.y))
            .collect();
        let t = generate_tangents(q.positions(), q.normals(), &uvs, q.indices());
        for (i, t) in t.iter().enumerate() {
            assert!(
                close(*t, Vec4::new(-1.0, 0.0, 0.0, -1.0)),
                "vertex {i}: expected (-1, 0, 0, -1), got {t}"
            );
        }
    }

    #[test]
    fn mirrored_v_keeps_the_tangent_and_flips_the_handedness() {
        let q = Mesh::quad(1.0, 1.0);
        let uvs: Vec<Vec2> = q
            .uvs()
            .unwrap()
            .iter()
            .map(|uv| Vec2::new(uv.x, 1.0 - uv.y))
            .collect();
        let t = generate_tangents(q.positions(), q.normals(), &uvs, q.indices());
        for (i, t) in t.iter().enumerate() {
            assert!(
                close(*t, Vec4::new(1.0, 0.0, 0.0, -1.0)),
                "vertex {i}: expected (1, 0, 0, -1), got {t}"
            );
        }
    }

    #[test]
    fn degenerate_uvs_give_a_unit_tangent_perpendicular_to_the_normal() {
        let q = Mesh::quad(1.0, 1.0);
        let same = vec![Vec2::splat(0.5); 4];
        let nan_free = generate_tangents(q.positions(), q.normals(), &same, q.indices());
        let zero_normals = generate_tangents(q.positions(), &[Vec3::ZERO; 4], &same, q.indices());
        for (i, (t, n)) in nan_free.iter().zip(q.normals()).enumerate() {
            let len = t.truncate().length();
            assert!(t.is_finite(), "vertex {i}: got {t}");
            assert!(
                (len - 1.0).abs() < 1e-6,
                "vertex {i}: expected unit, got {len}"
            );
            assert!(
                t.truncate().dot(*n).abs() < 1e-6,
                "vertex {i}: {t} not ⊥ {n}"
            );
            assert!(t.w == 1.0 || t.w == -1.0, "vertex {i}: w = {}", t.w);
        }
        assert!(
            zero_normals
                .iter()
                .all(|t| *t == Vec4::new(1.0, 0.0, 0.0, 1.0))
        );
    }

    #[test]
    fn tangents_are_orthogonalised_against_a_tilted_normal() {
        let q = Mesh::quad(1.0, 1.0);
        let tilted = vec![Vec3::new(0.6, 0.0, 0.8); 4];
        let t = generate_tangents(q.positions(), &tilted, q.uvs().unwrap(), q.indices());
        let want = Vec4::new(0.8, 0.0, -0.6, 1.0);
        assert!(close(t[0], want), "expected {want}, got {}", t[0]);
    }

    #[test]
    fn every_sphere_tangent_is_unit_perpendicular_and_along_u() {
        let s = Mesh::uv_sphere(1.0, 16, 8);
        let t = generate_tangents(s.positions(), s.normals(), s.uvs().unwrap(), s.indices());
        for (i, (t, n)) in t.iter().zip(s.normals()).enumerate() {
            let v = t.truncate();
            assert!(
                (v.length() - 1.0).abs() < 1e-5,
                "vertex {i}: |t| = {}",
                v.length()
            );
            assert!(v.dot(*n).abs() < 1e-5, "vertex {i}: t·n = {}", v.dot(*n));
            assert!(t.w == 1.0 || t.w == -1.0, "vertex {i}: w = {}", t.w);
        }
        // At the equator, u grows with phi, and position is (cos phi, 0, −sin phi): the
        // tangent is (−sin phi, 0, −cos phi), at phi = 0 that is −Z; w is +1 there.
        let equator = 4 * 17;
        assert!(
            close(t[equator], Vec4::new(0.0, 0.0, -1.0, 1.0)),
            "equator vertex: got {}",
            t[equator]
        );
    }
}
