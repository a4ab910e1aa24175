//! Merging: the depth test, back-to-front blending, and alpha-mask discards.

mod common;

use common::*;
use eyelet_scene::*;
use glam::{DVec4, Vec3};

const SIZE: u32 = 64;
/// A pixel on the view axis (the image centre is a pixel corner; take the one below right).
const CENTRE: (u32, u32) = (32, 32);

#[test]
fn nearer_quad_wins_the_depth_test_in_both_draw_orders() {
    let red = Vec3::new(1.0, 0.0, 0.0);
    let green = Vec3::new(0.0, 1.0, 0.0);
    for near_first in [true, false] {
        let mut s = Scene::new(0.0);
        let near = (
            Mesh::quad(1.0, 1.0),
            unlit(red, 1.0),
            Transform::from_xyz(0.0, 0.0, -2.0),
        );
        let far = (
            Mesh::quad(4.0, 4.0),
            unlit(green, 1.0),
            Transform::from_xyz(0.0, 0.0, -3.0),
        );
        let (near_item, far_item) = if near_first { (0, 1) } else { (1, 0) };
        if near_first {
            s.spawn(near.0, near.1, near.2);
            s.spawn(far.0, far.1, far.2);
        } else {
            s.spawn(far.0, far.1, far.2);
            s.spawn(near.0, near.1, near.2);
        }
        let [left, _] = s.render(SIZE);
        let order = if near_first {
            "near first"
        } else {
            "far first"
        };
        let (x, y) = CENTRE;
        let got = left.linear_at(x, y).unwrap();
        assert_close(
            got,
            red.extend(1.0).as_dvec4(),
            0.0,
            &format!("overlap, {order}"),
        );
        assert_eq!(
            left.coverage_at(x, y).unwrap().item,
            near_item,
            "overlap item, {order}"
        );
        // 12 px from the centre only the far quad is there (the near one spans ±8 px).
        let got = left.linear_at(x + 12, y).unwrap();
        assert_close(
            got,
            green.extend(1.0).as_dvec4(),
            0.0,
            &format!("far only, {order}"),
        );
        assert_eq!(
            left.coverage_at(x + 12, y).unwrap().item,
            far_item,
            "far item, {order}"
        );
    }
}

/// `src` over `dst` by the blend equation, written out.
fn over(src: DVec4, dst: DVec4) -> DVec4 {
    let a = src.w;
    DVec4::new(
        src.x * a + dst.x * (1.0 - a),
        src.y * a + dst.y * (1.0 - a),
        src.z * a + dst.z * (1.0 - a),
        a + dst.w * (1.0 - a),
    )
}

#[test]
fn blending_composites_back_to_front_by_the_blend_equation() {
    let back = Vec3::new(0.2, 0.4, 0.6);
    let (far, far_a) = (Vec3::new(1.0, 0.5, 0.0), 0.5);
    let (near, near_a) = (Vec3::new(0.0, 0.25, 1.0), 0.25);
    let clear = DVec4::ZERO;
    for far_spawned_first in [true, false] {
        let mut s = Scene::new(0.0);
        s.spawn(
            Mesh::quad(0.5, 0.5),
            unlit(back, 1.0),
            Transform::from_xyz(0.0, 0.0, -3.0),
        );
        let mut blend = |rgb: Vec3, a: f32, size: f32, z: f64| {
            let m = Material {
                alpha_mode: AlphaMode::Blend,
                ..unlit(rgb, a)
            };
            s.spawn(Mesh::quad(size, size), m, Transform::from_xyz(0.0, 0.0, z));
        };
        if far_spawned_first {
            blend(far, far_a, 2.0, -2.0);
            blend(near, near_a, 0.5, -1.5);
        } else {
            blend(near, near_a, 0.5, -1.5);
            blend(far, far_a, 2.0, -2.0);
        }
        let [left, _] = s.render_cleared(SIZE, clear);
        let order = if far_spawned_first {
            "far spawned first"
        } else {
            "near spawned first"
        };
        let (f, n) = (far.extend(far_a).as_dvec4(), near.extend(near_a).as_dvec4());

        // Centre: opaque back, then far, then near over it.
        let want = over(n, over(f, back.extend(1.0).as_dvec4()));
        let (x, y) = CENTRE;
        assert_close(
            left.linear_at(x, y).unwrap(),
            want,
            1e-12,
            &format!("three layers, {order}"),
        );
        let near_item = if far_spawned_first { 2 } else { 1 };
        assert_eq!(
            left.coverage_at(x, y).unwrap().item,
            near_item,
            "the last fragment written is the nearest blended one ({order})"
        );
        // 12 px out only the far quad is there, over the transparent clear colour.
        let want = over(f, clear);
        let got = left.linear_at(x + 12, y).unwrap();
        assert_close(got, want, 1e-12, &format!("far over clear, {order}"));
    }
}

#[test]
fn blended_surface_behind_an_opaque_one_is_hidden() {
    let mut s = Scene::new(0.0);
    let glass = Material {
        alpha_mode: AlphaMode::Blend,
        ..unlit(Vec3::new(1.0, 0.0, 0.0), 0.5)
    };
    // The glass is spawned first but is drawn after the opaque quad, and fails its depth test.
    s.spawn(
        Mesh::quad(1.0, 1.0),
        glass,
        Transform::from_xyz(0.0, 0.0, -3.0),
    );
    s.spawn(
        Mesh::quad(1.0, 1.0),
        unlit(Vec3::new(0.0, 0.0, 1.0), 1.0),
        Transform::from_xyz(0.0, 0.0, -2.0),
    );
    let [left, _] = s.render(SIZE);
    let (x, y) = CENTRE;
    assert_close(
        left.linear_at(x, y).unwrap(),
        DVec4::new(0.0, 0.0, 1.0, 1.0),
        0.0,
        "centre",
    );
    assert_eq!(left.coverage_at(x, y).unwrap().item, 1);
}

/// A 2 × 1 Nearest texture: left texel alpha 0.2, right texel alpha 0.8, both white.
fn half_transparent() -> Texture {
    let bytes = vec![255, 255, 255, 51, 255, 255, 255, 204];
    let sampler = Sampler {
        mag_filter: FilterMode::Nearest,
        min_filter: FilterMode::Nearest,
        ..Sampler::default()
    };
    Texture::new(2, 1, bytes, sampler).expect("valid texture")
}

#[test]
fn mask_discards_below_the_cutoff_without_writing_depth() {
    let blue = Vec3::new(0.0, 0.0, 1.0);
    for mask_first in [true, false] {
        let mut s = Scene::new(0.0);
        let texture = s.texture(half_transparent());
        let mask = Material {
            alpha_mode: AlphaMode::Mask(0.5),
            base_color_texture: Some(texture),
            ..unlit(Vec3::ONE, 1.0)
        };
        let spawn_mask = |s: &mut Scene| {
            s.spawn(
                Mesh::quad(1.0, 1.0),
                mask.clone(),
                Transform::from_xyz(0.0, 0.0, -2.0),
            )
        };
        let spawn_back = |s: &mut Scene| {
            s.spawn(
                Mesh::quad(2.0, 2.0),
                unlit(blue, 1.0),
                Transform::from_xyz(0.0, 0.0, -3.0),
            )
        };
        let (mask_item, back_item) = if mask_first {
            spawn_mask(&mut s);
            spawn_back(&mut s);
            (0, 1)
        } else {
            spawn_back(&mut s);
            spawn_mask(&mut s);
            (1, 0)
        };
        let [left, _] = s.render(SIZE);
        let order = if mask_first {
            "mask first"
        } else {
            "mask last"
        };
        // The masked quad spans x in [24, 40): its left half reads the alpha 0.2 texel.
        for x in 25..31 {
            let got = left.linear_at(x, 32).unwrap();
            assert_close(
                got,
                DVec4::new(0.0, 0.0, 1.0, 1.0),
                0.0,
                &format!("discarded ({x}), {order}"),
            );
            let c = left.coverage_at(x, 32).unwrap();
            assert_eq!(
                c.item, back_item,
                "discarded pixel {x} shows the back quad ({order})"
            );
        }
        for x in 33..39 {
            let got = left.linear_at(x, 32).unwrap();
            assert_close(
                got,
                DVec4::ONE,
                1e-12,
                &format!("kept ({x}), {order}: opaque white"),
            );
            let c = left.coverage_at(x, 32).unwrap();
            assert_eq!(
                c.item, mask_item,
                "kept pixel {x} shows the masked quad ({order})"
            );
        }
    }
}
