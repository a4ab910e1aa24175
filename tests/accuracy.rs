//! `eyelet accuracy` through its library function, on the software adapter this test binary
//! gets (`WGPU_BACKEND=vulkan`: lavapipe, `WGPU_BACKEND=gl`: llvmpipe). Without an adapter
//! it fails with the renderer's message; it never passes silently.

use eyelet::accuracy;
use eyelet::render::GpuContext;

#[test]
fn accuracy_check_prints_min_psnr_last_and_writes_report_and_images() {
    let gpu =
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let dir = std::env::temp_dir().join(format!("eyelet_accuracy_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let report = accuracy::run(&gpu, 96, &dir).unwrap();

    let table = report.table();
    let last = table.lines().last().unwrap();
    let value = last
        .strip_prefix("min PSNR: ")
        .and_then(|v| v.strip_suffix(" dB"))
        .unwrap_or_else(|| panic!("last line is {last:?}"));
    let min: f64 = if value == "inf" {
        f64::INFINITY
    } else {
        value.parse().unwrap()
    };
    assert_eq!(format!("{min:.2}"), format!("{:.2}", report.min_psnr()));
    // The GPU path is f32 over the same frame: it must be close to the f64 reference.
    assert!(min >= 40.0, "min PSNR {min} dB is too low:\n{table}");

    let scenes = eyelet_testkit::scenes::accuracy_scenes();
    assert!(scenes.len() >= 11);
    assert_eq!(report.rows.len(), scenes.len());
    let md = std::fs::read_to_string(dir.join("accuracy.md")).unwrap();
    assert!(md.contains(last), "accuracy.md holds the same minimum");
    for (scene, row) in scenes.iter().zip(&report.rows) {
        assert_eq!(row.scene, scene.name);
        assert!(table.contains(&scene.name));
        // Nothing hides behind the edge mask: every scene has pixels compared.
        assert!(
            row.metrics.compared_share > 0.2,
            "{}: {:?}",
            scene.name,
            row.metrics
        );
        for eye in ["left", "right"] {
            for kind in ["gpu", "reference", "diff"] {
                let name = format!("{}_{eye}_{kind}.png", accuracy::file_stem(&scene.name));
                assert!(md.contains(&name), "accuracy.md does not show {name}");
                let img = image::open(dir.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}"));
                assert_eq!((img.width(), img.height()), (96, 96), "{name}");
            }
        }
    }
    let mask = report
        .rows
        .iter()
        .find(|r| r.scene == "alpha mask")
        .unwrap();
    assert!(mask.has_mask && mask.metrics.mask_decided > 0, "{mask:?}");
    // The bound, judged where the decisions are made: on the masked footprint,
    // including the cut-out's contour that the edge mask of `compare` leaves out.
    let m = &mask.metrics;
    assert!(
        m.mask_disagreements * 1000 <= m.mask_decided,
        "{} of {} alpha-mask decisions differ from the reference (at most 0.1% allowed)",
        m.mask_disagreements,
        m.mask_decided
    );
    let _ = std::fs::remove_dir_all(&dir);
}
