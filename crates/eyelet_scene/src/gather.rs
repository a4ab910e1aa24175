//! Gather: the backend-neutral description of one frame, which both renderers consume.
//!
//! The [`gather`] system turns the visible entities into [`DrawItem`]s, the lights into
//! [`GatheredLight`]s and the headset's eyes into [`GatheredView`]s. Every placement is given
//! twice: in f64 world space for the reference renderer, and in f32 relative to the
//! [`RenderOrigin`] for the GPU, composed in f64 before the cast.

use std::ops::Range;

use bevy_ecs::entity::{Entity, EntityHashSet};
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{Changed, Or, With};
use bevy_ecs::resource::Resource;
use bevy_ecs::system::{Local, Query, Res, ResMut};
use eyelet_shading::lighting::{f32 as l32, f64 as l64};
use eyelet_shading::projection::reverse_z_infinite;
use eyelet_shading::{Fov, LightKind, ShadingModel};
use glam::{DAffine3, DMat3, DMat4, DVec3, Mat3, Mat4, Vec2, Vec3};

use crate::light::RefusedLights;
use crate::light_lists::build_list;
use crate::{
    AlphaMode, AmbientLight, Assets, DirectionalLight, Exposure, GlobalTransform, Handle,
    HiddenArea, InstanceSlots, Material, Material3d, MaxLightsPerItem, Mesh, Mesh3d, PointLight,
    RenderOrigin, SpotLight, StereoView, Texture, ViewVisibility, WorldBounds,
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
    /// Local to world (f64).
    pub world_from_local: DAffine3,
    /// The normal matrix (inverse-transpose of the linear part, f64).
    pub normal_from_local: DMat3,
    /// Local to render-origin-relative space (f32), for the GPU.
    pub origin_from_local: Mat4,
    /// The normal matrix in f32.
    pub normal_from_local_f32: Mat3,
    /// Distance from the head to the item's bounds centre along the head's view direction
    /// (metres): sort key for near-to-far and back-to-front order.
    pub view_depth: f64,
    /// The lights that shade the item (see [`light_lists`](crate::light_lists)): a range into
    /// [`GatheredFrame::light_indices`].
    pub lights: Range<u32>,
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
    /// New when [`FrameChanges::lights`] is set.
    pub lights: u64,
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
    /// The visible draw items, in query order (the renderers follow
    /// [`DrawOrder`](crate::DrawOrder)).
    pub items: Vec<DrawItem>,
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

/// The change filters of [`gather`]: any of these on a mesh entity changes the frame's items.
type Touched = Or<(
    Changed<GlobalTransform>,
    Changed<Mesh3d>,
    Changed<Material3d>,
    Changed<ViewVisibility>,
    Changed<WorldBounds>,
)>;

/// What [`gather`] remembers between frames: the asset stamps and origin it saw, the lights
/// it already reported as cut, and scratch buffers.
#[derive(Default)]
pub struct GatherMemory {
    seen: Option<(u64, u64, DVec3)>,
    reported_cut: EntityHashSet,
    /// Entities whose mesh or material handle did not resolve, reported once each.
    reported_missing: EntityHashSet,
    /// Entities whose material has a normal map their mesh cannot use (no UVs or no
    /// tangents), reported once each.
    reported_unmapped: EntityHashSet,
    refused: RefusedLights,
    lights: Vec<GatheredLight>,
    ranked: Vec<(f64, u32)>,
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
    items: Query<(
        Entity,
        &Mesh3d,
        &Material3d,
        &GlobalTransform,
        &WorldBounds,
        &ViewVisibility,
    )>,
    touched: Query<(), (With<Mesh3d>, Touched)>,
    with_mesh: Query<(), With<Mesh3d>>,
    mut removed: RemovedComponents<Mesh3d>,
    (directional, point, spot): LightQueries,
    mut memory: Local<GatherMemory>,
) {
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

    // Lights, in entity order within each kind so the list is stable.
    // Built beside last frame's list (no per-frame allocation) and compared with it.
    let lights = &mut memory.lights;
    lights.clear();
    let none = (0.0, 0.0);
    // A light with a value the model has no meaning for is skipped and logged once.
    let refused = &mut memory.refused;
    for (e, l, t) in &directional {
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
    for (e, l, t) in &point {
        let g = gathered(
            e,
            light(LightKind::Point, l.color, l.intensity, l.range, none, t),
            o,
        );
        if refused.admit(e, "point", l.validate().and_then(|()| g.validate())) {
            lights.push(g);
        }
    }
    for (e, l, t) in &spot {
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
    let ambient = ambient.color.as_dvec3() * ambient.intensity as f64;
    frame.changes.lights =
        *lights != frame.lights || ambient != frame.ambient || frame.render_origin != o;
    std::mem::swap(&mut frame.lights, lights);
    frame.ambient = ambient;
    frame.exposure = exposure.0 as f64;

    // Slots: freed when the mesh goes (a despawn included), before new ones are handed out.
    let mut any_removed = false;
    for e in removed.read() {
        any_removed = true;
        if !with_mesh.contains(e) {
            slots.free(e);
        }
    }

    // Items.
    let seen = Some((meshes.stamp(), materials.stamp(), o));
    frame.changes.items = !touched.is_empty() || any_removed || memory.seen != seen;
    memory.seen = seen;
    if frame.changes.items {
        frame.stamps.items = next_stamp();
    }
    if frame.changes.lights {
        frame.stamps.lights = next_stamp();
    }
    frame.render_origin = o;
    frame.items.clear();
    frame.light_indices.clear();
    frame.culled = 0;
    frame.lights_cut = 0;
    let cap = cap.0 as usize;
    for (entity, mesh3d, material3d, global, bounds, visible) in &items {
        let slot = slots.slot_of(entity);
        let (Some(mesh), Some(material)) = (meshes.get(mesh3d.0), materials.get(material3d.0))
        else {
            // Not drawn, but never silently: said once while it lasts.
            if memory.reported_missing.insert(entity) {
                tracing::warn!(
                    ?entity,
                    "not drawn: its {} was removed from the asset store",
                    if meshes.contains(mesh3d.0) {
                        "material"
                    } else {
                        "mesh"
                    }
                );
            }
            frame.culled += 1;
            continue;
        };
        if !memory.reported_missing.is_empty() {
            memory.reported_missing.remove(&entity);
        }
        if !visible.0 {
            frame.culled += 1;
            continue;
        }
        let start = frame.light_indices.len() as u32;
        let cut = build_list(
            &frame.lights,
            bounds,
            cap,
            &mut frame.light_indices,
            &mut memory.ranked,
        );
        if let Some((i, n)) = cut {
            frame.lights_cut += n;
            let light = frame.lights[i as usize].entity;
            if memory.reported_cut.insert(light) {
                tracing::warn!(
                    ?light,
                    item = ?entity,
                    cap,
                    "a light was left out of an item's light list: more than \
                     MaxLightsPerItem lights reach it and this one is among the least significant"
                );
            }
        }
        let world_from_local = global.affine();
        let mut origin_from_local = world_from_local;
        origin_from_local.translation -= o;
        let normal = global.normal_matrix();
        let has_uvs = mesh.uvs().is_some();
        let texture = material.base_color_texture.filter(|_| has_uvs);
        let normal_usable = has_uvs && mesh.tangents().is_some();
        if material.normal_texture.is_some()
            && !normal_usable
            && memory.reported_unmapped.insert(entity)
        {
            tracing::warn!(
                ?entity,
                "its material's normal map is not drawn: the mesh has no UVs or no tangents \
                 (Mesh::with_tangents or Mesh::with_generated_tangents)"
            );
        }
        let maps = DrawMaps {
            normal: material.normal_texture.filter(|_| normal_usable),
            occlusion: material.occlusion_texture.filter(|_| has_uvs),
            emissive: material.emissive_texture.filter(|_| has_uvs),
        };
        let (pass, alpha_cutoff) = match material.alpha_mode {
            AlphaMode::Opaque => (DrawPass::Opaque, 0.0),
            AlphaMode::Mask(c) => (DrawPass::Mask, c),
            AlphaMode::Blend => (DrawPass::Blend, 0.0),
        };
        frame.items.push(DrawItem {
            entity,
            slot,
            mesh: mesh3d.0,
            material: material3d.0,
            texture,
            maps,
            features: DrawFeatures {
                pass,
                model: material.model,
                textured: texture.is_some(),
                vertex_colors: mesh.colors().is_some(),
                double_sided: material.double_sided,
                mirrored: global.is_mirrored(),
                normal_mapped: maps.normal.is_some(),
                occlusion_mapped: maps.occlusion.is_some(),
                emissive_mapped: maps.emissive.is_some(),
            },
            alpha_cutoff,
            world_from_local,
            normal_from_local: normal,
            origin_from_local: DMat4::from(origin_from_local).as_mat4(),
            normal_from_local_f32: normal.as_mat3(),
            view_depth: (bounds.center - head).dot(forward),
            lights: start..frame.light_indices.len() as u32,
        });
    }
    frame.slots = slots.len();
}

fn gathered(entity: Entity, world: l64::Light, origin: DVec3) -> GatheredLight {
    GatheredLight {
        entity,
        origin: relative(&world, origin),
        world,
    }
}
