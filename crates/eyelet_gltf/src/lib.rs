//! glTF 2.0 scenes into eyelet: [`load`] reads a `.gltf` (external or embedded buffers and
//! images) or `.glb` into a [`GltfScene`], plain data checked through and through, without
//! touching a World; [`GltfScene::spawn`] then puts its meshes, materials and textures into
//! the asset stores and its nodes into the World as `ChildOf` entities with their `Name`s,
//! all or nothing.
//!
//! Stages, one module each, in the order a load runs them: `read` (file, `.glb`
//! container, buffers), `validate` (version, extensions, schema), `accessor` (layout
//! checks, typed reads), `lights` (`KHR_lights_punctual`), `scene` (nodes and scenes),
//! `texture` (images and samplers), `material` (metallic-roughness to Blinn-Phong; base
//! colour, normal, occlusion and emissive textures), `mesh` (primitives, with tangents where
//! a normal map needs them), then `spawn` (into the World). Not drawn, ignored with one
//! warning: metallic-roughness textures, and a map reading other UVs than the base colour
//! texture.
//!
//! Bad input is a [`GltfError`] naming the file, the JSON pointer and the problem; it never
//! panics, and sizes are checked against [`limits`] before anything is allocated.
//!
//! ```no_run
//! use bevy_ecs::world::World;
//! let scene = eyelet_gltf::load("Box.glb")?;
//! let mut world = World::new();
//! eyelet_scene::init_scene(&mut world);
//! let spawned = scene.spawn(&mut world)?;
//! println!("{} nodes under {:?}", spawned.nodes.len(), spawned.root);
//! # Ok::<(), eyelet_gltf::GltfError>(())
//! ```

mod accessor;
mod error;
mod lights;
pub mod limits;
mod material;
mod mesh;
mod read;
mod scene;
mod spawn;
mod texture;
mod validate;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use eyelet_scene::{Aabb, Texture, TextureEncoding};
use glam::{DAffine3, DVec3, Vec3};

pub use error::{ErrorKind, GltfError};
pub use lights::{GltfLight, Light};
pub use material::{GltfMaterial, UvTransform, blinn_phong_from_pbr, default_material};
pub use mesh::Primitive;
pub use scene::{GltfNode, SceneRoots};
pub use spawn::SpawnedScene;
pub use texture::sampler;
pub use validate::SUPPORTED_EXTENSIONS;

use error::At;

/// A glTF mesh: its name and its drawable primitives (skipped ones left out).
#[derive(Clone, Debug)]
pub struct GltfMesh {
    /// The mesh's `name`, if any.
    pub name: Option<String>,
    /// The triangle primitives.
    pub primitives: Vec<Primitive>,
}

/// A loaded glTF file: everything checked and converted, nothing in a World yet.
///
/// ```
/// let triangle = r#"{
///     "asset": {"version": "2.0"},
///     "scenes": [{"nodes": [0]}], "nodes": [{"name": "tri", "mesh": 0}],
///     "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
///     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
///                    "min": [0, 0, 0], "max": [1, 1, 0]}],
///     "bufferViews": [{"buffer": 0, "byteLength": 36}],
///     "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
/// }"#;
/// let scene = eyelet_gltf::load_slice(triangle.as_bytes(), "tri.gltf".as_ref())?;
/// let s = scene.summary(scene.default_scene);
/// assert_eq!((s.nodes, s.primitives, s.triangles), (1, 1, 1));
/// let (lo, hi) = scene.bounds(0).unwrap();
/// assert_eq!((lo, hi), (glam::DVec3::ZERO, glam::DVec3::new(1.0, 1.0, 0.0)));
/// // No NORMAL in the file: flat normals, facing the counter-clockwise side.
/// assert_eq!(scene.meshes[0].primitives[0].mesh.normals()[0], glam::Vec3::Z);
/// # Ok::<(), eyelet_gltf::GltfError>(())
/// ```
#[derive(Clone, Debug)]
pub struct GltfScene {
    /// The file it came from.
    pub file: PathBuf,
    /// Nodes, indexed as in the file.
    pub nodes: Vec<GltfNode>,
    /// Meshes, indexed as in the file.
    pub meshes: Vec<GltfMesh>,
    /// Materials, indexed as in the file.
    pub materials: Vec<GltfMaterial>,
    /// Decoded textures: one per glTF texture and encoding the materials use it with
    /// (sRGB for base colour and emissive, linear for normal and occlusion maps).
    pub textures: Vec<Texture>,
    /// Lights, indexed as in `KHR_lights_punctual`.
    pub lights: Vec<GltfLight>,
    /// The scenes (one made of all parentless nodes when the file has none).
    pub scenes: Vec<SceneRoots>,
    /// The scene [`spawn`](Self::spawn) puts in the World: the file's `scene`, else 0.
    pub default_scene: usize,
    /// The file's `extensionsUsed`.
    pub extensions_used: Vec<String>,
}

/// What a scene holds, for a summary line (`eyelet view` prints it).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Nodes in the scene.
    pub nodes: usize,
    /// Distinct meshes the scene's nodes use.
    pub meshes: usize,
    /// Primitives drawn (a mesh used by two nodes counts twice).
    pub primitives: usize,
    /// Triangles drawn.
    pub triangles: usize,
    /// Materials in the file.
    pub materials: usize,
    /// Textures decoded.
    pub textures: usize,
    /// Light-carrying nodes in the scene.
    pub lights: usize,
}

/// Loads a `.gltf` or `.glb` file and everything it refers to. See the crate docs.
pub fn load(path: impl AsRef<Path>) -> Result<GltfScene, GltfError> {
    let path = path.as_ref();
    load_inner(path).map_err(|e| e.in_file(path))
}

/// Loads a `.gltf` or `.glb` from its bytes; `file` names it in errors and its directory is
/// where relative URIs resolve.
///
/// ```
/// let err = eyelet_gltf::load_slice(b"{]", "broken.gltf".as_ref()).unwrap_err();
/// assert_eq!(err.kind, eyelet_gltf::ErrorKind::Json);
/// ```
pub fn load_slice(bytes: &[u8], file: &Path) -> Result<GltfScene, GltfError> {
    from_bytes(bytes, file).map_err(|e| e.in_file(file))
}

fn load_inner(path: &Path) -> Result<GltfScene, At> {
    let bytes = read::read_file(path, "")?;
    from_bytes(&bytes, path)
}

fn from_bytes(bytes: &[u8], path: &Path) -> Result<GltfScene, At> {
    let binary = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let dir = path.parent().unwrap_or(Path::new("."));
    let parsed = read::parse(bytes, dir, binary)?;
    if !parsed.ignored_extensions.is_empty() {
        tracing::warn!(
            "{}: ignoring extensions eyelet does not support: {}",
            path.display(),
            parsed.ignored_extensions.join(", ")
        );
    }
    let doc = &parsed.doc;
    accessor::check_layout(doc)?;
    let lights = lights::load_lights(doc)?;
    let nodes = scene::load_nodes(doc)?;
    let scenes = scene::load_scenes(doc, &nodes)?;
    let buffers = read::load_buffers(&parsed)?;
    let images = texture::find_images(&parsed, &buffers)?;

    // Materials, registering each glTF texture they use as a base colour texture.
    let mut texture_of: HashMap<(usize, TextureEncoding), usize> = HashMap::new();
    let mut used_textures: Vec<(usize, TextureEncoding)> = Vec::new();
    let mut ignored = Vec::new();
    let mut materials = Vec::new();
    for m in doc.materials() {
        let mut slot = |t: usize, encoding: TextureEncoding| {
            *texture_of.entry((t, encoding)).or_insert_with(|| {
                used_textures.push((t, encoding));
                used_textures.len() - 1
            })
        };
        materials.push(material::load_material(&m, &mut slot, &mut ignored)?);
    }
    if !ignored.is_empty() {
        tracing::warn!(
            "{}: not drawn, ignored: {}",
            path.display(),
            ignored.join(", ")
        );
    }
    let used: Vec<usize> = used_textures.iter().map(|&(t, _)| t).collect();
    check_budgets(doc, &used, &images)?;
    let mut textures = Vec::with_capacity(used_textures.len());
    for &(t, encoding) in &used_textures {
        let Some(tex) = doc.textures().nth(t) else {
            return error::fail(
                ErrorKind::Reference,
                format!("/textures/{t}"),
                "no such texture",
            );
        };
        let image = tex.source().index();
        textures.push(
            texture::decode(&images[image], image, texture::sampler(&tex.sampler()))?
                .with_encoding(encoding),
        );
    }

    let mut meshes = Vec::new();
    for m in doc.meshes() {
        let mut primitives = Vec::new();
        for p in m.primitives() {
            let uv = match p.material().index() {
                Some(i) => mesh::UvUse {
                    set: materials[i].uv_set,
                    transform: materials[i].uv_transform,
                    tangents: materials[i].normal_texture.is_some(),
                },
                None => mesh::UvUse::default(),
            };
            if let Some(prim) = mesh::load_primitive(&m, &p, &buffers, uv)? {
                let textured = prim.material.is_some_and(|i| {
                    let m = &materials[i];
                    m.base_color_texture.is_some()
                        || m.normal_texture.is_some()
                        || m.occlusion_texture.is_some()
                        || m.emissive_texture.is_some()
                });
                if textured && prim.mesh.uvs().is_none() {
                    tracing::warn!(
                        "{}: /meshes/{}/primitives/{}: its material has a texture but the primitive has no TEXCOORD_{}; drawn untextured",
                        path.display(),
                        m.index(),
                        p.index(),
                        uv.set
                    );
                }
                primitives.push(prim);
            }
        }
        meshes.push(GltfMesh {
            name: m.name().map(str::to_string),
            primitives,
        });
    }
    let default_scene = doc.default_scene().map_or(0, |s| s.index());
    Ok(GltfScene {
        file: path.to_path_buf(),
        nodes,
        meshes,
        materials,
        textures,
        lights,
        scenes,
        default_scene,
        extensions_used: parsed.extensions_used.clone(),
    })
}

/// Refuses a file whose primitives together read more than
/// [`MAX_TOTAL_ELEMENTS`](limits::MAX_TOTAL_ELEMENTS) accessor elements, or whose decoded
/// base colour textures would hold more than [`MAX_TOTAL_TEXELS`](limits::MAX_TOTAL_TEXELS).
fn check_budgets(
    doc: &gltf::Document,
    textures: &[usize],
    images: &[texture::EncodedImage],
) -> Result<(), At> {
    let mut elements = 0u64;
    for m in doc.meshes() {
        for p in m.primitives() {
            elements += p.attributes().map(|(_, a)| a.count() as u64).sum::<u64>();
            elements += p.indices().map_or(0, |a| a.count() as u64);
        }
    }
    if elements > limits::MAX_TOTAL_ELEMENTS {
        return error::fail(
            ErrorKind::Limit,
            "/meshes",
            format!(
                "the primitives read {elements} accessor elements in all, over the limit of {}",
                limits::MAX_TOTAL_ELEMENTS
            ),
        );
    }
    let mut texels = 0u64;
    for &t in textures {
        let image = doc.textures().nth(t).map(|t| t.source().index());
        texels += image
            .and_then(|i| images.get(i))
            .map_or(0, texture::EncodedImage::texels);
    }
    if texels > limits::MAX_TOTAL_TEXELS {
        return error::fail(
            ErrorKind::Limit,
            "/textures",
            format!(
                "the textures would decode to {texels} texels in all, over the limit of {}",
                limits::MAX_TOTAL_TEXELS
            ),
        );
    }
    Ok(())
}

impl GltfScene {
    /// Calls `visit(node, placement)` for each node of scene `scene`, parents first, with its
    /// placement relative to the scene's root. Does nothing for a scene that does not exist.
    pub fn walk(&self, scene: usize, visit: &mut dyn FnMut(usize, DAffine3)) {
        if let Some(s) = self.scenes.get(scene) {
            scene::walk(&self.nodes, &s.roots, DAffine3::IDENTITY, visit);
        }
    }

    /// What scene `scene` holds.
    #[must_use]
    pub fn summary(&self, scene: usize) -> Summary {
        let mut s = Summary {
            materials: self.materials.len(),
            textures: self.textures.len(),
            ..Summary::default()
        };
        let mut meshes = std::collections::HashSet::new();
        self.walk(scene, &mut |i, _| {
            s.nodes += 1;
            if self.nodes[i].light.is_some() {
                s.lights += 1;
            }
            if let Some(m) = self.nodes[i].mesh {
                meshes.insert(m);
                s.primitives += self.meshes[m].primitives.len();
                s.triangles += self.meshes[m]
                    .primitives
                    .iter()
                    .map(|p| p.mesh.triangle_count())
                    .sum::<usize>();
            }
        });
        s.meshes = meshes.len();
        s
    }

    /// The box around scene `scene`'s primitives, relative to the scene's root (the corners
    /// of each primitive's box, placed); `None` when it draws nothing.
    #[must_use]
    pub fn bounds(&self, scene: usize) -> Option<(DVec3, DVec3)> {
        let mut out: Option<(DVec3, DVec3)> = None;
        self.walk(scene, &mut |i, placed| {
            let Some(m) = self.nodes[i].mesh else { return };
            for p in &self.meshes[m].primitives {
                let Aabb { min, max } = p.mesh.aabb();
                for k in 0..8 {
                    let pick = |bit: usize, a: f32, b: f32| if k & bit == 0 { a } else { b };
                    let corner = Vec3::new(
                        pick(1, min.x, max.x),
                        pick(2, min.y, max.y),
                        pick(4, min.z, max.z),
                    );
                    let w = placed.transform_point3(corner.as_dvec3());
                    out = Some(match out {
                        Some((lo, hi)) => (lo.min(w), hi.max(w)),
                        None => (w, w),
                    });
                }
            }
        });
        out
    }
}
