//! Occlusion culling: what a wall or a box hides, and everything it must not hide.

mod common;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DAffine3, DQuat, DVec3, Vec3};

/// One eye at the origin looking down −Z, 90° wide, near plane 0.1 m.
fn eye_at(position: DVec3, orientation: DQuat) -> EyeView {
    EyeView {
        position,
        orientation,
        fov: Fov::symmetric(90f64.to_radians(), 90f64.to_radians()),
    }
}

/// A buffer with one occluder of `mesh` placed by `at`.
fn buffer_with(mesh: &Mesh, at: DAffine3, double_sided: bool, eye: &EyeView) -> OcclusionBuffer {
    let mut b = OcclusionBuffer::default();
    b.reset(eye, 0.1, 64);
    b.add_occluder(&at, &mesh.aabb(), mesh.occluder().unwrap(), double_sided);
    b.finish();
    b
}

fn cube_bounds(center: DVec3, half: f64) -> WorldBounds {
    WorldBounds {
        center,
        half_extents: DVec3::splat(half),
    }
}

/// A 4 m × 4 m wall 5 m ahead, facing the eye.
fn wall_ahead(eye: &EyeView) -> OcclusionBuffer {
    let wall = Mesh::quad(4.0, 4.0);
    buffer_with(
        &wall,
        DAffine3::from_translation(DVec3::new(0.0, 0.0, -5.0)),
        false,
        eye,
    )
}

#[test]
fn wall_hides_a_cube_behind_it() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let b = wall_ahead(&eye);
    assert_eq!(b.occluders(), 1);
    assert!(b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -8.0), 0.3)));
    assert!(b.hides(&cube_bounds(DVec3::new(1.0, -1.0, -20.0), 1.0)));
}

#[test]
fn wall_does_not_hide_a_cube_in_front_of_it_or_touching_it() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let b = wall_ahead(&eye);
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -3.0), 0.3)));
    // Its back half is behind the wall, its front half in front.
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -5.0), 0.3)));
}

#[test]
fn wall_does_not_hide_a_cube_peeking_past_its_edge() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let b = wall_ahead(&eye);
    // The wall's edge is at x/z = 0.4; the cube spans 0.3625..0.4375 at 8 m.
    assert!(!b.hides(&cube_bounds(DVec3::new(3.2, 0.0, -8.0), 0.3)));
    // Wholly to the side of the wall.
    assert!(!b.hides(&cube_bounds(DVec3::new(6.0, 0.0, -8.0), 0.3)));
}

#[test]
fn one_sided_wall_seen_from_behind_hides_nothing_unless_double_sided() {
    // From z = −10 looking back at the wall (+Z), whose front faces +Z, away from this eye.
    let eye = eye_at(
        DVec3::new(0.0, 0.0, -10.0),
        DQuat::from_rotation_y(std::f64::consts::PI),
    );
    let target = cube_bounds(DVec3::new(0.0, 0.0, -2.0), 0.3);
    let wall = Mesh::quad(4.0, 4.0);
    let at = DAffine3::from_translation(DVec3::new(0.0, 0.0, -5.0));
    assert!(!buffer_with(&wall, at, false, &eye).hides(&target));
    assert!(buffer_with(&wall, at, true, &eye).hides(&target));
}

#[test]
fn box_hides_what_is_behind_it_and_not_what_is_beside_it() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let block = Mesh::cube(2.0);
    // Rotated 30° about y: its silhouette is a hexagon, with two front faces.
    let at = DAffine3::from_rotation_translation(
        DQuat::from_rotation_y(0.5),
        DVec3::new(0.0, 0.0, -4.0),
    );
    let b = buffer_with(&block, at, false, &eye);
    assert!(b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -9.0), 0.2)));
    // The box reaches x/z ≈ 0.52 at its nearest corners; 6/9 is past that.
    assert!(!b.hides(&cube_bounds(DVec3::new(6.0, 0.0, -9.0), 0.2)));
    // Inside the box: hidden by its front faces too, but not the box's own bounds.
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -4.0), 1.4)));
}

#[test]
fn eye_inside_a_box_draws_no_occluder() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let room = Mesh::cube(10.0);
    let b = buffer_with(&room, DAffine3::IDENTITY, false, &eye);
    assert_eq!(b.occluders(), 0);
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -8.0), 0.3)));
}

#[test]
fn occluder_crossing_the_near_plane_is_skipped() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let floor = Mesh::plane(20.0);
    let b = buffer_with(
        &floor,
        DAffine3::from_translation(DVec3::new(0.0, -1.6, 0.0)),
        false,
        &eye,
    );
    assert_eq!(b.occluders(), 0);
}

#[test]
fn item_crossing_the_near_plane_is_never_hidden() {
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let b = wall_ahead(&eye);
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -6.0), 6.0)));
}

#[test]
fn seam_between_two_walls_hides_nothing_behind_it() {
    // Two walls side by side with a 1 cm gap at x = 0: what is behind the gap may show.
    let eye = eye_at(DVec3::ZERO, DQuat::IDENTITY);
    let wall = Mesh::quad(2.0, 4.0);
    let mut b = OcclusionBuffer::default();
    b.reset(&eye, 0.1, 256);
    for x in [-1.005, 1.005] {
        let at = DAffine3::from_translation(DVec3::new(x, 0.0, -5.0));
        b.add_occluder(&at, &wall.aabb(), wall.occluder().unwrap(), false);
    }
    b.finish();
    assert!(!b.hides(&cube_bounds(DVec3::new(0.0, 0.0, -10.0), 0.01)));
    assert!(b.hides(&cube_bounds(DVec3::new(-1.0, 0.0, -10.0), 0.01)));
}

struct Scene {
    world: World,
    schedule: Schedule,
}

impl Scene {
    fn new() -> Self {
        let (mut world, schedule) = common::world_and_schedule();
        world.insert_resource(StereoView::from_head(
            DVec3::new(0.0, 1.6, 0.0),
            DQuat::IDENTITY,
            0.063,
            Fov::symmetric(90f64.to_radians(), 90f64.to_radians()),
        ));
        Self { world, schedule }
    }

    fn spawn(&mut self, mesh: Mesh, material: Material, at: Vec3) -> Entity {
        let mesh = self
            .world
            .resource_mut::<Assets<Mesh>>()
            .insert(mesh)
            .unwrap();
        let material = self
            .world
            .resource_mut::<Assets<Material>>()
            .insert(material)
            .unwrap();
        self.world
            .spawn((
                Mesh3d(mesh),
                Material3d(material),
                Transform::from_translation(at.as_dvec3()),
            ))
            .id()
    }

    /// A 6 m × 4 m wall 4 m ahead and a 0.3 m cube 4 m behind it, which the first frame
    /// culls (checked here).
    fn wall_and_cube(&mut self) -> (Entity, Entity) {
        let wall = self.spawn(
            Mesh::quad(6.0, 4.0),
            Material::default(),
            Vec3::new(0.0, 1.6, -4.0),
        );
        let cube = self.spawn(
            Mesh::cube(0.3),
            Material::default(),
            Vec3::new(0.0, 1.6, -8.0),
        );
        assert!(!self.gathered().contains(&cube), "the wall hid nothing");
        (wall, cube)
    }

    fn gathered(&mut self) -> Vec<Entity> {
        self.schedule.run(&mut self.world);
        self.world.clear_trackers();
        let frame = self.world.resource::<GatheredFrame>();
        frame.items.iter().map(|i| i.entity).collect()
    }
}

#[test]
fn cubes_behind_a_wall_are_not_gathered_and_counted_as_occluded() {
    let mut s = Scene::new();
    let wall = s.spawn(
        Mesh::quad(6.0, 4.0),
        Material::default(),
        Vec3::new(0.0, 1.6, -4.0),
    );
    let hidden: Vec<Entity> = (0..5)
        .map(|i| {
            let at = Vec3::new(i as f32 - 2.0, 1.6, -8.0);
            s.spawn(Mesh::cube(0.3), Material::default(), at)
        })
        .collect();
    let front = s.spawn(
        Mesh::cube(0.3),
        Material::default(),
        Vec3::new(0.0, 1.6, -2.0),
    );
    let got = s.gathered();
    assert!(got.contains(&wall) && got.contains(&front), "{got:?}");
    for e in &hidden {
        assert!(!got.contains(e), "{e:?} behind the wall was gathered");
    }
    let stats = *s.world.resource::<OcclusionStats>();
    assert_eq!(
        stats,
        OcclusionStats {
            occluders: 2,
            occluded: 5
        }
    );
}

#[test]
fn occlusion_culling_off_gathers_everything_in_view() {
    let mut s = Scene::new();
    s.world.insert_resource(OcclusionCulling {
        enabled: false,
        ..OcclusionCulling::default()
    });
    s.spawn(
        Mesh::quad(6.0, 4.0),
        Material::default(),
        Vec3::new(0.0, 1.6, -4.0),
    );
    s.spawn(
        Mesh::cube(0.3),
        Material::default(),
        Vec3::new(0.0, 1.6, -8.0),
    );
    assert_eq!(s.gathered().len(), 2);
    assert_eq!(s.world.resource::<OcclusionStats>().occluded, 0);
}

#[test]
fn masked_and_blended_walls_hide_nothing() {
    for alpha_mode in [AlphaMode::Mask(0.5), AlphaMode::Blend] {
        let mut s = Scene::new();
        let glass = Material {
            alpha_mode,
            ..Material::default()
        };
        s.spawn(Mesh::quad(6.0, 4.0), glass, Vec3::new(0.0, 1.6, -4.0));
        let behind = s.spawn(
            Mesh::cube(0.3),
            Material::default(),
            Vec3::new(0.0, 1.6, -8.0),
        );
        assert!(
            s.gathered().contains(&behind),
            "{alpha_mode:?} wall hid a cube"
        );
    }
}

#[test]
fn cube_seen_by_one_eye_past_the_wall_edge_is_kept() {
    let mut s = Scene::new();
    // The wall's left edge at x = 0; a thin cube just behind it, at the left eye's sight
    // line past the edge but hidden from the right eye.
    s.spawn(
        Mesh::quad(4.0, 4.0),
        Material::default(),
        Vec3::new(2.0, 1.6, -1.0),
    );
    let sliver = s.spawn(
        Mesh::cube(0.02),
        Material::default(),
        Vec3::new(0.02, 1.6, -1.4),
    );
    let got = s.gathered();
    assert!(
        got.contains(&sliver),
        "the cube the left eye sees was culled"
    );
}

#[test]
fn moving_the_wall_away_brings_the_cube_back_next_frame() {
    let mut s = Scene::new();
    let (wall, cube) = s.wall_and_cube();
    s.world.get_mut::<Transform>(wall).unwrap().translation = DVec3::new(10.0, 1.6, -4.0);
    assert!(
        s.gathered().contains(&cube),
        "the cube stayed culled after the wall moved"
    );
}

#[test]
fn despawning_the_wall_brings_the_cube_back_next_frame() {
    let mut s = Scene::new();
    let (wall, cube) = s.wall_and_cube();
    s.world.despawn(wall);
    assert!(
        s.gathered().contains(&cube),
        "the cube stayed culled after the wall was despawned"
    );
}

#[test]
fn turning_a_one_sided_wall_round_in_place_brings_the_cube_back_next_frame() {
    let mut s = Scene::new();
    let (wall, cube) = s.wall_and_cube();
    // The same bounds, now facing away: its back face is culled, the cube shows.
    s.world.get_mut::<Transform>(wall).unwrap().rotation =
        DQuat::from_rotation_y(std::f64::consts::PI);
    assert!(
        s.gathered().contains(&cube),
        "the cube stayed culled behind a turned wall"
    );
}

#[test]
fn a_wall_appearing_in_a_still_scene_hides_the_cube_next_frame() {
    let mut s = Scene::new();
    let cube = s.spawn(
        Mesh::cube(0.3),
        Material::default(),
        Vec3::new(0.0, 1.6, -8.0),
    );
    assert!(s.gathered().contains(&cube));
    assert!(s.gathered().contains(&cube));
    s.spawn(
        Mesh::quad(6.0, 4.0),
        Material::default(),
        Vec3::new(0.0, 1.6, -4.0),
    );
    assert!(!s.gathered().contains(&cube), "the new wall hid nothing");
}

#[test]
fn making_the_wall_glass_brings_the_cube_back_next_frame() {
    let mut s = Scene::new();
    let (wall, cube) = s.wall_and_cube();
    let glass = s
        .world
        .resource_mut::<Assets<Material>>()
        .insert(Material {
            alpha_mode: AlphaMode::Blend,
            ..Material::default()
        })
        .unwrap();
    s.world.get_mut::<Material3d>(wall).unwrap().0 = glass;
    assert!(
        s.gathered().contains(&cube),
        "the cube stayed culled behind glass"
    );
}
