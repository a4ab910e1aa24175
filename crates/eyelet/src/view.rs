//! `eyelet view PATH`: a glTF file in an [`App`], framed for the mock headset, run in one
//! of the runner's modes.
//!
//! The file is loaded with [`eyelet_gltf::load`] and its scene spawned; the head is placed on
//! the +Z side of the scene's bounding sphere, far enough for the narrowest half-angle of
//! the eyes' fields of view to hold the whole sphere, looking at its centre; a file without
//! lights gets a default rig (a key and a fill directional light); then [`App::run`] runs
//! the frames (headless: eye images and `stats.json` in `--out`).
//!
//! ```no_run
//! use eyelet::prelude::*;
//! let mut app = App::new();
//! let loaded = eyelet::view::load_into(&mut app, "Box.glb".as_ref(), None)?;
//! println!("{}", loaded.describe());
//! app.run_headless(1, (64, 64), "out/box".as_ref())?;
//! # Ok::<(), eyelet::Error>(())
//! ```

use std::path::{Path, PathBuf};

use eyelet_gltf::{GltfScene, SpawnedScene, Summary};
use eyelet_render::FrameStats;
use eyelet_scene::{DirectionalLight, Transform};
use eyelet_xr::Pose;
use glam::{DMat3, DQuat, DVec3, Vec3};

use crate::{App, Error, RunArgs};

/// What [`load_into`] put into the app.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The file.
    pub path: PathBuf,
    /// The scene spawned (index into the file's scenes).
    pub scene: usize,
    /// How many scenes the file has.
    pub scenes: usize,
    /// What the scene holds.
    pub summary: Summary,
    /// The file's `extensionsUsed`.
    pub extensions: Vec<String>,
    /// The scene's bounds, world space (metres); `None` when it draws nothing.
    pub bounds: Option<(DVec3, DVec3)>,
    /// Where the head was put.
    pub head: Pose,
    /// Whether the default light rig was added (the file has no lights in this scene).
    pub default_lights: bool,
    /// The entities and assets spawned.
    pub spawned: SpawnedScene,
}

impl Loaded {
    /// The lines `eyelet view` prints about the file.
    #[must_use]
    pub fn describe(&self) -> String {
        let s = &self.summary;
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut out = format!(
            "loaded {} (scene {} of {}): {}, {}, {}, {}, {}, {}, {}\n",
            self.path.display(),
            self.scene,
            self.scenes,
            plural(s.nodes, "node", "nodes"),
            plural(s.meshes, "mesh", "meshes"),
            plural(s.primitives, "primitive", "primitives"),
            plural(s.triangles, "triangle", "triangles"),
            plural(s.materials, "material", "materials"),
            plural(s.textures, "texture", "textures"),
            plural(s.lights, "light", "lights"),
        );
        let ext = if self.extensions.is_empty() {
            "none".to_string()
        } else {
            self.extensions.join(", ")
        };
        out += &format!("extensions: {ext}\n");
        if let Some((lo, hi)) = self.bounds {
            out += &format!("bounds: {lo:.3} .. {hi:.3} m\n");
        }
        let p = self.head.position;
        out += &format!(
            "head at ({:.3}, {:.3}, {:.3}) m, looking at the bounds' centre\n",
            p.x, p.y, p.z
        );
        if self.default_lights {
            out += "no lights in the file: added a default rig (key and fill directional lights)\n";
        }
        out
    }
}

/// Loads `path`, spawns scene `scene` (the file's default when `None`) into `app`, frames it
/// with the head and adds the default light rig when the scene has no lights.
pub fn load_into(app: &mut App, path: &Path, scene: Option<usize>) -> Result<Loaded, Error> {
    let file = eyelet_gltf::load(path)?;
    let index = scene.unwrap_or(file.default_scene);
    let spawned = file.spawn_scene(app.world_mut(), index)?;
    let summary = file.summary(index);
    let bounds = file.bounds(index);
    let head = frame(&file, index, app);
    app.head_path(eyelet_xr::Path::still(head));
    let default_lights = summary.lights == 0;
    if default_lights {
        add_light_rig(app, head.orientation);
    }
    Ok(Loaded {
        path: path.to_path_buf(),
        scene: index,
        scenes: file.scenes.len(),
        summary,
        extensions: file.extensions_used.clone(),
        bounds,
        head,
        default_lights,
        spawned,
    })
}

/// The head pose that sees scene `scene`'s whole bounding sphere: on its +Z side, a little
/// above, at the distance where the narrowest half-angle of the eyes' fields of view holds
/// the sphere (plus 10 %). An empty scene keeps the rig's current head.
fn frame(file: &GltfScene, scene: usize, app: &mut App) -> Pose {
    let rig = app.rig_mut();
    let Some((lo, hi)) = file.bounds(scene) else {
        return rig.head.sample(0.0);
    };
    let center = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-3);
    let half = rig
        .fov
        .iter()
        .flat_map(|f| [-f.angle_left, f.angle_right, f.angle_up, -f.angle_down])
        .fold(std::f64::consts::FRAC_PI_2, f64::min)
        .clamp(0.1, 1.5);
    let distance = radius / half.sin() * 1.1 + rig.near;
    let dir = DVec3::new(0.0, 0.25, 1.0).normalize();
    let position = center + dir * distance;
    Pose::new(position, looking_at(center - position))
}

/// The rotation whose −Z is `forward` with +Y as close to up as possible.
fn looking_at(forward: DVec3) -> DQuat {
    let f = forward.normalize_or_zero();
    let right = f.cross(DVec3::Y).normalize_or_zero();
    if right == DVec3::ZERO {
        return DQuat::IDENTITY;
    }
    DQuat::from_mat3(&DMat3::from_cols(right, right.cross(f), -f)).normalize()
}

/// A key light from above-left of the head and a dimmer fill from the right, both turning
/// with the head's orientation.
fn add_light_rig(app: &mut App, head: DQuat) {
    for (dir, illuminance) in [
        (DVec3::new(-0.5, -0.7, -1.0), 2.5),
        (DVec3::new(0.8, -0.2, -0.6), 0.8),
    ] {
        let t = Transform::IDENTITY.with_rotation(head * looking_at(dir));
        app.world_mut().spawn((
            DirectionalLight {
                color: Vec3::ONE,
                illuminance,
            },
            t,
        ));
    }
}

/// `eyelet view`: loads and frames `path`, prints what it loaded, and runs as `args` say.
pub fn run(
    path: &Path,
    scene: Option<usize>,
    args: &RunArgs,
) -> Result<(Loaded, Vec<FrameStats>), Error> {
    let mut app = App::new();
    let loaded = load_into(&mut app, path, scene)?;
    print!("{}", loaded.describe());
    let report = app.run(args)?;
    let stats = report.stats;
    if let Some(last) = stats.last() {
        // A still frame left in its targets draws nothing: the draws are the last drawn one's.
        let drawn = stats.iter().rev().find(|s| !s.reused).unwrap_or(last);
        let reused = stats.iter().filter(|s| s.reused).count();
        println!(
            "{} frames to {} ({reused} still, left in their targets): {} draw calls, {} \
             instances, {} culled, {} lights, {} backend",
            report.rendered,
            args.out.display(),
            drawn.draw_calls,
            last.instances,
            last.culled,
            last.lights,
            last.backend
        );
    }
    Ok((loaded, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looking_at_turns_minus_z_onto_the_direction() {
        let d = DVec3::new(1.0, -0.5, -2.0);
        let q = looking_at(d);
        assert!((q * DVec3::NEG_Z - d.normalize()).length() < 1e-12);
        assert_eq!(looking_at(DVec3::Y), DQuat::IDENTITY);
    }
}
