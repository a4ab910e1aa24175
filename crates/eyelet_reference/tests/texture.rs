//! Texturing and interpolation: texels land on pixel centres under every wrap mode and
//! filter, bilinear filtering wraps texel by texel, and varyings are perspective-correct.

mod common;

use common::*;
use eyelet_scene::*;
use glam::{DQuat, DVec2, DVec3, DVec4, Vec2, Vec3, Vec4};

/// 16 px in a 90° view: at 2 m a pixel is 0.25 m, and the view axis is a pixel corner.
const SIZE: u32 = 16;
const DIST: f64 = 2.0;

/// A 4 × 4 texture whose texels all differ (sRGB bytes), sampled with `sampler`.
fn texture(sampler: Sampler) -> Texture {
    let mut bytes = Vec::new();
    for j in 0..4u8 {
        for i in 0..4u8 {
            bytes.extend([10 + 60 * i, 20 + 60 * j, 5 + 25 * (i + j), 255]);
        }
    }
    Texture::new(4, 4, bytes, sampler).expect("valid texture")
}

fn sampler(filter: FilterMode, wrap_u: WrapMode, wrap_v: WrapMode) -> Sampler {
    Sampler {
        wrap_u,
        wrap_v,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: None,
    }
}

/// A 3 m quad facing the eye whose UVs run from −1 to 2 (three copies of the texture per
/// axis, top-left UV (−1, −1)), so each of its 12 × 12 pixels holds one texel centre.
fn tiled_quad() -> Mesh {
    let h = 1.5;
    let positions = vec![
        Vec3::new(-h, -h, 0.0),
        Vec3::new(h, -h, 0.0),
        Vec3::new(h, h, 0.0),
        Vec3::new(-h, h, 0.0),
    ];
    let uvs = vec![
        Vec2::new(-1.0, 2.0),
        Vec2::new(2.0, 2.0),
        Vec2::new(2.0, -1.0),
        Vec2::new(-1.0, -1.0),
    ];
    Mesh::new(positions, vec![Vec3::Z; 4], vec![0, 1, 2, 0, 2, 3])
        .and_then(|m| m.with_uvs(uvs))
        .expect("valid mesh")
}

/// The wrap rule written out independently of the renderer: which copy of the texture an
/// index falls in, and where inside it.
fn wrapped(i: i64, mode: WrapMode) -> u32 {
    let copy = i.div_euclid(4);
    let within = i - 4 * copy;
    (match mode {
        WrapMode::Repeat => within,
        WrapMode::MirroredRepeat if copy % 2 != 0 => 3 - within,
        WrapMode::MirroredRepeat => within,
        WrapMode::ClampToEdge => i.clamp(0, 3),
    }) as u32
}

/// Renders the tiled quad offset by `offset` (metres) with `sampler`, unlit white.
fn render_tiled(sampler: Sampler, offset: DVec2) -> eyelet_reference::EyeImage {
    render_tiled_at(sampler, offset, DIST)
}

/// [`render_tiled`] at `dist` metres.
fn render_tiled_at(sampler: Sampler, offset: DVec2, dist: f64) -> eyelet_reference::EyeImage {
    let mut s = Scene::new(0.0);
    let tex = texture(sampler);
    let handle = s.texture(tex);
    let material = Material {
        base_color_texture: Some(handle),
        ..unlit(Vec3::ONE, 1.0)
    };
    s.spawn(
        tiled_quad(),
        material,
        Transform::from_xyz(offset.x, offset.y, -dist),
    );
    let [left, _] = s.render(SIZE);
    left
}

const WRAPS: [(WrapMode, WrapMode); 4] = [
    (WrapMode::Repeat, WrapMode::Repeat),
    (WrapMode::MirroredRepeat, WrapMode::MirroredRepeat),
    (WrapMode::ClampToEdge, WrapMode::ClampToEdge),
    (WrapMode::Repeat, WrapMode::MirroredRepeat),
];

#[test]
fn texels_land_on_pixel_centres_for_every_wrap_mode_and_filter() {
    for filter in [FilterMode::Nearest, FilterMode::Linear] {
        for (wu, wv) in WRAPS {
            let sampler = sampler(filter, wu, wv);
            let img = render_tiled(sampler, DVec2::ZERO);
            let bytes = texture(sampler).rgba8().to_vec();
            // The quad covers pixels 2..14; pixel 2 holds texel index −4 (u = −1).
            for py in 2..14u32 {
                for px in 2..14u32 {
                    let (i, j) = (px as i64 - 6, py as i64 - 6);
                    let want = texel_rgb(&bytes, 4, wrapped(i, wu), wrapped(j, wv));
                    let got = img.linear_at(px, py).unwrap();
                    let what = format!(
                        "{filter:?} {wu:?}/{wv:?}, pixel ({px}, {py}), texel index ({i}, {j})"
                    );
                    assert!(
                        img.coverage_at(px, py).unwrap().is_covered(),
                        "{what}: not covered"
                    );
                    assert_close(got, want, 1e-9, &what);
                }
            }
        }
    }
}

#[test]
fn bilinear_between_texels_averages_the_four_wrapped_neighbours() {
    for (wu, wv) in WRAPS {
        let sampler = sampler(FilterMode::Linear, wu, wv);
        // Half a pixel right and up: each pixel centre lands on a texel corner.
        let img = render_tiled(sampler, DVec2::new(0.125, 0.125));
        let bytes = texture(sampler).rgba8().to_vec();
        let t = |i: i64, j: i64| texel_rgb(&bytes, 4, wrapped(i, wu), wrapped(j, wv));
        // Centres strictly inside the shifted quad.
        for py in 2..=12u32 {
            for px in 3..=13u32 {
                let (i0, j0) = (px as i64 - 7, py as i64 - 6);
                let want = (t(i0, j0) + t(i0 + 1, j0) + t(i0, j0 + 1) + t(i0 + 1, j0 + 1)) * 0.25;
                let got = img.linear_at(px, py).unwrap();
                assert_close(
                    got,
                    want,
                    1e-9,
                    &format!("{wu:?}/{wv:?}, pixel ({px}, {py})"),
                );
            }
        }
    }
}

/// Magnified (two pixels a texel at 1 m) the tiled quad samples with `mag_filter`, minified
/// (two texels a pixel at 4 m) with `min_filter`, as a GPU decides from the footprint.
#[test]
fn the_footprint_picks_the_min_or_the_mag_filter() {
    let mixed = Sampler {
        mag_filter: FilterMode::Linear,
        min_filter: FilterMode::Nearest,
        ..sampler(FilterMode::Linear, WrapMode::Repeat, WrapMode::Repeat)
    };
    let only = |f| sampler(f, WrapMode::Repeat, WrapMode::Repeat);
    let offset = DVec2::new(0.03, 0.07);
    for (dist, want, what) in [
        (1.0, FilterMode::Linear, "magnified"),
        (4.0, FilterMode::Nearest, "minified"),
    ] {
        let got = render_tiled_at(mixed, offset, dist);
        let expected = render_tiled_at(only(want), offset, dist);
        let other = render_tiled_at(
            only(if want == FilterMode::Linear {
                FilterMode::Nearest
            } else {
                FilterMode::Linear
            }),
            offset,
            dist,
        );
        assert_eq!(
            got.srgb8, expected.srgb8,
            "{what}: expected {want:?} filtering"
        );
        assert_ne!(
            got.srgb8, other.srgb8,
            "{what}: the two filters should differ here"
        );
    }
}

/// A 2 m quad at 3 m, turned 70° about the vertical axis: a steep, foreshortened view.
fn steep_placement() -> Transform {
    Transform::from_xyz(0.0, 0.0, -3.0).with_rotation(DQuat::from_rotation_y(70f64.to_radians()))
}

/// The analytic UV where the ray through pixel `(x, y)` meets the steep quad, if it does
/// (with `margin` in UV inside the edges).
fn analytic_uv(x: u32, y: u32, size: u32, margin: f64) -> Option<DVec2> {
    let t = steep_placement();
    let normal = t.rotation * DVec3::Z;
    let ray = pixel_ray(x, y, size);
    let hit = ray * (t.translation.dot(normal) / ray.dot(normal));
    let local = t.rotation.inverse() * (hit - t.translation);
    let uv = DVec2::new(local.x / 2.0 + 0.5, 0.5 - local.y / 2.0);
    (uv.min_element() > margin && uv.max_element() < 1.0 - margin).then_some(uv)
}

#[test]
fn varyings_are_perspective_correct_on_a_steep_quad() {
    const SIZE: u32 = 64;
    let mut s = Scene::new(0.0);
    // Vertex colours carry the UVs, so the unlit output shows the interpolated varying in f64.
    let quad = Mesh::quad(2.0, 2.0);
    let colors = quad
        .uvs()
        .unwrap()
        .iter()
        .map(|uv| Vec4::new(uv.x, uv.y, 0.0, 1.0))
        .collect();
    let quad = quad.with_colors(colors).expect("valid colours");
    s.spawn(quad, unlit(Vec3::ONE, 1.0), steep_placement());
    let [left, _] = s.render(SIZE);

    let mut checked = 0;
    let mut affine_error = 0.0f64;
    for y in 0..SIZE {
        // Screen-affine interpolation along this row, from the quad's extent on it.
        let row: Vec<(u32, DVec2)> = (0..SIZE)
            .filter_map(|x| analytic_uv(x, y, SIZE, 0.0).map(|uv| (x, uv)))
            .collect();
        for &(x, _) in &row {
            let Some(uv) = analytic_uv(x, y, SIZE, 0.02) else {
                continue;
            };
            let got = left.linear_at(x, y).unwrap();
            let what = format!("pixel ({x}, {y})");
            assert!(
                left.coverage_at(x, y).unwrap().is_covered(),
                "{what}: not covered"
            );
            assert_close(got, DVec4::new(uv.x, uv.y, 0.0, 1.0), 1e-9, &what);
            checked += 1;
            if let (Some(first), Some(last)) = (row.first(), row.last())
                && last.0 > first.0
            {
                let s = (x - first.0) as f64 / (last.0 - first.0) as f64;
                let affine_u = first.1.x + (last.1.x - first.1.x) * s;
                affine_error = affine_error.max((affine_u - uv.x).abs());
            }
        }
    }
    assert!(checked > 100, "only {checked} pixels checked");
    assert!(
        affine_error > 0.05,
        "screen-affine UVs would be off by only {affine_error}: too gentle"
    );
}

#[test]
fn steep_textured_quad_samples_the_texel_under_the_analytic_uv() {
    const SIZE: u32 = 64;
    const N: u32 = 8;
    let mut bytes = Vec::new();
    for j in 0..N {
        for i in 0..N {
            bytes.extend([(30 * i) as u8, (30 * j) as u8, 200, 255]);
        }
    }
    let sampler = sampler(FilterMode::Nearest, WrapMode::Repeat, WrapMode::Repeat);
    let tex = Texture::new(N, N, bytes.clone(), sampler).expect("valid texture");
    let mut s = Scene::new(0.0);
    let handle = s.texture(tex);
    let material = Material {
        base_color_texture: Some(handle),
        ..unlit(Vec3::ONE, 1.0)
    };
    s.spawn(Mesh::quad(2.0, 2.0), material, steep_placement());
    let [left, _] = s.render(SIZE);

    let mut checked = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let Some(uv) = analytic_uv(x, y, SIZE, 0.01) else {
                continue;
            };
            let t = uv * N as f64;
            // Leave out centres within a tenth of a texel of a texel boundary.
            if (t - t.floor() - 0.5).abs().max_element() > 0.4 {
                continue;
            }
            let want = texel_rgb(&bytes, N, t.x as u32, t.y as u32);
            assert_close(
                left.linear_at(x, y).unwrap(),
                want,
                1e-12,
                &format!("pixel ({x}, {y}), uv {uv}"),
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} pixels checked");
}
