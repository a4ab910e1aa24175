//! Triangle meshes (CPU side) and their bounding boxes.

use glam::{DVec3, Vec2, Vec3, Vec4};

use crate::occluder::{OccluderShape, occluder_shape};
use crate::{Asset, AssetError};

/// An axis-aligned bounding box in a mesh's local space (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`; an empty set gives a zero box at the origin.
    #[must_use]
    pub fn from_points(points: &[Vec3]) -> Self {
        let mut it = points.iter();
        let Some(&first) = it.next() else {
            return Self {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            };
        };
        let (min, max) = it.fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Self { min, max }
    }

    /// The box's centre.
    #[must_use]
    pub fn center(&self) -> DVec3 {
        (self.min.as_dvec3() + self.max.as_dvec3()) * 0.5
    }

    /// Half the box's size along each axis.
    #[must_use]
    pub fn half_extents(&self) -> DVec3 {
        (self.max.as_dvec3() - self.min.as_dvec3()) * 0.5
    }
}

/// An indexed triangle list with per-vertex normals and optional linear RGBA colours, UVs
/// and tangents (xyz along +u, w the handedness ±1, glTF's `TANGENT`; a normal map needs
/// them).
/// Triangles wind counter-clockwise seen from their front.
///
/// Built through [`Mesh::new`] (which validates) or a primitive such as [`Mesh::uv_sphere`].
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    colors: Option<Vec<Vec4>>,
    uvs: Option<Vec<Vec2>>,
    tangents: Option<Vec<Vec4>>,
    indices: Vec<u32>,
    aabb: Aabb,
    occluder: Option<OccluderShape>,
}

impl Mesh {
    /// A mesh from positions (metres), normals and triangle indices.
    ///
    /// Refused: different numbers of positions and normals, an index count that is not a
    /// multiple of 3, an index out of range, a non-finite position or normal.
    pub fn new(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        indices: Vec<u32>,
    ) -> Result<Self, AssetError> {
        let aabb = Aabb::from_points(&positions);
        let mut mesh = Self {
            positions,
            normals,
            colors: None,
            uvs: None,
            tangents: None,
            indices,
            aabb,
            occluder: None,
        };
        mesh.validate()?;
        mesh.occluder = occluder_shape(&mesh.positions, &mesh.indices, &mesh.aabb);
        Ok(mesh)
    }

    /// Adds linear RGBA vertex colours, one per vertex.
    pub fn with_colors(mut self, colors: Vec<Vec4>) -> Result<Self, AssetError> {
        self.colors = Some(colors);
        self.validate()?;
        Ok(self)
    }

    /// Adds texture coordinates, one per vertex (glTF convention: v grows downwards).
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<Self, AssetError> {
        self.uvs = Some(uvs);
        self.validate()?;
        Ok(self)
    }

    /// Adds tangents, one per vertex: xyz along +u (need not be unit or perpendicular to
    /// the normal: the shading orthogonalises), w the handedness (its sign is used; glTF
    /// stores ±1). Refused: a count that does not match or a non-finite value.
    pub fn with_tangents(mut self, tangents: Vec<Vec4>) -> Result<Self, AssetError> {
        self.tangents = Some(tangents);
        self.validate()?;
        Ok(self)
    }

    /// Adds tangents computed from the UVs by [`generate_tangents`](crate::generate_tangents).
    /// Refused for a mesh without UVs.
    ///
    /// ```
    /// let sphere = eyelet_scene::Mesh::uv_sphere(1.0, 8, 4).with_generated_tangents().unwrap();
    /// assert_eq!(sphere.tangents().unwrap().len(), sphere.positions().len());
    /// ```
    pub fn with_generated_tangents(self) -> Result<Self, AssetError> {
        let Some(uvs) = &self.uvs else {
            return Err(AssetError::InvalidMesh(
                "tangents are computed from UVs, and the mesh has none".into(),
            ));
        };
        let t = crate::generate_tangents(&self.positions, &self.normals, uvs, &self.indices);
        self.with_tangents(t)
    }

    /// Tangents (xyz, handedness in w), if any.
    #[must_use]
    pub fn tangents(&self) -> Option<&[Vec4]> {
        self.tangents.as_deref()
    }

    /// Vertex positions in local space.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Vertex normals in local space.
    #[must_use]
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    /// Linear RGBA vertex colours, if any.
    #[must_use]
    pub fn colors(&self) -> Option<&[Vec4]> {
        self.colors.as_deref()
    }
    /// Texture coordinates, if any.
    #[must_use]
    pub fn uvs(&self) -> Option<&[Vec2]> {
        self.uvs.as_deref()
    }
    /// Triangle indices, three per triangle.
    #[must_use]
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
    /// The number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    /// The local bounding box.
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        self.aabb
    }

    /// Whether the mesh exactly fills its bounds' surface (a box) or one face of them (a
    /// flat rectangle), so occlusion culling may use it to hide what is behind it.
    #[must_use]
    pub fn occluder(&self) -> Option<OccluderShape> {
        self.occluder
    }

    /// A `width` × `height` quad in the XY plane centred on the origin, facing +Z, with UVs
    /// (u right, v down) spanning [0, 1].
    #[must_use]
    pub fn quad(width: f32, height: f32) -> Self {
        Self::rectangle(Vec3::X * (width / 2.0), Vec3::Y * (height / 2.0))
    }

    /// A `size` × `size` floor in the XZ plane centred on the origin, facing +Y.
    #[must_use]
    pub fn plane(size: f32) -> Self {
        Self::rectangle(Vec3::X * (size / 2.0), Vec3::NEG_Z * (size / 2.0))
    }

    /// Two triangles spanning `±u ± v` around the origin, facing `u × v`, with u along `u`
    /// and v against `v`.
    fn rectangle(u: Vec3, v: Vec3) -> Self {
        let positions = vec![-u - v, u - v, u + v, v - u];
        let uvs = vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ];
        let normal = u.cross(v).normalize_or_zero();
        Self::built(
            positions,
            vec![normal; 4],
            Some(uvs),
            vec![0, 1, 2, 0, 2, 3],
        )
    }

    /// A cube with edge `size` centred on the origin, flat-shaded (24 vertices).
    #[must_use]
    pub fn cube(size: f32) -> Self {
        let h = size / 2.0;
        let mut positions = Vec::with_capacity(24);
        let mut normals = Vec::with_capacity(24);
        let mut uvs = Vec::with_capacity(24);
        let mut indices = Vec::with_capacity(36);
        for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            // Two axes spanning the face, with u × v = n so the quad winds CCW from outside.
            let v = if n.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
            let u = v.cross(n);
            let base = positions.len() as u32;
            for (su, sv, uv) in [
                (-1.0, -1.0, Vec2::new(0.0, 1.0)),
                (1.0, -1.0, Vec2::new(1.0, 1.0)),
                (1.0, 1.0, Vec2::new(1.0, 0.0)),
                (-1.0, 1.0, Vec2::new(0.0, 0.0)),
            ] {
                positions.push((n + u * su + v * sv) * h);
                normals.push(n);
                uvs.push(uv);
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        Self::built(positions, normals, Some(uvs), indices)
    }

    /// A UV sphere of `radius` with `sectors` around the axis and `stacks` from pole to pole
    /// (at least 3 and 2), smooth normals.
    #[must_use]
    pub fn uv_sphere(radius: f32, sectors: u32, stacks: u32) -> Self {
        let (sectors, stacks) = (sectors.max(3), stacks.max(2));
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        for i in 0..=stacks {
            let v = i as f64 / stacks as f64;
            let theta = v * std::f64::consts::PI;
            for j in 0..=sectors {
                let u = j as f64 / sectors as f64;
                let phi = u * std::f64::consts::TAU;
                let n = DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                );
                normals.push(n.as_vec3());
                positions.push((n * radius as f64).as_vec3());
                uvs.push(Vec2::new(u as f32, v as f32));
            }
        }
        let row = sectors + 1;
        let mut indices = Vec::new();
        for i in 0..stacks {
            for j in 0..sectors {
                let (a, b) = (i * row + j, (i + 1) * row + j);
                if i != 0 {
                    indices.extend([a, b, a + 1]);
                }
                if i != stacks - 1 {
                    indices.extend([a + 1, b, b + 1]);
                }
            }
        }
        Self::built(positions, normals, Some(uvs), indices)
    }

    fn built(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Option<Vec<Vec2>>,
        indices: Vec<u32>,
    ) -> Self {
        let aabb = Aabb::from_points(&positions);
        let occluder = occluder_shape(&positions, &indices, &aabb);
        Self {
            positions,
            normals,
            colors: None,
            uvs,
            tangents: None,
            indices,
            aabb,
            occluder,
        }
    }
}

impl Asset for Mesh {
    const KIND: &'static str = "mesh";

    fn validate(&self) -> Result<(), AssetError> {
        let n = self.positions.len();
        let bad = |reason: String| Err(AssetError::InvalidMesh(reason));
        if self.normals.len() != n {
            return bad(format!(
                "{} positions but {} normals",
                n,
                self.normals.len()
            ));
        }
        if let Some(c) = &self.colors
            && c.len() != n
        {
            return bad(format!("{n} positions but {} colours", c.len()));
        }
        if let Some(uv) = &self.uvs
            && uv.len() != n
        {
            return bad(format!("{n} positions but {} UVs", uv.len()));
        }
        if let Some(t) = &self.tangents
            && t.len() != n
        {
            return bad(format!("{n} positions but {} tangents", t.len()));
        }
        if !self.indices.len().is_multiple_of(3) {
            return bad(format!(
                "{} indices is not a whole number of triangles",
                self.indices.len()
            ));
        }
        if let Some((i, &idx)) = self
            .indices
            .iter()
            .enumerate()
            .find(|&(_, &idx)| idx as usize >= n)
        {
            return bad(format!(
                "index {i} is {idx}, but there are only {n} vertices"
            ));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return bad(format!("position {i} is not finite"));
        }
        if let Some(i) = self.normals.iter().position(|p| !p.is_finite()) {
            return bad(format!("normal {i} is not finite"));
        }
        if let Some(i) = self.colors.iter().flatten().position(|c| !c.is_finite()) {
            return bad(format!("colour {i} is not finite"));
        }
        if let Some(i) = self.uvs.iter().flatten().position(|c| !c.is_finite()) {
            return bad(format!("UV {i} is not finite"));
        }
        if let Some(i) = self.tangents.iter().flatten().position(|c| !c.is_finite()) {
            return bad(format!("tangent {i} is not finite"));
        }
        Ok(())
    }
}

/// The mesh an entity draws. Requires a placement and the culling state.
#[derive(bevy_ecs::component::Component, Clone, Copy, Debug, PartialEq, Eq)]
#[require(
    crate::Transform,
    crate::Visibility,
    crate::ViewVisibility,
    crate::WorldBounds
)]
#[component(summary_tick)]
pub struct Mesh3d(pub crate::Handle<Mesh>);
