//! Gather: the backend-neutral description of one frame, which both renderers consume.
//!
//! The [`gather`] system turns the visible entities into [`DrawItem`]s, the lights into
//! [`GatheredLight`]s and the headset's eyes into [`GatheredView`]s. Every placement is given
//! twice: in f64 world space for the reference renderer, and in f32 relative to the
//! [`RenderOrigin`] for the GPU, composed in f64 before the cast.

mod frame;
mod items;
mod lights;
mod relight;

use bevy_ecs::change_detection::ContiguousRef;
use bevy_ecs::entity::Entity;
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::With;
use bevy_ecs::system::{Local, Query, Res, ResMut};
use bevy_ecs::world::Ref;
use eyelet_shading::projection::reverse_z_infinite;
use glam::{DMat4, DVec3, Vec2};

use frame::next_stamp;
pub use frame::{
    DrawFeatures, DrawItem, DrawMaps, DrawPass, FrameChanges, FrameStamps, GatheredFrame,
    GatheredLight, GatheredView,
};
pub use items::{DEPTH_SLACK, HEAD_SLACK, SWEEP_FRAMES, TURN_SLACK};
use lights::{LightChanges, LightQueries, gather_lights};

use crate::changed::Rows;
use crate::light::RefusedLights;
use crate::{
    AmbientLight, Assets, Exposure, GlobalTransform, HiddenArea, InstanceSlots, Material,
    Material3d, MaxLightsPerItem, Mesh, Mesh3d, RenderOrigin, StereoView, ViewVisibility,
    WorldBounds,
};

/// One eye's view of the frame.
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

/// One table's columns of [`Scan`], read as rows: which rows changed, and each row's data.
struct ItemRows<'w> {
    mesh3d: Rows<'w, Mesh3d>,
    material3d: Rows<'w, Material3d>,
    globals: Rows<'w, GlobalTransform>,
    bounds: Rows<'w, WorldBounds>,
    visible: Rows<'w, ViewVisibility>,
    /// Whether any row may have changed (no column's summary tick says none did).
    any: bool,
}

impl<'w> ItemRows<'w> {
    fn new(
        mesh3d: ContiguousRef<'w, Mesh3d>,
        material3d: ContiguousRef<'w, Material3d>,
        globals: ContiguousRef<'w, GlobalTransform>,
        bounds: ContiguousRef<'w, WorldBounds>,
        visible: ContiguousRef<'w, ViewVisibility>,
    ) -> Self {
        let (mesh3d, material3d) = (Rows::new(mesh3d), Rows::new(material3d));
        let (globals, bounds, visible) =
            (Rows::new(globals), Rows::new(bounds), Rows::new(visible));
        let any = mesh3d.any || material3d.any || globals.any || bounds.any || visible.any;
        Self {
            mesh3d,
            material3d,
            globals,
            bounds,
            visible,
            any,
        }
    }

    /// Whether row `i`'s item may have changed: a change to any of its components.
    #[inline]
    fn changed(&self, i: usize) -> bool {
        self.any
            && (self.globals.changed(i)
                || self.mesh3d.changed(i)
                || self.material3d.changed(i)
                || self.visible.changed(i)
                || self.bounds.changed(i))
    }

    /// Whether row `i`'s `Mesh3d` or `Material3d` changed (`false` says its item, if it has
    /// one, holds their handles).
    #[inline]
    fn handles_changed(&self, i: usize) -> bool {
        self.mesh3d.changed(i) || self.material3d.changed(i)
    }

    /// Row `i`'s data, for entity `e`.
    #[inline]
    fn data(&self, e: Entity, i: usize) -> items::ItemData<'w> {
        (
            e,
            &self.mesh3d.values[i],
            &self.material3d.values[i],
            &self.globals.values[i],
            &self.bounds.values[i],
            &self.visible.values[i],
        )
    }
}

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
    /// The lights that changed this frame (as they were, as they are) when the frame's
    /// lights are last frame's entities in the same order ([`relight`]); `None` when they
    /// are not (then every item is rebuilt).
    relit: Option<relight::ChangedLights>,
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
    // Which lights changed, where they stay the same lights: only the items they reach
    // are looked at again (`relight`).
    let relit = memory.relit.get_or_insert_default();
    relit.clear();
    let mut same_lights = true;
    if still {
        frame.changes.lights = ambient != frame.ambient;
    } else {
        gather_lights(frame, memory, o, &light_queries);
        // (`gather_lights` swapped last frame's lights into `memory.lights`.)
        let relit = memory.relit.get_or_insert_default();
        same_lights = relight::same_lights(&memory.lights, &frame.lights, relit);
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
    // Lights that changed values but not identity rebuild only the lists they may change.
    if !same_lights {
        memory.relit = None;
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

#[allow(clippy::type_complexity)]
/// The item part of [`gather`]: every item rebuilt when an asset store, the set of lights,
/// the render origin or the light cap changed; otherwise only those of entities that
/// changed, came or went, those a changed light reaches as it was or as it is, and the sort
/// depths of this frame's share of a sweep. In line in its one caller: out of line it cost
/// a moved entity 8 instructions more (cachegrind, 10k moving cubes).
#[inline(always)]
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
        || (frame.changes.lights && memory.relit.is_none())
        || frame.stamps.base == 0;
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
        store.end_sweep();
        for data in all {
            store.visit(frame, slots, ctx, data, stamp, true);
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
            let rows = ItemRows::new(mesh3d, material3d, globals, bounds, visible);
            if !rows.any {
                continue;
            }
            for (i, &e) in entities.iter().enumerate() {
                if rows.changed(i) {
                    let handles = rows.handles_changed(i);
                    changed.or(store.visit(frame, slots, ctx, rows.data(e, i), stamp, handles));
                }
            }
        }
        // The items a changed light reaches, as it was or as it is: their lists. (An entity
        // out of view has no item: one that just left the view was visited above.) A row
        // visited above was built with this frame's lights: it is not visited again.
        if let Some(relit) = memory.relit.as_deref().filter(|r| !r.is_empty()) {
            let tables = scan.contiguous_iter().expect("table components");
            for (entities, mesh3d, material3d, globals, bounds, visible) in tables {
                let rows = ItemRows::new(mesh3d, material3d, globals, bounds, visible);
                for (i, &e) in entities.iter().enumerate() {
                    if rows.visible.values[i].0
                        && !rows.changed(i)
                        && relight::reached(relit, &rows.bounds.values[i])
                    {
                        // (Unchanged rows: their handles stand.)
                        changed.or(store.visit(frame, slots, ctx, rows.data(e, i), stamp, false));
                    }
                }
            }
        }
        // The sort depths, a share of the items a frame once the head moved far.
        if store.head_moved_far(head, forward) {
            store.start_sweep(frame, head, forward);
        }
        changed.or(store.sweep_depths(frame, ctx, stamp));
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
