//! The [`App`]: a scene (a bevy_ecs `World` with the scene resources), the user's systems,
//! and the headset that drives it, run in one of the [`RunArgs`] modes.
//!
//! An example is its scene set-up plus `App::run`; everything between (the headset, the
//! renderer, the files written) lives here and in eyelet_xr.

use bevy_ecs::schedule::{IntoScheduleConfigs, Schedule};
use bevy_ecs::system::ScheduleSystem;
use bevy_ecs::world::World;
use eyelet_render::RendererSettings;
use eyelet_render::{FrameStats, GpuContext};
use eyelet_scene::{
    Assets, Handle, Material, Mesh, Texture, add_scene_systems, init_scene, recenter_render_origin,
};
use eyelet_xr::desktop::{
    Desktop, DesktopOptions, FlatscreenHeadset, FlatscreenSettings, ViewMode, run_flatscreen,
    run_mirror,
};
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
use eyelet_xr::{
    FrameLoop, FrameTime, Haptics, Headset, Input, MockHeadset, MockRig, Path, Recorder, Recording,
    Step, TrackingOrigin, XrError,
};

use crate::Error;
use crate::runner::{Mode, RunArgs, display, say};

/// What an [`App::run`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunReport {
    /// Frames rendered.
    pub rendered: u64,
    /// Their statistics: every frame's in a run of a bounded `--frames`, the last one's in a
    /// window or a run until the session ends (those keep no history).
    pub stats: Vec<FrameStats>,
}

impl RunReport {
    fn all(stats: Vec<FrameStats>) -> Self {
        Self {
            rendered: stats.len() as u64,
            stats,
        }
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
    renderer: RendererSettings,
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
        world.init_resource::<TrackingOrigin>();
        world.init_resource::<FrameTime>();
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        Self {
            world,
            schedule,
            rig: MockRig::default(),
            renderer: RendererSettings::default(),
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

    /// Loads a glTF 2.0 file (`.gltf` or `.glb`) and spawns its default scene in one call:
    /// its meshes, materials and textures go into the stores, its nodes become entities
    /// under one root (move the root to move the model), its lights become light entities.
    /// All or nothing: on an error (naming the file and what was wrong) the scene is as it
    /// was.
    ///
    /// ```no_run
    /// # let mut app = eyelet::App::new();
    /// let duck = app.spawn_gltf("assets/Duck.glb")?;
    /// app.world_mut().entity_mut(duck.root).insert(eyelet::scene::Transform::from_xyz(0.0, 0.0, -2.0));
    /// # Ok::<(), eyelet::Error>(())
    /// ```
    pub fn spawn_gltf(
        &mut self,
        path: impl AsRef<std::path::Path>,
    ) -> Result<eyelet_gltf::SpawnedScene, Error> {
        let file = eyelet_gltf::load(path.as_ref())?;
        Ok(file.spawn(&mut self.world)?)
    }

    /// Stores a texture and returns its handle.
    pub fn add_texture(&mut self, texture: Texture) -> Result<Handle<Texture>, Error> {
        Ok(self
            .world
            .resource_mut::<Assets<Texture>>()
            .insert(texture)?)
    }

    /// The renderer's settings for every mode.
    #[must_use]
    pub fn renderer_settings(&self) -> &RendererSettings {
        &self.renderer
    }

    /// Applies a speed-against-accuracy [`Preset`](eyelet_render::Preset): its renderer
    /// settings (lighting rate, MSAA) and its per-item light cap
    /// ([`MaxLightsPerItem`](eyelet_scene::MaxLightsPerItem)); the clear colour and stereo
    /// mode stay. `Preset::Balanced` is what a new app has.
    pub fn preset(&mut self, preset: eyelet_render::Preset) -> &mut Self {
        preset.apply(&mut self.renderer);
        self.world.insert_resource(preset.max_lights_per_item());
        self
    }

    /// The renderer's settings for every mode (MSAA, the clear colour, stereo mode).
    pub fn renderer_settings_mut(&mut self) -> &mut RendererSettings {
        &mut self.renderer
    }

    /// Sets the colour where nothing is drawn (the sky), linear RGBA.
    pub fn clear_color(&mut self, color: glam::DVec4) -> &mut Self {
        self.renderer.clear_color = color;
        self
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

    /// Runs as `args` say (see [`RunArgs`]): on an OpenXR headset, in a desktop window or
    /// headless with the mock headset; `--mode auto` takes the first that is there and says
    /// why in one line per choice. Returns the statistics of the frames rendered.
    pub fn run(&mut self, args: &RunArgs) -> Result<RunReport, Error> {
        install_log();
        if let Some(preset) = args.preset {
            self.preset(preset);
        }
        match args.mode {
            Mode::Headless => self.run_headless_args(args),
            Mode::Xr => self.run_xr(args),
            Mode::Desktop => self.run_desktop(args),
            Mode::Auto if args.replay.is_some() => {
                say("mode auto: --replay given, so replaying it headless");
                self.run_headless_args(args)
            }
            Mode::Auto => {
                match self.run_xr(args) {
                    Err(Error::XrUnavailable(why)) => {
                        say(&format!(
                            "mode auto: no OpenXR headset ({why}); trying a desktop window"
                        ));
                    }
                    done => return done,
                }
                match display() {
                    Ok(display) => {
                        say(&format!("mode auto: opening a desktop window on {display}"));
                        self.run_desktop(args)
                    }
                    Err(why) => {
                        say(&format!(
                            "mode auto: {why}, so running the mock headset headless into {}",
                            args.out.display()
                        ));
                        self.run_headless_args(args)
                    }
                }
            }
        }
    }

    /// `--mode headless`: the mock headset (or `--replay`), images and stats into `--out`,
    /// recorded with `--record`.
    fn run_headless_args(&mut self, args: &RunArgs) -> Result<RunReport, Error> {
        if args.frames == 0 && args.replay.is_none() {
            return Err(Error::Args(
                "--frames 0 (until closed) needs a window or a headset; a headless run needs a \
                 frame count or a --replay"
                    .into(),
            ));
        }
        let gpu = GpuContext::headless()?;
        let mut headset = match &args.replay {
            Some(path) => MockHeadset::replay(&gpu, Recording::read(path)?)?,
            None => {
                let (w, h) = args.eye_size();
                MockHeadset::new(&gpu, self.rig.clone(), w, h)?
            }
        };
        let mut frame_loop = FrameLoop::new(&gpu, self.renderer);
        if let Some(path) = &args.record {
            let t = headset.eye_targets();
            frame_loop.record(Recorder::create(path, (t.width, t.height))?);
        }
        Ok(RunReport::all(eyelet_xr::headless::run_loop(
            &mut frame_loop,
            &mut self.world,
            &mut self.schedule,
            &mut headset,
            args.frames,
            &args.out,
        )?))
    }

    /// `--mode xr`: an OpenXR headset, until `--frames` frames were rendered (then the app
    /// asks the runtime to end the session and runs until it has) or the session ends.
    /// [`Error::XrUnavailable`] when there is no loader, runtime or headset.
    fn run_xr(&mut self, args: &RunArgs) -> Result<RunReport, Error> {
        let settings = OpenXrSettings {
            eye_size: args.size,
            ..OpenXrSettings::default()
        };
        let mut headset = OpenXrHeadset::new(&settings).map_err(|e| match e {
            XrError::NoOpenXrLoader | XrError::NoOpenXrRuntime | XrError::OpenXrUnsupported(_) => {
                Error::XrUnavailable(e.to_string())
            }
            e => e.into(),
        })?;
        let (w, h) = headset.eye_size();
        say(&format!("mode xr: {} at {w}x{h} per eye", headset.name()));
        let gpu = headset.gpu().clone();
        let mut frame_loop = FrameLoop::new(&gpu, self.renderer);
        if let Some(path) = &args.record {
            frame_loop.record(Recorder::create(path, (w, h))?);
        }
        // A window mirrors the headset where there is a display; without one, or if it
        // cannot open, the headset runs alone.
        let mirror = match display() {
            Ok(_) => Desktop::new()
                .inspect_err(|e| say(&format!("mode xr: no mirror window ({e})")))
                .ok(),
            Err(_) => None,
        };
        let report = match mirror {
            Some(mut desktop) => {
                say("mode xr: mirroring the eyes in a window (Tab: left, right, both)");
                let run = run_mirror(
                    &mut desktop,
                    &mut frame_loop,
                    &mut self.world,
                    &mut self.schedule,
                    &mut headset,
                    &Self::desktop_options(args),
                    |h| h.request_exit().map(|()| true),
                )?;
                RunReport {
                    rendered: run.rendered,
                    stats: run.last.into_iter().collect(),
                }
            }
            None => self.xr_frames(&mut frame_loop, &mut headset, args.frames)?,
        };
        if let Some(recorder) = frame_loop.take_recorder() {
            recorder.finish()?;
        }
        Ok(report)
    }

    /// Steps the headset until `frames` frames were rendered (then asks the runtime to end
    /// the session) and the session has ended. Keeps every frame's statistics when the
    /// count is bounded, the last one's when it runs until the session ends.
    fn xr_frames(
        &mut self,
        frame_loop: &mut FrameLoop,
        headset: &mut OpenXrHeadset,
        frames: u64,
    ) -> Result<RunReport, Error> {
        let mut all = Vec::new();
        let mut rendered = 0;
        let mut exiting = false;
        loop {
            match frame_loop.step(&mut self.world, &mut self.schedule, headset, None)? {
                Step::Exit => break,
                Step::Skipped(_) => {}
                Step::Rendered(stats) => {
                    rendered += 1;
                    if frames == 0 {
                        all.clear();
                    }
                    all.push(stats);
                }
            }
            if !exiting && frames > 0 && rendered >= frames {
                // Frames go on until the runtime has stopped the session.
                headset.request_exit()?;
                exiting = true;
            }
        }
        Ok(RunReport {
            rendered,
            stats: all,
        })
    }

    /// `--mode desktop`: the flatscreen window (keyboard and mouse drive the head and the
    /// right hand), until it is closed or `--frames` frames were rendered. Returns the last
    /// frame's statistics (a run until closed keeps no history).
    fn run_desktop(&mut self, args: &RunArgs) -> Result<RunReport, Error> {
        display().map_err(Error::DesktopUnavailable)?;
        let mut desktop = Desktop::new().map_err(|e| match e {
            XrError::NoDisplay(why) => Error::DesktopUnavailable(why),
            e => e.into(),
        })?;
        let gpu = desktop.gpu_context()?;
        let (width, height) = args.eye_size();
        let mut headset = FlatscreenHeadset::new(
            &gpu,
            FlatscreenSettings {
                width,
                height,
                start: self.rig.head.sample(0.0),
                ..FlatscreenSettings::default()
            },
        )?;
        let mut frame_loop = FrameLoop::new(&gpu, self.renderer);
        if let Some(path) = &args.record {
            frame_loop.record(Recorder::create(path, (width, height))?);
        }
        let run = run_flatscreen(
            &mut desktop,
            &mut frame_loop,
            &mut self.world,
            &mut self.schedule,
            &mut headset,
            &Self::desktop_options(args),
        )?;
        if let Some(recorder) = frame_loop.take_recorder() {
            recorder.finish()?;
        }
        say(&format!(
            "mode desktop: {} frames rendered, {:?}",
            run.rendered, run.end
        ));
        Ok(RunReport {
            rendered: run.rendered,
            stats: run.last.into_iter().collect(),
        })
    }

    fn desktop_options(args: &RunArgs) -> DesktopOptions {
        DesktopOptions {
            title: "eyelet".into(),
            view: ViewMode::Both,
            frames: args.frames,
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
        let mut frame_loop = FrameLoop::new(gpu, self.renderer);
        Ok(eyelet_xr::headless::run_loop(
            &mut frame_loop,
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
