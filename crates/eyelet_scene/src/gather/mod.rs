//! Gather: the backend-neutral description of one frame, which both renderers consume.
//!
//! The [`gather`] system turns the visible entities into [`DrawItem`]s, the lights into
//! [`GatheredLight`]s and the headset's eyes into [`GatheredView`]s. Every placement is given
//! twice: in f64 world space for the reference renderer, and in f32 relative to the
//! [`RenderOrigin`] for the GPU, composed in f64 before the cast.

mod items;

use std::ops::Range;

use bevy_ecs::entity::Entity;
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{Changed, Or, With};
use bevy_ecs::resource::Resource;
use bevy_ecs::system::{Local, Query, Res, ResMut};
use bevy_ecs::world::Ref;
use eyelet_shading::lighting::{f32 as l32, f64 as l64};
use eyelet_shading::projection::reverse_z_infinite;
use eyelet_shading::{Fov, LightKind, ShadingModel};
use glam::{DAffine3, DMat3, DMat4, DVec3, Mat4, Vec2, Vec3};

pub use items::{DEPTH_SLACK, HEAD_SLACK, TURN_SLACK};

use crate::changed::Rows;
use crate::light::RefusedLights;
use crate::{
    AmbientLight, Assets, DirectionalLight, Exposure, GlobalTransform, Handle, HiddenArea,
    InstanceSlots, Material, Material3d, MaxLightsPerItem, Mesh, Mesh3d, PointLight, RenderOrigin,
    SpotLight, StereoView, Texture, ViewVisibility, WorldBounds,
};

/// One eye's view of the frame.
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
#[derive(Clone, Debug, PartialEq)]
pub struct DrawItem {
    /// The entity drawn.
    pub entity: Entity,
    /// Its [`InstanceSlot`](InstanceSlots): stable while it keeps its mesh, whatever the
    /// query order or its visibility, so a renderer keeps its per-instance data there.
    pub slot: u32,
    /// Its mesh.
    pub mesh: Handle<Mesh>,
    /// Its material.
    pub material: Handle<Material>,
    /// The material's base-colour texture, if it has one and the mesh has UVs.
    pub texture: Option<Handle<Texture>>,
    /// The material's other maps that are sampled (see [`DrawFeatures`]).
    pub maps: DrawMaps,
    /// What a pipeline needs to know.
    pub features: DrawFeatures,
    /// The alpha-mask cutoff (0 unless the pass is [`DrawPass::Mask`]).
    pub alpha_cutoff: f32,
    /// Local to world (f64). Its normal matrix is [`normal_from_local`](Self::normal_from_local),
    /// computed where needed, not stored: the item stays small, and a moved item is cheap
    /// to bring up to date.
    pub world_from_local: DAffine3,
    /// Distance from the head to the item's bounds centre along the head's view direction
    /// (metres): sort key for near-to-far and back-to-front order. Exact every frame for
    /// blended items; for opaque and masked ones (where the order only helps early depth
    /// rejection) kept within [`DEPTH_SLACK`] and [`HEAD_SLACK`] of exact, so a moving scene
    /// is not re-sorted every frame.
    pub view_depth: f64,
    /// The lights that shade the item (see [`light_lists`](crate::light_lists)): a range into
    /// [`GatheredFrame::light_indices`].
    pub lights: Range<u32>,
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
fn next_stamp() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The backend-neutral description of one frame: written by [`gather`], read by both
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
    /// Light-list entries left out by [`MaxLightsPerItem`]: lights that reach an item but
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
}

fn gathered_view(
    eye: &crate::EyeView,
    hidden: Vec<Vec2>,
    near: f64,
    origin: DVec3,
) -> GatheredView {
    let view_from_world = DMat4::from(eye.world_from_view().inverse());
    let clip_from_view = reverse_z_infinite(&eye.fov, near);
    let clip_from_world = clip_from_view * view_from_world;
    let clip_from_origin = (clip_from_world * DMat4::from_translation(origin)).as_mat4();
    GatheredView {
        position: eye.position,
        fov: eye.fov,
        near,
        view_from_world,
        clip_from_view,
        clip_from_world,
        clip_from_origin,
        position_from_origin: (eye.position - origin).as_vec3(),
        hidden,
    }
}

fn light(
    kind: LightKind,
    color: Vec3,
    intensity: f32,
    range: Option<f32>,
    cones: (f32, f32),
    at: &GlobalTransform,
) -> l64::Light {
    let (inner, outer) = cones;
    l64::Light {
        kind,
        radiance: color.as_dvec3() * intensity as f64,
        position: at.translation(),
        direction: at.forward(),
        range: range.map_or(f64::INFINITY, |r| r as f64),
        cos_inner: (inner as f64).cos(),
        cos_outer: (outer as f64).cos(),
    }
}

fn relative(light: &l64::Light, origin: DVec3) -> l32::Light {
    l32::Light {
        kind: light.kind,
        radiance: light.radiance.as_vec3(),
        position: (light.position - origin).as_vec3(),
        direction: light.direction.as_vec3(),
        range: light.range as f32,
        cos_inner: light.cos_inner as f32,
        cos_outer: light.cos_outer as f32,
    }
}

/// The light queries of [`gather`].
type LightQueries<'w, 's> = (
    Query<'w, 's, (Entity, &'static DirectionalLight, &'static GlobalTransform)>,
    Query<'w, 's, (Entity, &'static PointLight, &'static GlobalTransform)>,
    Query<'w, 's, (Entity, &'static SpotLight, &'static GlobalTransform)>,
);

/// The lights of one kind whose component or placement changed since [`gather`] last ran.
type ChangedLights<'w, 's, L> =
    Query<'w, 's, (), (With<L>, Or<(Changed<L>, Changed<GlobalTransform>)>)>;

/// [`ChangedLights`] of each kind.
type LightChanges<'w, 's> = (
    ChangedLights<'w, 's, DirectionalLight>,
    ChangedLights<'w, 's, PointLight>,
    ChangedLights<'w, 's, SpotLight>,
);

/// What [`gather`] scans, table by table, for the mesh entities whose item may have changed:
/// a change to any of these components changes the item.
type Scan = (
    Entity,
    Ref<'static, Mesh3d>,
    Ref<'static, Material3d>,
    Ref<'static, GlobalTransform>,
    Ref<'static, WorldBounds>,
    Ref<'static, ViewVisibility>,
);

/// What [`gather`] reads of each mesh entity.
type ItemQuery = (
    Entity,
    &'static Mesh3d,
    &'static Material3d,
    &'static GlobalTransform,
    &'static WorldBounds,
    &'static ViewVisibility,
);

/// What [`gather`] remembers between frames: the asset stamps and origin it saw, the lights
/// it already reported as cut, and scratch buffers.
#[derive(Default)]
pub struct GatherMemory {
    seen: Option<(u64, u64, DVec3, usize)>,
    /// How many light entities the last gathering of the lights met (refused ones too), and
    /// how many lights it kept: with no light changed, none is gathered again.
    lights_met: Option<(usize, usize)>,
    /// Whether every light kept then reaches every box (`light_lists::reaches_every_box`).
    lights_reach_all: bool,
    refused: RefusedLights,
    lights: Vec<GatheredLight>,
    items: items::ItemMemory,
}

/// Writes the [`GatheredFrame`] for this frame from the culled scene: the views, the lights,
/// and every visible mesh entity as a [`DrawItem`] with its stable slot and light list.
///
/// A light whose component fails its `validate` (a NaN or infinite intensity, colour,
/// range or cone angle, a negative intensity or colour, cones out of order) or whose
/// placement is not finite is left out of the frame, so the scene renders as without it,
/// and a `tracing` warning names its entity, once while it stays invalid. The frame's other
/// values (ambient, exposure, views) are checked by [`GatheredFrame::validate`], which both
/// renderers call.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn gather(
    mut frame: ResMut<GatheredFrame>,
    mut slots: ResMut<InstanceSlots>,
    (view, hidden, origin, ambient, exposure, cap): (
        Res<StereoView>,
        Res<HiddenArea>,
        Res<RenderOrigin>,
        Res<AmbientLight>,
        Res<Exposure>,
        Res<MaxLightsPerItem>,
    ),
    meshes: Res<Assets<Mesh>>,
    materials: Res<Assets<Material>>,
    items: Query<ItemQuery>,
    scan: Query<Scan>,
    with_mesh: Query<(), With<Mesh3d>>,
    mut removed: RemovedComponents<Mesh3d>,
    (light_queries, changed): (LightQueries, LightChanges),
    mut memory: Local<GatherMemory>,
) {
    let (directional, point, spot) = &light_queries;
    let frame = &mut *frame;
    let memory = &mut *memory;
    let o = origin.origin;
    // Each view's hidden-area list is rebuilt in last frame's allocation.
    frame.views.truncate(view.eyes.len());
    for (i, (eye, mesh)) in view.eyes.iter().zip(&hidden.eyes).enumerate() {
        let mut ndc = frame
            .views
            .get_mut(i)
            .map(|v| std::mem::take(&mut v.hidden))
            .unwrap_or_default();
        mesh.ndc_triangles_into(&eye.fov, &mut ndc);
        let g = gathered_view(eye, ndc, view.near, o);
        match frame.views.get_mut(i) {
            Some(v) => *v = g,
            None => frame.views.push(g),
        }
    }
    let head = view.head_position();
    let forward = view.head_forward();

    // Lights, in entity order within each kind so the list is stable. Where none changed,
    // came or went, and the render origin stayed, last frame's lights stand: a still scene
    // with many lights does not build, check and sort them every frame.
    let met = directional.iter().len() + point.iter().len() + spot.iter().len();
    let still = memory.lights_met == Some((met, frame.lights.len()))
        && frame.render_origin == o
        && changed.0.is_empty()
        && changed.1.is_empty()
        && changed.2.is_empty();
    let ambient = ambient.color.as_dvec3() * ambient.intensity as f64;
    if still {
        frame.changes.lights = ambient != frame.ambient;
    } else {
        gather_lights(frame, memory, o, &light_queries);
        frame.changes.lights = frame.changes.lights || ambient != frame.ambient;
        memory.lights_met = Some((met, frame.lights.len()));
        memory.lights_reach_all = frame
            .lights
            .iter()
            .all(|l| crate::light_lists::reaches_every_box(&l.world));
    }
    frame.ambient = ambient;
    frame.exposure = exposure.0 as f64;
    if frame.changes.lights {
        frame.stamps.lights = next_stamp();
    }

    gather_items(
        frame,
        &mut slots,
        memory,
        &items::Ctx {
            meshes: &meshes,
            materials: &materials,
            origin: o,
            head,
            forward,
            cap: cap.0 as usize,
            all_reach: frame.lights.len() <= cap.0 as usize && memory.lights_reach_all,
        },
        (&items, &with_mesh, &scan),
        &mut removed,
    );
}

/// Gathers every light (a refused one skipped, and logged once), in entity order within
/// each kind, beside last frame's list (no allocation), and sets `frame.changes.lights`
/// where they differ from last frame's or the render origin `o` moved.
fn gather_lights(
    frame: &mut GatheredFrame,
    memory: &mut GatherMemory,
    o: DVec3,
    (directional, point, spot): &LightQueries<'_, '_>,
) {
    let lights = &mut memory.lights;
    lights.clear();
    let none = (0.0, 0.0);
    // A light with a value the model has no meaning for is skipped and logged once.
    let refused = &mut memory.refused;
    for (e, l, t) in directional {
        let g = gathered(
            e,
            light(
                LightKind::Directional,
                l.color,
                l.illuminance,
                None,
                none,
                t,
            ),
            o,
        );
        if refused.admit(e, "directional", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    for (e, l, t) in point {
        let g = gathered(
            e,
            light(LightKind::Point, l.color, l.intensity, l.range, none, t),
            o,
        );
        if refused.admit(e, "point", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    for (e, l, t) in spot {
        let cones = (l.inner_cone_angle, l.outer_cone_angle);
        let g = gathered(
            e,
            light(LightKind::Spot, l.color, l.intensity, l.range, cones, t),
            o,
        );
        if refused.admit(e, "spot", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    refused.end_frame();
    lights.sort_by_key(|l| (l.world.kind.index(), l.entity));
    frame.changes.lights = *lights != frame.lights || frame.render_origin != o;
    std::mem::swap(&mut frame.lights, lights);
}

#[allow(clippy::type_complexity)]
/// The item part of [`gather`]: every item rebuilt when an asset store, the lights, the
/// render origin, the light cap changed or the head moved far; otherwise only those of entities that
/// changed, came or went.
fn gather_items(
    frame: &mut GatheredFrame,
    slots: &mut InstanceSlots,
    memory: &mut GatherMemory,
    ctx: &items::Ctx,
    (all, with_mesh, scan): (&Query<ItemQuery>, &Query<(), With<Mesh3d>>, &Query<Scan>),
    removed: &mut RemovedComponents<Mesh3d>,
) {
    let seen = Some((
        ctx.meshes.stamp(),
        ctx.materials.stamp(),
        ctx.origin,
        ctx.cap,
    ));
    let (head, forward) = (ctx.head, ctx.forward);
    let store = &mut memory.items;
    let rebuild = memory.seen != seen
        || frame.changes.lights
        || frame.stamps.base == 0
        || store.head_moved_far(head, forward);
    memory.seen = seen;
    // Burnt if nothing changes: stamps need only be unique and increasing.
    let stamp = next_stamp();
    let mut changed = items::Changed::default();
    // Slots: freed when the mesh goes (a despawn included), before new ones are handed out.
    for e in removed.read() {
        if !with_mesh.contains(e) {
            store.forget_reports(e);
            if !rebuild {
                store.remove(frame, slots, e, stamp);
                changed.content = true;
                changed.order = true;
                changed.lists = true;
            }
            slots.free(e);
        }
    }
    if rebuild {
        store.clear(frame);
        store.reserve(frame, all.iter().len());
        store.sorted_head = Some((head, forward));
        for data in all {
            store.visit(frame, slots, ctx, data, stamp);
        }
        frame.stamps.base = stamp;
        changed.content = true;
        changed.order = true;
        changed.lists = true;
        changed.materials = true;
    } else {
        // The entities whose item may have changed, in table order (the order a query
        // with `Changed` filters gives), each row read in place.
        let tables = scan.contiguous_iter().expect("table components");
        for (entities, mesh3d, material3d, globals, bounds, visible) in tables {
            let (mesh3d, material3d) = (Rows::new(mesh3d), Rows::new(material3d));
            let (globals, bounds, visible) =
                (Rows::new(globals), Rows::new(bounds), Rows::new(visible));
            if !(mesh3d.any || material3d.any || globals.any || bounds.any || visible.any) {
                continue;
            }
            for (i, &e) in entities.iter().enumerate() {
                if globals.changed(i)
                    || mesh3d.changed(i)
                    || material3d.changed(i)
                    || visible.changed(i)
                    || bounds.changed(i)
                {
                    let data = (
                        e,
                        &mesh3d.values[i],
                        &material3d.values[i],
                        &globals.values[i],
                        &bounds.values[i],
                        &visible.values[i],
                    );
                    changed.or(store.visit(frame, slots, ctx, data, stamp));
                }
            }
        }
        if store.last_head != Some((head, forward)) {
            changed.or(store.refresh_blended(frame, slots, head, forward, |e| {
                all.get(e).ok().map(|d| *d.4)
            }));
        }
    }
    store.last_head = Some((head, forward));
    store.compact(frame);
    frame.changes.items = changed.content;
    if changed.content {
        frame.stamps.items = stamp;
    }
    if changed.order {
        frame.stamps.order = stamp;
    }
    if changed.lists {
        frame.stamps.light_lists = stamp;
    }
    if changed.materials {
        frame.stamps.item_materials = stamp;
    }
    frame.render_origin = ctx.origin;
    frame.slots = slots.len();
    frame.culled = (with_mesh.iter().len() - frame.items.len()) as u32;
}

fn gathered(entity: Entity, world: l64::Light, origin: DVec3) -> GatheredLight {
    GatheredLight {
        entity,
        origin: relative(&world, origin),
        world,
    }
}
