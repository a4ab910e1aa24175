//! eyelet's scene model, which needs no GPU: placement and hierarchy, mesh / material /
//! texture assets, lights, bounds and stereo culling, and [`gather`], the backend-neutral
//! description of a frame that the reference and the GPU renderer both consume.
//!
//! A frame's scene systems run in this order ([`add_scene_systems`]):
//! [`recenter_render_origin`], [`propagate_transforms`], [`update_bounds`], [`cull`],
//! [`gather`]; the time each took lands in [`SceneTimings`].
//!
//! ```
//! use bevy_ecs::prelude::*;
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
//! assert_eq!(world.resource::<GatheredFrame>().items.len(), 1);
//! ```

mod assets;
mod bounds;
mod changed;
mod cull;
mod gather;
mod hidden_area;
mod in_use;
mod light;
pub mod light_lists;
mod material;
mod mesh;
pub mod mipmap;
mod occluder;
pub mod occlusion;
mod order;
mod propagate;
mod slots;
mod tangent;
mod texture;
mod timing;
mod transform;
mod validate;
mod view;

pub use assets::{Asset, Assets, Handle, SceneAssets};
pub use bounds::{WorldBounds, update_bounds};
pub use cull::{Frustum, ViewVisibility, Visibility, cull};
pub use eyelet_shading::{Fov, LightKind, LightingRate, ShadingModel};
pub use gather::{
    DEPTH_SLACK, DrawFeatures, DrawItem, DrawMaps, DrawPass, FrameChanges, FrameStamps,
    GatherMemory, GatheredFrame, GatheredLight, GatheredView, HEAD_SLACK, SWEEP_FRAMES, TURN_SLACK,
    gather,
};
pub use hidden_area::{HiddenArea, HiddenAreaError, HiddenMesh};
pub use in_use::{remove_material, remove_mesh, remove_texture};
pub use light::{AmbientLight, DirectionalLight, Exposure, InvalidLight, PointLight, SpotLight};
pub use light_lists::{MaxLightsPerItem, reaches};
pub use material::{AlphaMode, Material, Material3d};
pub use mesh::{Aabb, Mesh, Mesh3d};
pub use mipmap::{generate_mipmaps, mip_level_count, mip_size};
pub use occluder::{OccluderShape, occluder_shape};
pub use occlusion::{OcclusionBuffer, OcclusionCulling, OcclusionStats};
pub use order::{DrawOrder, DrawRun, same_draw};
pub use propagate::propagate_transforms;
pub use slots::InstanceSlots;
pub use tangent::generate_tangents;
pub use texture::{FilterMode, MipLevel, Sampler, Texture, TextureEncoding, WrapMode};
pub use timing::SceneTimings;
pub use transform::{GlobalTransform, Transform};
pub use validate::{FrameError, InvalidView};
pub use view::{Eye, EyeView, RenderOrigin, StereoView, recenter_render_origin};

use bevy_ecs::schedule::{IntoScheduleConfigs, Schedule};
use bevy_ecs::world::World;

/// Why an asset was refused. The store is left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssetError {
    /// A mesh's arrays do not fit together or hold non-finite numbers.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A material number is out of range.
    #[error("invalid material: {0}")]
    InvalidMaterial(String),
    /// A texture's size and bytes do not match.
    #[error("invalid texture: {0}")]
    InvalidTexture(String),
    /// The handle does not name a live asset.
    #[error("no such {kind}: the handle was removed or belongs to another store")]
    UnknownHandle {
        /// The store's asset kind.
        kind: &'static str,
    },
    /// The asset is still used: removing it would make what uses it vanish.
    #[error("the {kind} is still used by {users} {by}: change or remove them first")]
    InUse {
        /// The asset kind.
        kind: &'static str,
        /// How many use it.
        users: usize,
        /// What uses it (`"entities"`, `"materials"`).
        by: &'static str,
    },
}

/// Inserts the resources the scene systems read, each at its default unless already there.
pub fn init_scene(world: &mut World) {
    world.init_resource::<Assets<Mesh>>();
    world.init_resource::<Assets<Material>>();
    world.init_resource::<Assets<Texture>>();
    world.init_resource::<AmbientLight>();
    world.init_resource::<Exposure>();
    world.init_resource::<StereoView>();
    world.init_resource::<HiddenArea>();
    world.init_resource::<RenderOrigin>();
    world.init_resource::<GatheredFrame>();
    world.init_resource::<InstanceSlots>();
    world.init_resource::<MaxLightsPerItem>();
    world.init_resource::<SceneTimings>();
    world.init_resource::<OcclusionCulling>();
    world.init_resource::<OcclusionStats>();
}

/// Adds the scene systems to `schedule`, in frame order, each followed by a lap of the
/// clock that writes its time into [`SceneTimings`].
pub fn add_scene_systems(schedule: &mut Schedule) {
    use timing::{start_scene_timing, time_bounds, time_cull, time_gather, time_propagate};
    schedule.add_systems(
        (
            recenter_render_origin,
            start_scene_timing,
            propagate_transforms,
            time_propagate,
            update_bounds,
            time_bounds,
            cull,
            time_cull,
            gather,
            time_gather,
        )
            .chain(),
    );
}
