//! Mipmap chains made when a texture is created: level sizes for any size, linear-space
//! averaging of sRGB colour, constant images staying constant, alpha averaged linearly.

use eyelet_scene::{FilterMode, Sampler, Texture, generate_mipmaps, mip_level_count};

fn texture(width: u32, height: u32, rgba8: Vec<u8>) -> Texture {
    Texture::new(width, height, rgba8, Sampler::default()).expect("valid texture")
}

fn filled(width: u32, height: u32, texel: [u8; 4]) -> Texture {
    texture(width, height, texel.repeat((width * height) as usize))
}

fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb8(x: f64) -> u8 {
    let s = if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5).floor() as u8
}

fn sizes(t: &Texture) -> Vec<(u32, u32)> {
    t.levels().map(|l| (l.width, l.height)).collect()
}

#[test]
fn npot_levels_halve_rounding_down_to_one_by_one() {
    let t = filled(13, 5, [10, 20, 30, 255]);
    let want = vec![(13, 5), (6, 2), (3, 1), (1, 1)];
    assert_eq!(sizes(&t), want, "13×5 chain");
    assert_eq!(t.level_count(), 4);
    for l in t.levels() {
        assert_eq!(
            l.rgba8.len(),
            (l.width * l.height * 4) as usize,
            "level {}×{} holds its bytes",
            l.width,
            l.height
        );
    }
    assert!(t.level(4).is_none(), "no level past 1×1");
    let t = filled(211, 211, [0, 0, 0, 255]);
    assert_eq!(t.level_count(), 8, "211 → 105 → 52 → 26 → 13 → 6 → 3 → 1");
    assert_eq!(t.level(7).map(|l| (l.width, l.height)), Some((1, 1)));
}

#[test]
fn one_by_n_textures_keep_width_one() {
    let t = filled(1, 9, [1, 2, 3, 4]);
    assert_eq!(sizes(&t), vec![(1, 9), (1, 4), (1, 2), (1, 1)]);
    let t = filled(7, 1, [1, 2, 3, 4]);
    assert_eq!(sizes(&t), vec![(7, 1), (3, 1), (1, 1)]);
    let t = filled(1, 1, [1, 2, 3, 4]);
    assert_eq!(sizes(&t), vec![(1, 1)], "a 1×1 texture is its own chain");
    assert_eq!(mip_level_count(1, 1), 1);
    assert_eq!(mip_level_count(256, 1), 9);
}

#[test]
fn a_2x2_srgb_level_1_is_the_linear_mean_re_encoded() {
    let codes = [0u8, 255, 188, 60];
    let bytes: Vec<u8> = codes.iter().flat_map(|&c| [c, c, c, 255]).collect();
    let t = texture(2, 2, bytes);
    let mean = codes
        .iter()
        .map(|&c| srgb_to_linear(c as f64 / 255.0))
        .sum::<f64>()
        / 4.0;
    let want = linear_to_srgb8(mean);
    let got = t.level(1).expect("level 1").rgba8;
    assert_eq!(
        got,
        &[want, want, want, 255],
        "expected the linear mean {mean:.5} encoded as sRGB {want}"
    );
    // Averaging the codes themselves would give 126, visibly darker.
    assert_ne!(want, 126);
    assert_eq!(
        want, 167,
        "sRGB code of the linear mean 0.387 of 0, 1, 0.503, 0.045"
    );
}

#[test]
fn linear_data_averages_as_stored() {
    let bytes: Vec<u8> = [0u8, 255, 100, 50]
        .iter()
        .flat_map(|&c| [c, c, c, 255])
        .collect();
    let chain = generate_mipmaps(2, 2, &bytes, false);
    // (0 + 255 + 100 + 50) / 4 = 101.25 → 101.
    assert_eq!(chain, vec![101, 101, 101, 255]);
}

#[test]
fn constant_textures_stay_constant_at_every_level() {
    for (w, h) in [(16, 16), (13, 5), (1, 9), (211, 211), (3, 3)] {
        let texel = [37, 188, 250, 91];
        let t = filled(w, h, texel);
        for (k, l) in t.levels().enumerate() {
            assert!(
                l.rgba8.chunks_exact(4).all(|c| c == texel),
                "{w}×{h} level {k} ({}×{}): expected every texel {texel:?}",
                l.width,
                l.height
            );
        }
    }
}

#[test]
fn alpha_is_averaged_linearly_and_colour_is_not_weighted_by_it() {
    // One opaque white texel, three transparent black ones.
    let mut bytes = vec![0u8; 16];
    bytes[..4].copy_from_slice(&[255, 255, 255, 255]);
    let t = texture(2, 2, bytes);
    let l1 = t.level(1).expect("level 1").rgba8;
    assert_eq!(
        l1[3], 64,
        "alpha: expected (255 + 0 + 0 + 0) / 4 = 63.75 → 64"
    );
    let want = linear_to_srgb8(0.25);
    assert_eq!(
        &l1[..3],
        &[want; 3],
        "colour: the straight linear mean 0.25"
    );
}

#[test]
fn odd_sizes_weigh_the_shared_middle_texel_by_its_overlap() {
    // 3×1 → 1×1 covers all three texels equally; a 5×1 row → 2 texels of 2.5 each,
    // the middle texel split between them.
    let row: Vec<u8> = [0u8, 0, 255, 255, 255]
        .iter()
        .flat_map(|&a| [0, 0, 0, a])
        .collect();
    let chain = generate_mipmaps(5, 1, &row, true);
    // Level 1 alpha: (0·1 + 0·1 + 255·½)/2.5 = 51, (255·½ + 255 + 255)/2.5 = 255.
    assert_eq!(chain[3], 51);
    assert_eq!(chain[7], 255);
    // Level 2 (1×1) averages level 1's two bytes: (51 + 255)/2 = 153.
    assert_eq!(chain[11], 153);
    assert_eq!(chain.len(), 12, "5×1 has levels 2×1 and 1×1 after level 0");
}

#[test]
fn the_chain_adds_about_a_third_to_host_memory() {
    let t = filled(256, 256, [1, 2, 3, 4]);
    assert_eq!(t.rgba8().len(), 262_144, "level 0 alone");
    assert_eq!(t.bytes_with_mipmaps(), 262_144 + 87_380);
    let ratio = t.bytes_with_mipmaps() as f64 / t.rgba8().len() as f64;
    assert!(
        (ratio - 4.0 / 3.0).abs() < 0.001,
        "expected about 4/3, got {ratio}"
    );
}

#[test]
fn the_default_sampler_is_gltfs_trilinear_repeat() {
    let s = Sampler::default();
    assert_eq!(s.mag_filter, FilterMode::Linear);
    assert_eq!(s.min_filter, FilterMode::Linear);
    assert_eq!(s.mipmap_filter, Some(FilterMode::Linear));
    assert_eq!(s.wrap_u, eyelet_scene::WrapMode::Repeat);
}
