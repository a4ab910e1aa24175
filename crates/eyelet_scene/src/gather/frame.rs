//! The gathered frame: what [`gather`](super::gather) writes and both renderers read (views,
//! lights, draw items and the change stamps a renderer uploads by).

use std::ops::Range;

use bevy_ecs::entity::Entity;
use bevy_ecs::resource::Resource;
use eyelet_shading::lighting::{f32 as l32, f64 as l64};
use eyelet_shading::{Fov, ShadingModel};
use glam::{DAffine3, DMat3, DMat4, DVec3, Mat4, Vec2, Vec3};

use crate::{GlobalTransform, Handle, Material, Mesh, Texture};

#[derive(Clone, Debug, PartialEq)]
pub struct GatheredView {
    /// The eye's world position (f64).
    pub position: DVec3,
    /// Its field of view.
    pub fov: Fov,
    /// Near plane distance (metres); the far plane is at infinity.
    pub near: f64,
    /// World to view space (f64).
    pub view_from_world: DMat4,
    /// View to clip space: reversed-Z, infinite far (f64).
    pub clip_from_view: DMat4,
    /// World to clip (f64), for the reference renderer.
    pub clip_from_world: DMat4,
    /// Render-origin-relative space to clip, composed in f64 and cast, for the GPU.
    pub clip_from_origin: Mat4,
    /// The eye's position relative to the render origin (f32), for the GPU's view vector.
    pub position_from_origin: Vec3,
    /// The [`HiddenArea`](crate::HiddenArea) of this eye as triangles in normalized device
    /// coordinates, three corners each: covered with depth at the near plane before the
    /// scene. Empty when the headset hides nothing.
    pub hidden: Vec<Vec2>,
}

/// Which merge pass an item is drawn in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DrawPass {
    /// Depth-tested and written, no blending.
    #[default]
    Opaque,
    /// Like opaque, with fragments below the cutoff discarded.
    Mask,
    /// Alpha-blended, drawn back to front after the others.
    Blend,
}

/// The structural features of a draw: what a pipeline depends on. Light kinds and counts
/// are data, not features.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DrawFeatures {
    /// The pass (from the material's alpha mode).
    pub pass: DrawPass,
    /// The lighting equations.
    pub model: ShadingModel,
    /// Whether a base-colour texture is sampled.
    pub textured: bool,
    /// Whether the mesh has vertex colours.
    pub vertex_colors: bool,
    /// Whether back faces are drawn.
    pub double_sided: bool,
    /// Whether the placement mirrors, so front faces wind clockwise.
    pub mirrored: bool,
    /// Whether a normal map is sampled (the material has one, the mesh UVs and tangents).
    pub normal_mapped: bool,
    /// Whether an occlusion map is sampled (the material has one, the mesh UVs).
    pub occlusion_mapped: bool,
    /// Whether an emissive texture is sampled (the material has one, the mesh UVs).
    pub emissive_mapped: bool,
}

/// The textures of a draw besides the base colour: those its features say are sampled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DrawMaps {
    /// The tangent-space normal map (linear).
    pub normal: Option<Handle<Texture>>,
    /// The occlusion map (linear, R).
    pub occlusion: Option<Handle<Texture>>,
    /// The emissive texture (sRGB).
    pub emissive: Option<Handle<Texture>>,
}

impl DrawMaps {
    /// Whether any map is sampled.
    #[must_use]
    pub fn any(&self) -> bool {
        self.normal.is_some() || self.occlusion.is_some() || self.emissive.is_some()
    }
}

/// One visible entity to draw.
///
/// Laid out for a moving scene: what gather and upload read and write of a moved entity's
/// item (the placement, the sort depth, the light list, the slot and the features) fills the
/// first two of its three cache lines, and what its mesh and material gave it the third,
/// which they leave untouched for an entity that only moved.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct DrawItem {
    /// Local to world (f64). Its normal matrix is [`normal_from_local`](Self::normal_from_local),
    /// computed where needed, not stored: the item stays small, and a moved item is cheap
    /// to bring up to date.
    pub world_from_local: DAffine3,
    /// Distance from the head to the item's bounds centre along the head's view direction
    /// (metres): sort key for near-to-far and back-to-front order. Exact every frame for
    /// blended items; for opaque and masked ones (where the order only helps early depth
    /// rejection) kept within [`DEPTH_SLACK`](crate::DEPTH_SLACK) and
    /// [`HEAD_SLACK`](crate::HEAD_SLACK) of exact, and after the head moved past that, made
    /// exact again within [`SWEEP_FRAMES`](crate::SWEEP_FRAMES) frames: a moving scene is not
    /// re-sorted every frame.
    pub view_depth: f64,
    /// The lights that shade the item (see [`light_lists`](crate::light_lists)): a range into
    /// [`GatheredFrame::light_indices`].
    pub lights: Range<u32>,
    /// Its [`InstanceSlot`](crate::InstanceSlots): stable while it keeps its mesh, whatever the
    /// query order or its visibility, so a renderer keeps its per-instance data there.
    pub slot: u32,
    /// What a pipeline needs to know.
    pub features: DrawFeatures,
    // (The third cache line.)
    /// The entity drawn.
    pub entity: Entity,
    /// Its mesh.
    pub mesh: Handle<Mesh>,
    /// Its material.
    pub material: Handle<Material>,
    /// The material's base-colour texture, if it has one and the mesh has UVs.
    pub texture: Option<Handle<Texture>>,
    /// The material's other maps that are sampled (see [`DrawFeatures`]).
    pub maps: DrawMaps,
    /// The alpha-mask cutoff (0 unless the pass is [`DrawPass::Mask`]).
    pub alpha_cutoff: f32,
}

impl DrawItem {
    /// Local to render-origin-relative space (f32), for the GPU: the translation is made
    /// relative to `origin` (the frame's [`GatheredFrame::render_origin`]) in f64, then
    /// cast, so placements far from the world origin keep their precision. Computed where
    /// needed, not stored: a renderer needs it only for items whose slot it rewrites.
    #[must_use]
    pub fn origin_from_local(&self, origin: DVec3) -> Mat4 {
        let mut m = self.world_from_local;
        m.translation -= origin;
        DMat4::from(m).as_mat4()
    }

    /// The normal matrix: the inverse-transpose of the linear part (f64), zero where the
    /// placement is singular: [`GlobalTransform::normal_matrix`] of the placement.
    #[must_use]
    pub fn normal_from_local(&self) -> DMat3 {
        GlobalTransform(self.world_from_local).normal_matrix()
    }
}

/// One light, in both precisions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatheredLight {
    /// The light's entity.
    pub entity: Entity,
    /// World space, f64: for the reference renderer.
    pub world: l64::Light,
    /// Relative to the render origin, f32: for the GPU.
    pub origin: l32::Light,
}

/// What changed since the previous gathered frame.
///
/// A renderer that skips uploads should compare [`FrameStamps`] instead: the flags say
/// what changed since the previous *gather*, so a frame gathered but never rendered (one a
/// headset skipped) would lose its changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameChanges {
    /// Some item's placement, bounds, mesh, material choice or visibility changed, an item
    /// came or went, a mesh or material asset changed, or the render origin moved.
    pub items: bool,
    /// The light list or the ambient term changed.
    pub lights: bool,
}

/// Stamps that take a new value with every gathered frame whose items (or lights) changed:
/// a renderer keeps the stamps it last uploaded and uploads again when they differ, however
/// many frames were gathered in between. Values are unique across worlds in a process, so a
/// renderer moved to another world's frames cannot mistake them for its own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStamps {
    /// New when [`FrameChanges::items`] is set.
    pub items: u64,
    /// New when the lights or the ambient term changed.
    pub lights: u64,
    /// New when the draw order may have changed: an item came, went, or changed its
    /// pass, features, mesh, texture or sort depth.
    pub order: u64,
    /// New when some item's light list may have changed: its contents, or an item came or
    /// went (a renderer that specialises draws by their light lists checks them again).
    pub light_lists: u64,
    /// New when some item's material or alpha cutoff may have changed, or an item came: a
    /// renderer that keeps material numbers by slot need not compare them for an item that
    /// only moved while this stamp stands.
    pub item_materials: u64,
    /// The stamp of the last time every item was rebuilt: every entry of
    /// [`GatheredFrame::item_stamps`] is at least this, and a renderer that last uploaded
    /// another base (another world's frames, or before a rebuild) compares every item.
    pub base: u64,
}

/// A process-wide counter behind [`FrameStamps`] (0 is never handed out).
pub(super) fn next_stamp() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The backend-neutral description of one frame: written by [`gather`](crate::gather), read by both
/// renderers with the asset stores.
#[derive(Resource, Clone, Debug, Default)]
pub struct GatheredFrame {
    /// Left and right eye.
    pub views: Vec<GatheredView>,
    /// The render origin the f32 placements are relative to.
    pub render_origin: DVec3,
    /// `La`: ambient colour times intensity (linear).
    pub ambient: DVec3,
    /// The exposure scale before the clamp to [0, 1].
    pub exposure: f64,
    /// All lights, ordered by kind (directional, point, spot), then by entity: a stable
    /// order.
    pub lights: Vec<GatheredLight>,
    /// The visible draw items, in no particular order (kept between frames, updated where
    /// something changed; the renderers follow [`DrawOrder`](crate::DrawOrder)).
    pub items: Vec<DrawItem>,
    /// For each item, the [`FrameStamps::items`] of the frame its contents (or the item at
    /// its position, when another was removed) last changed in: a renderer that uploaded
    /// stamp `s` rewrites only the items stamped after `s`.
    /// Empty in a hand-built frame, which a renderer then treats as all changed.
    pub item_stamps: Vec<u64>,
    /// One past the highest [`DrawItem::slot`] in use (hidden entities hold slots too): the
    /// length of a per-slot buffer.
    pub slots: u32,
    /// The items' light lists, concatenated.
    pub light_indices: Vec<u32>,
    /// Entities with a mesh that were not gathered (hidden or outside both frusta).
    pub culled: u32,
    /// Light-list entries left out by [`MaxLightsPerItem`](crate::MaxLightsPerItem): lights that reach an item but
    /// are among its least significant.
    pub lights_cut: u32,
    /// What changed since the previous frame.
    pub changes: FrameChanges,
    /// Change counters, for renderers that may not see every gathered frame.
    pub stamps: FrameStamps,
}

impl GatheredFrame {
    /// The indices into [`lights`](Self::lights) that reach `item`. An item whose range
    /// does not lie in this frame's list (a hand-built item) has none.
    #[must_use]
    pub fn lights_of(&self, item: &DrawItem) -> &[u32] {
        self.light_indices
            .get(item.lights.start as usize..item.lights.end as usize)
            .unwrap_or(&[])
    }

    /// Whether every view's clip z is one constant: the third row of its `clip_from_origin`
    /// is `(0, 0, 0, c)`, as gather's infinite reversed-Z projection makes it (its depth
    /// is then `c / w`). A renderer may then read `c` alone; a hand-built view with another
    /// projection says no.
    #[must_use]
    pub fn constant_clip_z(&self) -> bool {
        self.views.iter().all(|v| {
            let row = v.clip_from_origin.row(2);
            row.x == 0.0 && row.y == 0.0 && row.z == 0.0
        })
    }
}
