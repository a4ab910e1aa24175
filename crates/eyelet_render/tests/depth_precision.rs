//! Depth precision: two surfaces a small gap apart, from 0.1 m to 10 km, resolve as a float
//! reversed-Z depth buffer resolves them, on every backend: where the rasterized depth loses
//! the precision (wgpu's GL backend rewrites clip z as 2z − w), the start-up probe sees it and
//! the pipelines write the depth from the fragment stage.
//!
//! The gaps are twice the depth buffer's resolution at each distance. The depth of a point
//! `d` metres ahead is `near / d` in f32, and two depths are told apart when they differ by
//! more than one float step `ulp(near / d)`; `near·gap / d²` is that step when
//! `gap = d · ulp(near/d) / (near/d)`, between 2⁻²⁴ d and 2⁻²³ d by where `near / d` falls in
//! its binade (Vulkan's resolution). Each gap is twice that, rounded up to a whole number of
//! f32 steps of `d`, so both surfaces' positions are exact relative to the render origin and
//! what is measured is the depth buffer, not the rounding of positions (at 10 km one f32 step
//! of the position is 1e-3 m, about the depth's resolution there).

mod common;

use common::*;
use eyelet_render::{GpuContext, Renderer, RendererSettings, read_eyes};
use eyelet_scene::{AlphaMode, Material, Mesh, ShadingModel, StereoView, Transform};
use eyelet_testkit::scenes::{EYE_HEIGHT, TestScene};
use glam::{Vec3, Vec4};

/// The distances tested, metres: each pair is one trial of the depth path's rounding, so
/// two a decade.
const DISTANCES: [f64; 11] = [
    0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1_000.0, 3_000.0, 10_000.0,
];

/// The share of covered pixels the nearer surface must win.
const MIN_SHARE: f64 = 0.999;

/// The next f32 above `x` minus `x`.
fn ulp(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1) - x
}

/// The depth buffer's resolution (metres) at distance `d` with near plane `near`: the gap
/// whose depths differ by one f32 step, `d · ulp(near/d) / (near/d)`.
fn resolution(d: f64, near: f64) -> f64 {
    let depth = (near / d) as f32;
    d * f64::from(ulp(depth)) / f64::from(depth)
}

/// The gap (metres) tested at distance `d`: twice the [`resolution`], rounded up to whole
/// f32 steps of `d` (2–3.2 times the resolution here).
fn gap(d: f64, near: f64) -> f64 {
    let step = f64::from(ulp(d as f32));
    (2.0 * resolution(d, near) / step).ceil() * step
}

const NEAR_COLOR: Vec4 = Vec4::new(0.0, 1.0, 0.0, 1.0);
const FAR_COLOR: Vec4 = Vec4::new(1.0, 0.0, 0.0, 1.0);

/// A square of half-size `h` at local depth `z`, facing +Z, in `color`.
fn square(h: f32, z: f32) -> (Vec<Vec3>, Vec<u32>) {
    let p = vec![
        Vec3::new(-h, -h, z),
        Vec3::new(h, -h, z),
        Vec3::new(h, h, z),
        Vec3::new(-h, h, z),
    ];
    (p, vec![0, 1, 2, 0, 2, 3])
}

/// One mesh holding both surfaces of a pair `gap` apart, the nearer at local z = 0: the
/// triangles of the one drawn first come first (primitive order is draw order), so with the
/// far one first the near one must pass `Greater` against it (a tie loses), and with the near
/// one first the far one must fail.
fn pair_mesh(h: f32, gap: f32, far_first: bool) -> Mesh {
    let near = (square(h, 0.0), NEAR_COLOR);
    let far = (square(h, -gap), FAR_COLOR);
    let layers = if far_first { [far, near] } else { [near, far] };
    let (mut positions, mut indices, mut colors) = (Vec::new(), Vec::new(), Vec::new());
    for ((p, i), color) in layers {
        let base = positions.len() as u32;
        indices.extend(i.iter().map(|i| i + base));
        colors.extend([color; 4]);
        positions.extend(p);
    }
    let normals = vec![Vec3::Z; positions.len()];
    Mesh::new(positions, normals, indices)
        .and_then(|m| m.with_colors(colors))
        .expect("a valid pair mesh")
}

/// The pair at distance `d` straight ahead of the default view, covering its middle, drawn
/// with `alpha_mode`.
fn pair_scene(d: f64, far_first: bool, alpha_mode: AlphaMode) -> TestScene {
    let near = StereoView::default().near;
    let gap = gap(d, near);
    let mut s = TestScene::new(format!(
        "pair at {d} m, {gap:.3e} m ({:.1} × the resolution) apart, {} first, {alpha_mode:?}",
        gap / resolution(d, near),
        if far_first { "far" } else { "near" }
    ));
    let material = Material {
        alpha_mode,
        ..Material::new(ShadingModel::Unlit, Vec3::ONE)
    };
    let mesh = pair_mesh(0.6 * d as f32, gap as f32, far_first);
    s.add(mesh, material, Transform::from_xyz(0.0, EYE_HEIGHT, -d));
    s.update();
    s
}

/// A blended square (near colour) `gap` in front of, or behind, an opaque one (far colour) at
/// distance `d`: blending draws after the opaque pass, so in front it must pass `Greater`
/// against the opaque depth, and behind it must fail. Returns the scene and whether the
/// blended one is nearer.
fn blend_scene(d: f64, blend_in_front: bool) -> TestScene {
    let near = StereoView::default().near;
    let gap = gap(d, near);
    let mut s = TestScene::new(format!(
        "blended square {gap:.3e} m {} an opaque one at {d} m",
        if blend_in_front { "before" } else { "behind" }
    ));
    let h = 0.6 * d as f32;
    let blend_z = if blend_in_front { -d } else { -d - gap };
    let opaque_z = if blend_in_front { -d - gap } else { -d };
    let unlit = |color: Vec4, alpha_mode| Material {
        base_color: color,
        alpha_mode,
        ..Material::new(ShadingModel::Unlit, Vec3::ONE)
    };
    s.add(
        Mesh::quad(2.0 * h, 2.0 * h),
        unlit(NEAR_COLOR, AlphaMode::Blend),
        Transform::from_xyz(0.0, EYE_HEIGHT, blend_z),
    );
    s.add(
        Mesh::quad(2.0 * h, 2.0 * h),
        unlit(FAR_COLOR, AlphaMode::Opaque),
        Transform::from_xyz(0.0, EYE_HEIGHT, opaque_z),
    );
    s.update();
    s
}

/// Of both eyes' covered pixels, the share where the near colour wins (green over red).
fn near_share(ctx: &GpuContext, scene: &TestScene, samples: u32) -> f64 {
    let settings = RendererSettings {
        sample_count: samples,
        ..Default::default()
    };
    let mut r = Renderer::new(ctx, settings);
    let eyes =
        eyelet_render::EyeTextures::new(ctx, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
            .expect("eye textures");
    r.render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", scene.name));
    let images = read_eyes(ctx, &eyes.texture).expect("readback");
    let (mut covered, mut near) = (0usize, 0usize);
    for px in images.iter().flat_map(|i| i.rgba8.iter()) {
        if px[0] > 128 || px[1] > 128 {
            covered += 1;
            near += usize::from(px[1] > px[0]);
        }
    }
    assert!(
        covered > (SIZE * SIZE) as usize / 4,
        "{}: the pair covers {covered} pixels of both eyes, expected more than a quarter of one",
        scene.name
    );
    near as f64 / covered as f64
}

/// `ctx` with the depth written by the fragment stage forced on or off.
fn forced(fragment_depth: bool) -> GpuContext {
    let mut c = ctx().clone();
    c.caps.depth_precision_lost = fragment_depth.then(|| "forced by the test".into());
    c
}

/// The share the near surface wins at each distance, both draw orders and `samples`, on `c`;
/// the failures against [`MIN_SHARE`] as messages.
fn pairs(c: &GpuContext, label: &str, samples: u32, alpha_mode: AlphaMode) -> Vec<String> {
    let mut failures = Vec::new();
    for d in DISTANCES {
        for far_first in [true, false] {
            let scene = pair_scene(d, far_first, alpha_mode);
            let share = near_share(c, &scene, samples);
            eprintln!(
                "[{}] {label}, {samples} sample(s): {}: near wins {:.2}%",
                c.backend_name(),
                scene.name,
                100.0 * share
            );
            if share < MIN_SHARE {
                failures.push(format!(
                    "{label}, {samples} sample(s), {}: the near surface won {:.2}% of the \
                     pixels, expected at least {:.1}%",
                    scene.name,
                    100.0 * share,
                    100.0 * MIN_SHARE
                ));
            }
        }
    }
    failures
}

#[test]
fn surfaces_twice_the_float_depth_resolution_apart_resolve_from_10_cm_to_10_km() {
    let c = ctx();
    let label = if c.caps.depth_precision_lost.is_some() {
        "as probed (fragment depth)"
    } else {
        "as probed (rasterized depth)"
    };
    let mut failures = pairs(c, label, 1, AlphaMode::Opaque);
    failures.extend(pairs(c, label, 4, AlphaMode::Opaque));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fragment_depth_resolves_as_finely_on_every_backend_opaque_masked_and_msaa() {
    let c = forced(true);
    let mut failures = pairs(&c, "fragment depth", 1, AlphaMode::Opaque);
    failures.extend(pairs(&c, "fragment depth, masked", 1, AlphaMode::Mask(0.5)));
    failures.extend(pairs(&c, "fragment depth", 4, AlphaMode::Opaque));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn blended_surfaces_are_depth_tested_at_full_precision() {
    let c = ctx();
    let mut failures = Vec::new();
    for d in DISTANCES {
        for in_front in [true, false] {
            let scene = blend_scene(d, in_front);
            let share = near_share(c, &scene, 1);
            let want = if in_front { share } else { 1.0 - share };
            eprintln!(
                "[{}] {}: the nearer wins {:.2}%",
                c.backend_name(),
                scene.name,
                100.0 * want
            );
            if want < MIN_SHARE {
                failures.push(format!(
                    "{}: the nearer surface won {:.2}% of the pixels, expected at least {:.1}%",
                    scene.name,
                    100.0 * want,
                    100.0 * MIN_SHARE
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn where_the_probe_reports_lost_precision_the_rasterized_depth_fails_the_pairs() {
    if ctx().caps.depth_precision_lost.is_none() {
        eprintln!(
            "[{}] the rasterized depth holds: nothing to show",
            ctx().backend_name()
        );
        return;
    }
    let failures = pairs(&forced(false), "rasterized depth", 1, AlphaMode::Opaque);
    assert!(
        !failures.is_empty(),
        "the probe reported lost depth precision ({:?}), but the rasterized depth resolved \
         every pair: expected at least one pair lost",
        ctx().caps.depth_precision_lost
    );
}

#[test]
fn the_depth_probe_reports_lost_precision_on_gl_and_not_on_vulkan() {
    let caps = &ctx().caps;
    eprintln!(
        "[{}] depth probe: {}",
        ctx().backend_name(),
        caps.depth_precision_lost
            .as_deref()
            .unwrap_or("the rasterized depth holds")
    );
    match caps.backend {
        wgpu::Backend::Gl => assert!(
            caps.depth_precision_lost.is_some(),
            "on GL ({}) expected the depth probe to report lost precision, got none",
            caps.adapter_name
        ),
        wgpu::Backend::Vulkan => assert_eq!(
            caps.depth_precision_lost, None,
            "on Vulkan ({}) expected the rasterized depth to hold",
            caps.adapter_name
        ),
        other => eprintln!("{other:?}: {:?}", caps.depth_precision_lost),
    }
}
