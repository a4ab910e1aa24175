//! Geometry: a sphere covers its analytic silhouette, the two eyes see the expected
//! disparity, and a surface crossing the eye plane is clipped, not mangled.

mod common;

use common::*;
use eyelet_scene::*;
use glam::{DQuat, DVec2, DVec3, Vec3};
use std::f64::consts::FRAC_PI_2;

#[test]
fn tessellated_sphere_covers_its_analytic_silhouette_within_one_percent() {
    const SIZE: u32 = 256;
    let (r, d) = (0.5, 3.0);
    let mut s = Scene::new(0.0);
    // Pole towards the eye, so the outline is made by the 64 sectors.
    let placement =
        Transform::from_xyz(0.0, 0.0, -d).with_rotation(DQuat::from_rotation_x(FRAC_PI_2));
    s.spawn(
        Mesh::uv_sphere(r as f32, 64, 32),
        unlit(Vec3::ONE, 1.0),
        placement,
    );
    let [left, right] = s.render(SIZE);

    // The silhouette is a cone of half-angle asin(r/d) around the view axis; on the image
    // plane z = −1 that is a circle of radius tan(asin(r/d)) tangent units, and a 90° view
    // has SIZE/2 pixels per tangent unit.
    let focal_px = SIZE as f64 / 2.0;
    let radius_px = (r / d).asin().tan() * focal_px;
    let want = std::f64::consts::PI * radius_px * radius_px;
    for img in [&left, &right] {
        let got = covered_count(img) as f64;
        let rel = (got - want).abs() / want;
        println!(
            "sphere: {got} px covered, silhouette {want:.1} px ({:+.3}%)",
            (got - want) / want * 100.0
        );
        assert!(
            rel < 0.01,
            "covered {got} px, silhouette {want:.1} px: off by {:.2}%",
            rel * 100.0
        );
        let c = centroid(img);
        let centre = DVec2::splat(SIZE as f64 / 2.0);
        assert!(
            (c - centre).length() < 0.25,
            "centroid {c}, expected {centre}"
        );
    }
    assert_eq!(
        left.coverage, right.coverage,
        "with zero IPD both eyes see the same"
    );
}

#[test]
fn eyes_differ_by_the_expected_disparity() {
    const SIZE: u32 = 256;
    let (ipd, d) = (0.064, 2.0);
    let mut s = Scene::new(ipd);
    let placement =
        Transform::from_xyz(0.0, 0.0, -d).with_rotation(DQuat::from_rotation_x(FRAC_PI_2));
    s.spawn(
        Mesh::uv_sphere(0.15, 48, 24),
        unlit(Vec3::ONE, 1.0),
        placement,
    );
    let [left, right] = s.render(SIZE);

    // The left eye sits ipd/2 to the left, so it sees the object ipd/2 to its right, and the
    // right eye sees it as far to its left: a shift of b · focal / d pixels between the eyes.
    let focal_px = SIZE as f64 / 2.0;
    let want = ipd * focal_px / d;
    let (cl, cr) = (centroid(&left), centroid(&right));
    let got = cl.x - cr.x;
    println!("disparity: expected {want:.3} px, measured {got:.3} px");
    assert!(
        (got - want).abs() < 0.5,
        "disparity: expected {want:.3} px, got {got:.3} px"
    );
    assert!(
        (cl.y - cr.y).abs() < 0.1,
        "no vertical disparity: left {cl}, right {cr}"
    );
    let mid = (cl.x + cr.x) / 2.0;
    assert!(
        (mid - SIZE as f64 / 2.0).abs() < 0.5,
        "the pair is centred, got {mid}"
    );
}

#[test]
fn floor_crossing_the_eye_plane_is_clipped_and_covers_what_it_should() {
    const SIZE: u32 = 64;
    const HALF: f64 = 5.0;
    let mut s = Scene::new(0.0);
    // A 10 m floor 1 m below the eye, reaching 5 m behind it: every triangle has vertices
    // behind the eye (w < 0), which must be clipped at the near plane before the divide.
    s.spawn(
        Mesh::plane(2.0 * HALF as f32),
        unlit(Vec3::new(0.25, 0.5, 0.75), 1.0),
        Transform::from_xyz(0.0, -1.0, 0.0),
    );
    let [left, _] = s.render(SIZE);

    let want = unlit(Vec3::new(0.25, 0.5, 0.75), 1.0).base_color.as_dvec4();
    let (mut inside, mut outside) = (0, 0);
    for (x, y, i) in pixels(&left) {
        let px = left.linear[i];
        assert!(px.is_finite(), "pixel ({x}, {y}) is {px}");
        // Where the ray through the centre meets the floor (if it goes down at all).
        let ray = pixel_ray(x, y, SIZE);
        let hit = (ray.y < 0.0).then(|| ray * (1.0 / -ray.y));
        let inside_by =
            |m: f64| hit.is_some_and(|h: DVec3| h.x.abs() < HALF - m && -h.z < HALF - m);
        let covered = left.coverage[i].is_covered();
        if inside_by(0.1) {
            inside += 1;
            assert!(
                covered,
                "pixel ({x}, {y}) sees the floor at {:?} but is not covered",
                hit
            );
            assert_close(px, want, 1e-12, &format!("floor pixel ({x}, {y})"));
        } else if !inside_by(-0.1) {
            outside += 1;
            assert!(
                !covered,
                "pixel ({x}, {y}) misses the floor ({hit:?}) but is covered"
            );
        }
    }
    assert!(
        inside > 500 && outside > 500,
        "both kinds checked: {inside} in, {outside} out"
    );
}

#[test]
fn triangle_with_vertices_behind_and_beside_the_eye_renders_without_nan() {
    const SIZE: u32 = 32;
    let mut s = Scene::new(0.0);
    // One vertex 1 m in front, one exactly at the eye (w = 0), one behind (w < 0).
    let positions = vec![
        Vec3::new(0.0, -0.2, -1.0),
        Vec3::new(0.5, -0.2, 0.0),
        Vec3::new(-0.5, -0.2, 1.0),
    ];
    let mesh = Mesh::new(positions, vec![Vec3::Y; 3], vec![0, 1, 2]).expect("valid mesh");
    let material = Material {
        double_sided: true,
        ..unlit(Vec3::ONE, 1.0)
    };
    s.spawn(mesh, material, Transform::IDENTITY);
    let [left, right] = s.render(SIZE);
    for img in [&left, &right] {
        assert!(
            img.linear.iter().all(|p| p.is_finite()),
            "NaN or Inf in the image"
        );
        assert!(
            covered_count(img) > 0,
            "the part in front of the near plane is visible"
        );
    }
}
