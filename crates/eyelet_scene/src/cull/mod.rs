//! Visibility, stereo frustum culling and occlusion culling, once for both eyes.

mod by_cell;
mod cells;
mod frustum;

use bevy_ecs::change_detection::{DetectChanges, DetectChangesMut};
use bevy_ecs::component::Component;
use bevy_ecs::entity::Entity;
use bevy_ecs::lifecycle::RemovedComponents;
use bevy_ecs::query::{Changed, Or, With};
use bevy_ecs::system::{Local, ParamSet, Query, Res, ResMut};
use bevy_ecs::world::Ref;
use glam::{DAffine3, DVec3};

use crate::changed::may_have_changed;
use crate::occlusion::{OcclusionBuffer, OcclusionCulling, OcclusionStats};
use crate::{
    Aabb, AlphaMode, Assets, GlobalTransform, Material, Material3d, Mesh, Mesh3d, OccluderShape,
    StereoView, WorldBounds,
};
use by_cell::{Class, classify_and_collect, decide_cells, decide_loose};
use cells::CellGrid;
pub use frustum::Frustum;
use frustum::Prepared;

/// Whether the user wants an entity drawn. Hidden entities are never gathered.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[component(summary_tick)]
pub enum Visibility {
    /// Drawn when in view.
    #[default]
    Visible,
    /// Never drawn.
    Hidden,
}

/// Whether an entity is in view of at least one eye this frame. Written by [`cull`].
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[component(summary_tick)]
pub struct ViewVisibility(pub bool);

/// What [`cull`] keeps between frames: last frame's frusta, settings and asset stamps (to
/// know when everything must be tested again), per item its frustum answer, the occluder
/// candidates, both eyes' occlusion buffers (so a frame allocates nothing), and the loose
/// grid of still entities ([`cells`]).
#[derive(Default)]
pub struct CullState {
    last: Option<([Frustum; 2], OcclusionCulling, u64, u64)>,
    in_frustum: Vec<[bool; 2]>,
    candidates: Vec<Candidate>,
    buffers: [OcclusionBuffer; 2],
    grid: CellGrid,
    classes: Vec<[Class; 2]>,
    /// The frusta of the last `by_cell::HISTORY` frames tested by cells, by frame number
    /// modulo it (what kept decisions of a cell's members are compared with), and that number.
    history: Vec<[Prepared; 2]>,
    by_cell_frames: u64,
}

/// An opaque box or rectangle in view, scored by its angular size.
struct Candidate {
    size: f64,
    world_from_local: DAffine3,
    local: Aabb,
    shape: OccluderShape,
    double_sided: bool,
}

/// The components [`cull`] reads of every entity it may draw (with their change ticks:
/// what stayed still is placed in the grid).
type CullItem<'a> = (
    Entity,
    Ref<'a, Visibility>,
    Ref<'a, WorldBounds>,
    &'a mut ViewVisibility,
    Option<(&'a Mesh3d, &'a Material3d, &'a GlobalTransform)>,
);

/// [`CullItem`] without the ticks, for the entities that changed.
type ChangedItem<'a> = (
    Entity,
    &'a Visibility,
    &'a WorldBounds,
    &'a mut ViewVisibility,
    Option<(&'a Mesh3d, &'a Material3d, &'a GlobalTransform)>,
);

/// [`ChangedItem`] without the entity, for frames that keep no cells.
type ChangedValues<'a> = (
    &'a Visibility,
    &'a WorldBounds,
    &'a mut ViewVisibility,
    Option<(&'a Mesh3d, &'a Material3d, &'a GlobalTransform)>,
);

/// The entities whose answer may have changed: their bounds or visibility, or what may make
/// an occluder of them.
type Changes = Or<(
    Changed<WorldBounds>,
    Changed<Visibility>,
    Changed<Mesh3d>,
    Changed<Material3d>,
)>;

/// What deciding a cell's member one by one reads and writes (no more: each is fetched by
/// entity).
type MemberItem<'a> = (&'a WorldBounds, &'a mut ViewVisibility);

/// What a frame's full test reads besides the entities.
struct Frame<'a> {
    /// Halfway between the eyes, where an occluder's size is seen from.
    head: DVec3,
    view: &'a StereoView,
    settings: OcclusionCulling,
    prepared: [Prepared; 2],
    meshes: &'a Assets<Mesh>,
    materials: &'a Assets<Material>,
}

/// Marks each [`Visibility::Visible`] entity as in view when its [`WorldBounds`] meet either
/// eye's frustum and, with [`OcclusionCulling`] on, are not hidden from both eyes behind the
/// biggest opaque occluders (see [`occlusion`](crate::occlusion)). Runs once per frame for
/// both eyes; writes only entities whose answer changed.
///
/// When the view, the settings and the asset stores are as last frame, only entities whose
/// bounds or visibility changed are tested again, except while occluders are drawn: then
/// any change (a moved occluder uncovers what was behind it) tests every entity again.
/// When the view moved (a worn headset's always does), still entities are tested by the
/// cell of a loose grid (2 m cells) they lie in, and one by one only where a cell straddles
/// a frustum plane or is partly covered, and a cell so decided keeps its members' answers
/// while no plane has moved across it by their least margin; the answers are those of the
/// test one by one.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn cull(
    view: Res<StereoView>,
    settings: Option<Res<OcclusionCulling>>,
    meshes: Res<Assets<Mesh>>,
    materials: Res<Assets<Material>>,
    mut stats: Option<ResMut<OcclusionStats>>,
    scan: Query<(Ref<Visibility>, Ref<WorldBounds>), With<ViewVisibility>>,
    scan_handles: Query<(Ref<Mesh3d>, Ref<Material3d>, Ref<GlobalTransform>)>,
    mut removed: RemovedComponents<Mesh3d>,
    mut gone: RemovedComponents<WorldBounds>,
    mut queries: ParamSet<(
        Query<CullItem>,
        Query<ChangedItem, Changes>,
        Query<MemberItem, With<Visibility>>,
        Query<ChangedValues, Changes>,
    )>,
    mut state: Local<CullState>,
) {
    let settings = settings.map(|s| *s).unwrap_or_default();
    let frusta = view.eyes.map(|eye| Frustum::from_eye(&eye, view.near));
    let prepared = frusta.each_ref().map(Prepared::new);
    let state = &mut *state;
    let now = (frusta, settings, meshes.stamp(), materials.stamp());
    let occluding = state.buffers.iter().any(|b| b.occluders() > 0);
    let despawned = removed.read().count() > 0;
    for e in gone.read() {
        state.grid.forget(e);
    }
    let same_view = state.last == Some(now);
    let mut chunks = scan.contiguous_iter().expect("table components");
    let changed =
        chunks.any(|(visibility, bounds)| may_have_changed(visibility) || may_have_changed(bounds));
    let handles_changed = same_view && !changed && {
        // A new mesh, material or placement (a wall turned round inside the same bounds)
        // can make an occluder of an entity, or change or end one.
        let mut chunks = scan_handles.contiguous_iter().expect("table components");
        chunks.any(|(mesh, material, global)| {
            may_have_changed(mesh) || may_have_changed(material) || may_have_changed(global)
        })
    };
    // A despawned occluder uncovers what was behind it.
    let still = same_view && !changed && !handles_changed;
    if still && !(occluding && despawned) {
        return;
    }
    let frame = Frame {
        head: view.head_position(),
        view: &view,
        settings,
        prepared,
        meshes: &meshes,
        materials: &materials,
    };
    // Without occluders and with the view as it was, a frustum test of what changed is the
    // whole answer, unless what changed has become an occluder.
    let in_place = same_view && !occluding;
    // With no cells, every full test is one by one (and marks what changed loose there).
    let cells_in_use = state.grid.placed() > 0;
    if (changed && cells_in_use) || in_place {
        let mut new_occluder = false;
        if cells_in_use {
            for (e, visibility, bounds, mut seen, drawn) in &mut queries.p1() {
                // What changed is tested one by one until it stays still for a frame.
                state.grid.unplace(e);
                if in_place {
                    let (in_any, occluder) = frame.test_changed(visibility, bounds, drawn);
                    new_occluder |= occluder;
                    seen.set_if_neq(in_any);
                }
            }
        } else {
            // (Without the entity: a moving scene's frame reads one column less.)
            for (visibility, bounds, mut seen, drawn) in &mut queries.p3() {
                let (in_any, occluder) = frame.test_changed(visibility, bounds, drawn);
                new_occluder |= occluder;
                seen.set_if_neq(in_any);
            }
        }
        if in_place && !new_occluder {
            return;
        }
    }
    state.last = Some(now);
    let total = queries.p0().iter().len();
    state.grid.retain_loose();
    let by_cells = state.grid.loose.len() * 4 <= total && state.grid.placed() > 0;
    let occluded = if by_cells {
        classify_and_collect(&frame, &queries.p0(), state);
        build_buffers(&frame, state);
        decide_cells(&frame, &mut queries.p2(), state) + decide_loose(&mut queries.p0(), state)
    } else {
        one_by_one(&frame, &mut queries.p0(), state)
    };
    if let Some(stats) = stats.as_mut() {
        let occluders = state.buffers[0]
            .occluders()
            .max(state.buffers[1].occluders());
        stats.set_if_neq(OcclusionStats {
            occluders,
            occluded,
        });
    }
}

/// Fills both eyes' occlusion buffers with the biggest of `state.candidates`.
fn build_buffers(frame: &Frame, state: &mut CullState) {
    let keep = frame.settings.max_occluders.min(state.candidates.len());
    if keep < state.candidates.len() {
        state
            .candidates
            .select_nth_unstable_by(keep, |a, b| b.size.total_cmp(&a.size));
    }
    for (buffer, eye) in state.buffers.iter_mut().zip(&frame.view.eyes) {
        buffer.reset(eye, frame.view.near, frame.settings.resolution);
        for c in &state.candidates[..keep] {
            buffer.add_occluder(&c.world_from_local, &c.local, c.shape, c.double_sided);
        }
        buffer.finish();
    }
}

/// The full test, every entity one by one; entities found unchanged this frame are placed
/// in the grid. Returns how many entities in view are occluded.
fn one_by_one(frame: &Frame, query: &mut Query<CullItem>, state: &mut CullState) -> u32 {
    state.in_frustum.clear();
    state.candidates.clear();
    for (_, visibility, bounds, _, drawn) in &*query {
        let seen = in_view(&visibility, &bounds, &frame.prepared);
        state.in_frustum.push(seen);
        if let Some(c) = frame.candidate(seen != [false; 2], &bounds, drawn) {
            state.candidates.push(c);
        }
    }
    build_buffers(frame, state);
    let mut occluded = 0;
    let grid = &mut state.grid;
    for ((e, visibility, bounds, mut seen, _), in_frustum) in
        query.iter_mut().zip(&state.in_frustum)
    {
        let in_view = in_frustum.iter().any(|&e| e);
        let visible = (0..2).any(|e| in_frustum[e] && !state.buffers[e].hides(&bounds));
        occluded += u32::from(in_view && !visible);
        seen.set_if_neq(ViewVisibility(visible));
        let still = !(bounds.is_changed() || visibility.is_changed());
        if !still {
            grid.unplace(e);
        } else if !grid.is_placed(e) {
            if *visibility == Visibility::Visible {
                grid.place(e, &bounds);
            } else {
                // Hidden and still: false until it changes, no need to test it.
                grid.forget(e);
            }
        }
    }
    grid.retain_loose();
    // Set one by one: no cell's members are known to share an answer.
    grid.forget_uniform();
    occluded
}

impl Frame<'_> {
    /// Whether a changed entity is in view of either eye (the second is tested only when
    /// the first misses: without occluders the answer is whether any eye sees it), and
    /// whether it has become an occluder. In line in the loops over changed entities (as a
    /// closure it was a call per entity).
    #[inline(always)]
    fn test_changed(
        &self,
        visibility: &Visibility,
        bounds: &WorldBounds,
        drawn: Option<(&Mesh3d, &Material3d, &GlobalTransform)>,
    ) -> (ViewVisibility, bool) {
        let prepared = &self.prepared;
        let in_any = *visibility == Visibility::Visible
            && (prepared[0].intersects(bounds) || prepared[1].intersects(bounds));
        let occluder = self.candidate(in_any, bounds, drawn).is_some();
        (ViewVisibility(in_any), occluder)
    }

    /// The occluder an entity in view makes, when occlusion culling is on: an opaque box or
    /// rectangle big enough on screen. The refusals most entities get (nothing drawn, out of
    /// view, surely small, from the head computed once a frame) are decided in line; the
    /// exact size and the assets only for the rest.
    #[inline]
    fn candidate(
        &self,
        in_view: bool,
        bounds: &WorldBounds,
        drawn: Option<(&Mesh3d, &Material3d, &GlobalTransform)>,
    ) -> Option<Candidate> {
        let drawn = drawn?;
        let (near, min) = (self.view.near, self.settings.min_occluder_size);
        if !(self.settings.enabled && in_view) || surely_small(bounds, self.head, near, min) {
            return None;
        }
        self.sized_candidate(bounds, drawn)
    }

    /// [`candidate`](Self::candidate) past its quick refusals: the exact size, then the
    /// mesh's shape and the material's alpha mode.
    fn sized_candidate(
        &self,
        bounds: &WorldBounds,
        (mesh, material, global): (&Mesh3d, &Material3d, &GlobalTransform),
    ) -> Option<Candidate> {
        let near = self.view.near;
        let size = bounds.radius() / bounds.distance_to(self.head).max(near);
        if size.is_nan() || size < self.settings.min_occluder_size {
            return None;
        }
        let mesh = self.meshes.get(mesh.0)?;
        let shape = mesh.occluder()?;
        let material = self.materials.get(material.0)?;
        if material.alpha_mode != AlphaMode::Opaque {
            return None;
        }
        Some(Candidate {
            size,
            world_from_local: global.0,
            local: mesh.aabb(),
            shape,
            double_sided: material.double_sided,
        })
    }
}

/// Whether each eye's frustum meets `bounds` (neither, for a hidden entity).
fn in_view(visibility: &Visibility, bounds: &WorldBounds, frusta: &[Prepared; 2]) -> [bool; 2] {
    if *visibility == Visibility::Visible {
        frusta.map(|f| f.intersects(bounds))
    } else {
        [false; 2]
    }
}

/// Whether `bounds` is surely smaller on screen than `min` (its radius over its distance from
/// `head`, at least `near`), decided on squares without a square root or a division, with a
/// margin far above their rounding: `false` near the threshold or for odd input, where
/// [`Frame::candidate`] computes the size exactly. Most entities of a large scene are far
/// too small to occlude, and this is their whole test.
#[inline]
fn surely_small(bounds: &WorldBounds, head: DVec3, near: f64, min: f64) -> bool {
    if !(near >= 0.0 && min >= 0.0) {
        return false;
    }
    let gap = ((head - bounds.center).abs() - bounds.half_extents).max(DVec3::ZERO);
    let far2 = gap.length_squared().max(near * near);
    let r2 = bounds.half_extents.length_squared();
    r2 < min * min * far2 * (1.0 - 1e-6)
}

/// Uniform numbers in [0, 1) from `seed` (xorshift), for the tests.
#[cfg(test)]
fn uniform_sequence(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surely_small_only_says_so_of_boxes_whose_exact_size_is_below_the_minimum() {
        let (head, near, min) = (DVec3::new(0.0, 1.6, 0.0), 0.05, 0.05);
        let mut next = uniform_sequence(0x9E37_79B9_7F4A_7C15);
        let (mut small, mut said) = (0, 0);
        for _ in 0..20_000 {
            let bounds = WorldBounds {
                center: head + DVec3::new(next() - 0.5, next() - 0.5, -next()) * 40.0,
                half_extents: DVec3::new(next(), next(), next()) * next() * 2.0,
            };
            let exact = bounds.radius() / bounds.distance_to(head).max(near);
            small += usize::from(exact < min);
            if surely_small(&bounds, head, near, min) {
                said += 1;
                assert!(exact < min, "{bounds:?} called small, exact size {exact}");
            }
        }
        assert!(
            said * 10 >= small * 9,
            "the pre-test should settle most small boxes: {said} of {small}"
        );
        let odd = WorldBounds {
            center: DVec3::NAN,
            half_extents: DVec3::ONE,
        };
        assert!(
            !surely_small(&odd, head, near, min),
            "NaN is left to the exact test"
        );
    }
}
