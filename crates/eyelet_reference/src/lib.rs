//! eyelet's CPU reference rasterizer: renders a
//! [`GatheredFrame`](eyelet_scene::GatheredFrame) in f64, following the GPU's
//! rules (wgpu on D3D / Vulkan) step by step, so that the GPU renderer's output can be
//! checked against it pixel by pixel. It is the oracle: it is written to be exact and easy
//! to read, not fast.
//!
//! One module per pipeline stage, in frame order:
//!
//! | stage | module | what it does |
//! |---|---|---|
//! | order | `order.rs` | opaque and mask items, then blended ones back to front |
//! | vertex | `vertex.rs` | local → world → clip in f64, normals by the normal matrix |
//! | clip | `clip.rs` | cuts triangles to `0 ≤ z ≤ w` (the near plane) before any divide |
//! | raster | `raster.rs` | viewport, facing, edge functions with the top-left fill rule |
//! | interpolate | `interpolate.rs` | affine depth, perspective-correct varyings |
//! | shade | `shade.rs` | texture × vertex colour × material, `lighting::f64`, exposure (per vertex: the vertex stage lights, `shade.rs` recombines) |
//! | sample | [`sample`] | glTF wrap modes, nearest / bilinear on sRGB-decoded texels |
//! | merge | `merge.rs` | reversed-Z depth test (`Greater`), over-blending |
//! | image | [`image`], [`srgb`] | the eye images: linear, sRGB8, coverage |
//!
//! Each stage's module documents the GPU rule it follows and why; the stages are private so
//! the public API stays [`render`], [`render_view`] and the types they use.
//!
//! Known, documented differences from a GPU (they are why comparisons leave out edge pixels
//! and use tolerances): vertices are not snapped to a subpixel grid, depth is f64 rather than
//! `Depth32Float`, blending reads the f64 stored colour rather than the 8-bit one, and
//! texture sampling always uses `mag_filter` (no derivatives; see [`sample`]).
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use eyelet_reference::{RenderSettings, SceneAssets, render};
//! use eyelet_scene::*;
//!
//! let mut world = World::new();
//! init_scene(&mut world);
//! let mesh = world.resource_mut::<Assets<Mesh>>().insert(Mesh::cube(1.0)).unwrap();
//! let material = world.resource_mut::<Assets<Material>>().insert(Material::default()).unwrap();
//! world.spawn((Mesh3d(mesh), Material3d(material), Transform::from_xyz(0.0, 1.6, -3.0)));
//! let mut schedule = Schedule::default();
//! add_scene_systems(&mut schedule);
//! schedule.run(&mut world);
//!
//! let assets = SceneAssets::from_world(&world).expect("init_scene inserted the stores");
//! let settings = RenderSettings::new(64, 64);
//! let [left, right] = render(world.resource::<GatheredFrame>(), &assets, &settings).unwrap();
//! assert!(left.coverage.iter().any(|c| c.is_covered()));
//! assert_eq!(right.to_rgba8_bytes().len(), 64 * 64 * 4);
//! ```

mod clip;
mod error;
mod hidden;
pub mod image;
mod interpolate;
mod merge;
mod order;
mod raster;
mod render;
pub mod sample;
mod shade;
pub use eyelet_shading::srgb;
mod vertex;

pub use error::{MAX_DIMENSION, ReferenceError};
pub use image::{Coverage, EyeImage};
pub use render::{render, render_view};

/// The three asset stores a frame's handles point into, borrowed; built with
/// `SceneAssets::from_world` (`None` when `init_scene` has not inserted them).
///
/// This is `eyelet_scene`'s type, re-exported, so one value serves both renderers.
pub use eyelet_scene::SceneAssets;

use eyelet_shading::LightingRate;
use glam::DVec4;

/// The image the reference renders into, per eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Width in pixels (1 to [`MAX_DIMENSION`]).
    pub width: u32,
    /// Height in pixels (1 to [`MAX_DIMENSION`]).
    pub height: u32,
    /// The linear RGBA the target is cleared to; clamped to [0, 1] as a `Unorm` target
    /// stores it, and refused if not finite.
    pub clear_color: DVec4,
    /// Sample textures through their mipmap chain (the default); `false` samples level 0
    /// only, as the GPU renderer's `RendererSettings::mipmaps = false` does.
    pub mipmaps: bool,
    /// Per-pixel or per-vertex (Gouraud) lighting, as the GPU renderer's setting of the
    /// same name: per vertex, each vertex is lit in f64 and the [`VertexLight`] sums are
    /// interpolated perspective-correctly, as the GPU interpolates its varyings.
    ///
    /// [`VertexLight`]: eyelet_shading::lighting::f64::VertexLight
    pub lighting: LightingRate,
}

impl RenderSettings {
    /// A `width × height` image cleared to opaque black.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            clear_color: DVec4::new(0.0, 0.0, 0.0, 1.0),
            mipmaps: true,
            lighting: LightingRate::PerPixel,
        }
    }
}
