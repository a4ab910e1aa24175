//! The [`App`]: a scene (a bevy_ecs `World` with the scene resources), the user's systems,
//! and the headset that drives it, run in one of the [`RunArgs`] modes.
//!
//! An example is its scene set-up plus `App::run`; everything between (the headset, the
//! renderer, the files written) lives here and in eyelet_xr.

use std::path::PathBuf;

use bevy_ecs::schedule::{IntoScheduleConfigs, Schedule};
use bevy_ecs::system::ScheduleSystem;
use bevy_ecs::world::World;
use eyelet_render::{FrameStats, GpuContext};
use eyelet_scene::{
    Assets, Handle, Material, Mesh, Texture, add_scene_systems, init_scene, recenter_render_origin,
};
use eyelet_xr::{FrameTime, Haptics, Input, MockHeadset, MockRig, Path};

use crate::Error;

/// The command-line flags every eyelet example shares (flatten them into a clap parser).
#[derive(clap::Args, Clone, Debug, PartialEq, Eq)]
pub struct RunArgs {
    /// How to run: `headless` (the mock headset, images to --out) is the only mode so far.
    #[arg(long, default_value = "headless")]
    pub mode: String,
    /// How many frames to render.
    #[arg(long, default_value_t = 90)]
    pub frames: u64,
    /// Where headless runs write `frame_NNNN_{left,right}.png` and `stats.json`.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Pixels per eye: `N` (square) or `WxH`.
    #[arg(long, default_value = "256", value_parser = parse_size)]
    pub size: (u32, u32),
}

/// Parses `N` or `WxH` into a non-zero pixel size.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let num = |t: &str| match t.trim().parse::<u32>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!(
            "size '{s}' must be N or WxH with positive integers"
        )),
    };
    match s.split_once(['x', 'X']) {
        Some((w, h)) => Ok((num(w)?, num(h)?)),
        None => num(s).map(|n| (n, n)),
    }
}

/// A scene and the systems that animate it, ready to run with a headset.
///
/// ```no_run
/// use eyelet::prelude::*;
/// let mut app = App::new();
/// let mesh = app.add_mesh(Mesh::uv_sphere(0.5, 32, 16))?;
/// let material = app.add_material(Material::default())?;
/// app.world_mut().spawn((Mesh3d(mesh), Material3d(material), Transform::from_xyz(0.0, 1.6, -3.0)));
/// app.run_headless(3, (64, 64), "out".as_ref())?;
/// # Ok::<(), eyelet::Error>(())
/// ```
pub struct App {
    world: World,
    schedule: Schedule,
    rig: MockRig,
}

impl Default for App {
    fn default() -> Self {
        Self::new()
    }
}

impl App {
    /// An empty scene: the scene resources at their defaults, the scene systems scheduled,
    /// a mock headset standing still at eye height.
    #[must_use]
    pub fn new() -> Self {
        let mut world = World::new();
        init_scene(&mut world);
        world.init_resource::<Input>();
        world.init_resource::<Haptics>();
        world.init_resource::<FrameTime>();
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        Self {
            world,
            schedule,
            rig: MockRig::default(),
        }
    }

    /// The scene.
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The scene, to spawn entities and set resources (`AmbientLight`, `Exposure`).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Adds systems that run every frame after the headset has written the frame's views,
    /// hands and time, and before the scene systems (transforms, bounds, culling, gather).
    pub fn add_systems<M>(
        &mut self,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        // recenter_render_origin is the first scene system: everything after it follows.
        self.schedule
            .add_systems(systems.before(recenter_render_origin));
        self
    }

    /// Stores a mesh and returns its handle.
    pub fn add_mesh(&mut self, mesh: Mesh) -> Result<Handle<Mesh>, Error> {
        Ok(self.world.resource_mut::<Assets<Mesh>>().insert(mesh)?)
    }

    /// Stores a material and returns its handle.
    pub fn add_material(&mut self, material: Material) -> Result<Handle<Material>, Error> {
        Ok(self
            .world
            .resource_mut::<Assets<Material>>()
            .insert(material)?)
    }

    /// Stores a texture and returns its handle.
    pub fn add_texture(&mut self, texture: Texture) -> Result<Handle<Texture>, Error> {
        Ok(self
            .world
            .resource_mut::<Assets<Texture>>()
            .insert(texture)?)
    }

    /// The mock headset's script (head and hand paths, IPD, fields of view, clock).
    pub fn rig_mut(&mut self) -> &mut MockRig {
        &mut self.rig
    }

    /// Moves the mock headset's head along `path` (world space).
    pub fn head_path(&mut self, path: Path) -> &mut Self {
        self.rig.head = path;
        self
    }

    /// Runs as `args` say. Only `--mode headless` exists so far; any other mode is
    /// [`Error::UnsupportedMode`].
    pub fn run(&mut self, args: &RunArgs) -> Result<Vec<FrameStats>, Error> {
        install_log();
        match args.mode.as_str() {
            "headless" => self.run_headless(args.frames, args.size, &args.out),
            other => Err(Error::UnsupportedMode(other.to_string())),
        }
    }

    /// Renders `frames` frames with the mock headset at `size` pixels per eye on a headless
    /// GPU context and writes them to `out` (see [`eyelet_xr::headless`]). After each frame
    /// the world holds that frame's [`FrameStats`] as a resource, for systems of the next.
    pub fn run_headless(
        &mut self,
        frames: u64,
        size: (u32, u32),
        out: &std::path::Path,
    ) -> Result<Vec<FrameStats>, Error> {
        let gpu = GpuContext::headless()?;
        self.run_headless_on(&gpu, frames, size, out)
    }

    /// [`run_headless`](Self::run_headless) on a GPU context the caller made (tests share
    /// one per process).
    pub fn run_headless_on(
        &mut self,
        gpu: &GpuContext,
        frames: u64,
        size: (u32, u32),
        out: &std::path::Path,
    ) -> Result<Vec<FrameStats>, Error> {
        let mut headset = MockHeadset::new(gpu, self.rig.clone(), size.0, size.1)?;
        Ok(eyelet_xr::headless::run(
            gpu,
            &mut self.world,
            &mut self.schedule,
            &mut headset,
            frames,
            out,
        )?)
    }
}

/// Prints the engine's warnings (a skipped light, a light cut from a crowded item) on
/// stderr, filtered by `RUST_LOG` (default `warn`), unless the program installed its own
/// `tracing` subscriber first.
pub fn install_log() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn size_parses_square_and_rectangular_and_refuses_zero() {
        assert_eq!(parse_size("256"), Ok((256, 256)));
        assert_eq!(parse_size("320x200"), Ok((320, 200)));
        assert!(parse_size("0").is_err());
        assert!(parse_size("12xq").is_err());
    }
}
