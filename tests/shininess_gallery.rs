//! The shininess_gallery example through its own code, headless: both eyes of each frame
//! show the lit red spheres, all 12 in view, with the two coloured lights.

#[allow(dead_code)]
#[path = "../examples/shininess_gallery.rs"]
mod shininess_gallery;

use clap::Parser;

#[test]
fn the_gallery_runs_headless_and_shows_twelve_lit_spheres() {
    let out = std::env::temp_dir().join(format!("eyelet_gallery_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let args = shininess_gallery::Args::try_parse_from([
        "shininess_gallery",
        "--mode",
        "headless",
        "--frames",
        "2",
        "--size",
        "96",
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap();
    shininess_gallery::run(args).unwrap();
    for eye in ["left", "right"] {
        let img = image::open(out.join(format!("frame_0001_{eye}.png")))
            .unwrap()
            .to_rgba8();
        let red = img
            .pixels()
            .filter(|p| p[0] as i32 > p[2] as i32 + 40)
            .count();
        assert!(
            red > 96 * 96 / 50,
            "{eye}: expected lit red spheres, {red} red pixels"
        );
    }
    let json = std::fs::read_to_string(out.join("stats.json")).unwrap();
    let stats: serde_json::Value = serde_json::from_str(&json).unwrap();
    for f in stats.as_array().unwrap() {
        assert_eq!(f["visible"], 12, "2 rows of 6 spheres in view: {f}");
        assert_eq!(f["lights"], 2, "the two coloured point lights: {f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
