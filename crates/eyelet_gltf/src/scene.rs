//! The node hierarchy: each node's placement (TRS, or a matrix decomposed into TRS), its
//! mesh, light and children, checked to be a forest (no loops, one parent each), and the
//! scenes' root lists.
//!
//! A node whose placement mirrors (negative determinant) keeps its negative scale: eyelet's
//! renderers flip the winding of mirrored placements
//! ([`GlobalTransform::is_mirrored`](eyelet_scene::GlobalTransform::is_mirrored)), as glTF asks.

use eyelet_scene::Transform;
use glam::{DAffine3, DMat4, DQuat, DVec3};

use crate::error::{At, ErrorKind, fail};

/// One glTF node.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfNode {
    /// The node's `name`, if any.
    pub name: Option<String>,
    /// Placement relative to the parent.
    pub transform: Transform,
    /// Index into [`GltfScene::meshes`](crate::GltfScene::meshes).
    pub mesh: Option<usize>,
    /// Index into [`GltfScene::lights`](crate::GltfScene::lights).
    pub light: Option<usize>,
    /// Child node indices.
    pub children: Vec<usize>,
}

/// A scene: a name and its root nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneRoots {
    /// The scene's `name`, if any.
    pub name: Option<String>,
    /// Root node indices.
    pub roots: Vec<usize>,
}

/// Reads the nodes, refusing loops, shared children and non-finite transforms.
pub(crate) fn load_nodes(doc: &gltf::Document) -> Result<Vec<GltfNode>, At> {
    let n = doc.nodes().len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut nodes = Vec::with_capacity(n);
    let lights = doc.lights().map_or(0, |l| l.len());
    for node in doc.nodes() {
        let i = node.index();
        let ptr = format!("/nodes/{i}");
        let children: Vec<usize> = node.children().map(|c| c.index()).collect();
        for &c in &children {
            if c == i {
                return fail(ErrorKind::Node, ptr, "node loop: the node is its own child");
            }
            if let Some(p) = parent[c] {
                return fail(
                    ErrorKind::Node,
                    format!("/nodes/{c}"),
                    format!(
                        "node {c} is a child of both node {p} and node {i} (a node has one parent)"
                    ),
                );
            }
            parent[c] = Some(i);
        }
        nodes.push(GltfNode {
            name: node.name().map(str::to_string),
            transform: transform(&node.transform(), &ptr)?,
            mesh: node.mesh().map(|m| m.index()),
            light: light_of(doc, i, lights, &ptr)?,
            children,
        });
    }
    // With one parent each, a loop is a parent chain longer than the node count.
    for start in 0..n {
        let (mut at, mut steps) = (start, 0);
        while let Some(p) = parent[at] {
            at = p;
            steps += 1;
            if steps > n {
                return fail(
                    ErrorKind::Node,
                    format!("/nodes/{start}"),
                    "node loop: the node is its own ancestor",
                );
            }
        }
    }
    Ok(nodes)
}

/// The light index a node's `KHR_lights_punctual` names, checked (read from the JSON:
/// `gltf`'s `Node::light` unwraps it).
fn light_of(
    doc: &gltf::Document,
    node: usize,
    lights: usize,
    ptr: &str,
) -> Result<Option<usize>, At> {
    let json = doc
        .as_json()
        .nodes
        .get(node)
        .and_then(|n| n.extensions.as_ref());
    let Some(index) = json
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map(|l| l.light.value())
    else {
        return Ok(None);
    };
    if index >= lights {
        return fail(
            ErrorKind::Reference,
            format!("{ptr}/extensions/KHR_lights_punctual/light"),
            format!(
                "light {index} does not exist: the file has {lights} lights (Index out of bounds)"
            ),
        );
    }
    Ok(Some(index))
}

/// The scenes' root lists; a file without scenes gets one of all parentless nodes.
pub(crate) fn load_scenes(doc: &gltf::Document, nodes: &[GltfNode]) -> Result<Vec<SceneRoots>, At> {
    let mut has_parent = vec![false; nodes.len()];
    for node in nodes {
        for &c in &node.children {
            has_parent[c] = true;
        }
    }
    if doc.scenes().len() == 0 {
        let roots = (0..nodes.len()).filter(|&i| !has_parent[i]).collect();
        return Ok(vec![SceneRoots { name: None, roots }]);
    }
    let mut out = Vec::new();
    for scene in doc.scenes() {
        let mut roots: Vec<usize> = Vec::new();
        for (k, node) in scene.nodes().enumerate() {
            let i = node.index();
            let ptr = format!("/scenes/{}/nodes/{k}", scene.index());
            if has_parent[i] {
                return fail(
                    ErrorKind::Scene,
                    ptr,
                    format!("node {i} is a child of another node, so it cannot be a scene root"),
                );
            }
            if roots.contains(&i) {
                return fail(ErrorKind::Scene, ptr, format!("node {i} is listed twice"));
            }
            roots.push(i);
        }
        out.push(SceneRoots {
            name: scene.name().map(str::to_string),
            roots,
        });
    }
    Ok(out)
}

fn transform(t: &gltf::scene::Transform, ptr: &str) -> Result<Transform, At> {
    match t {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)));
            if !m.is_finite() {
                return fail(
                    ErrorKind::Node,
                    format!("{ptr}/matrix"),
                    "matrix is not finite",
                );
            }
            let (scale, rotation, translation) = m.to_scale_rotation_translation();
            let rotation = if rotation.is_finite() {
                rotation.normalize()
            } else {
                DQuat::IDENTITY
            };
            let t = Transform {
                translation,
                rotation,
                scale,
            };
            let back = DMat4::from(t.to_affine());
            let err = (back - m)
                .to_cols_array()
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            let size = m.to_cols_array().iter().fold(1.0f64, |a, v| a.max(v.abs()));
            if err > 1e-4 * size && scale.min_element().abs() > 0.0 {
                tracing::warn!(
                    "{ptr}: matrix has shear (or a projection), which a TRS transform cannot hold; drawn without it"
                );
            }
            Ok(t)
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let translation = DVec3::from_array(translation.map(f64::from));
            let q = DQuat::from_array(rotation.map(f64::from));
            let scale = DVec3::from_array(scale.map(f64::from));
            if !translation.is_finite() || !q.is_finite() || !scale.is_finite() {
                return fail(
                    ErrorKind::Node,
                    ptr,
                    "translation, rotation or scale is not finite",
                );
            }
            if q.length() < 1e-6 {
                return fail(
                    ErrorKind::Node,
                    format!("{ptr}/rotation"),
                    "rotation is a zero quaternion",
                );
            }
            Ok(Transform {
                translation,
                rotation: q.normalize(),
                scale,
            })
        }
    }
}

/// Calls `visit(node, world placement)` for every node under `roots`, parents first.
pub(crate) fn walk(
    nodes: &[GltfNode],
    roots: &[usize],
    root: DAffine3,
    visit: &mut dyn FnMut(usize, DAffine3),
) {
    let mut stack: Vec<(usize, DAffine3)> = roots.iter().rev().map(|&r| (r, root)).collect();
    while let Some((i, parent)) = stack.pop() {
        let placed = parent * nodes[i].transform.to_affine();
        visit(i, placed);
        stack.extend(nodes[i].children.iter().rev().map(|&c| (c, placed)));
    }
}
