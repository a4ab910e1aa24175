//! `eyelet bench skip`: each feature with (B) and without (A) it on the same scene, A and B
//! interleaved: the frame-time ratio B / A and the frame statistics that explain it. Where a
//! feature can be present but unused (an object behind the viewer that uses it, lights that
//! reach nothing), a third variant holds it unused, and the suite marks whether that costs
//! nothing: the same draw calls, texture binds, light-list entries and instances as the
//! scene without it, and a frame time within noise of it. The noise is measured: the first
//! row renders the same scene twice (A/A).

mod report;

use eyelet_render::{GpuContext, RendererSettings, StereoMode};
use eyelet_scene::{AlphaMode, ShadingModel};
use glam::Vec2;

use super::ab::{self, Measured, SceneRun, Variant};
use super::report::SuiteReport;
use super::scenes::{self, Look, Unused};
use super::{BenchError, BenchOptions};
pub use report::plot;

/// One row: its variants (0 = without, 1 = with), and which two of them, if any, show
/// that the feature costs nothing unused (`(base, unused)`).
struct Row {
    feature: &'static str,
    labels: [String; 2],
    runs: Vec<SceneRun>,
    zero: Option<(usize, usize, &'static str)>,
    note: Option<String>,
}

/// What one row measured.
pub(super) struct Outcome {
    feature: &'static str,
    labels: [String; 2],
    /// The row's runs without its unused variant (0 = without, 1 = with).
    m: Vec<Measured>,
    /// What the unused variant holds, where the row has one.
    zero: Option<&'static str>,
    /// The base and the unused variant, measured as a pair of their own.
    zero_m: Option<[Measured; 2]>,
    note: Option<String>,
}

impl Outcome {
    fn ratio(&self) -> f64 {
        ab::ratio(&self.m[0], &self.m[1])
    }
}

fn run_of(
    gpu: &GpuContext,
    o: &BenchOptions,
    name: &str,
    scene: eyelet_testkit::scenes::TestScene,
    stereo: StereoMode,
) -> R<SceneRun> {
    let settings = RendererSettings {
        stereo,
        ..RendererSettings::default()
    };
    SceneRun::new(gpu, name, scene, settings, o.size)
}

fn wall(gpu: &GpuContext, o: &BenchOptions, name: &str, look: Look, unused: Unused) -> R<SceneRun> {
    run_of(gpu, o, name, scenes::wall(look, unused), StereoMode::Auto)
}

pub(super) type R<T> = std::result::Result<T, BenchError>;

/// Meshes of the replayed-draws row's scene, each its own draw.
const SHELF: usize = 200;

/// The rows, built (each scene has run its systems once).
fn rows(gpu: &GpuContext, o: &BenchOptions) -> R<Vec<Row>> {
    let bare = Look::default();
    let mut rows = Vec::new();
    let feature_row =
        |feature, labels: [&str; 2], with: Look, base: Look, unused: Look| -> R<Row> {
            Ok(Row {
                feature,
                labels: labels.map(str::to_owned),
                runs: vec![
                    wall(gpu, o, labels[0], base, Unused::None)?,
                    wall(gpu, o, labels[1], with, Unused::None)?,
                    wall(gpu, o, "unused", base, Unused::CubeBehind(unused))?,
                ],
                zero: Some((0, 2, "an object using it, behind the viewer")),
                note: None,
            })
        };
    rows.push(Row {
        feature: "A/A (noise)",
        labels: ["wall".into(), "wall again".into()],
        runs: vec![
            wall(gpu, o, "wall", bare, Unused::None)?,
            wall(gpu, o, "wall again", bare, Unused::None)?,
        ],
        zero: None,
        note: Some("the same scene twice: the spread of a ratio that should be 1".into()),
    });
    let textured = Look {
        textured: true,
        ..bare
    };
    rows.push(feature_row(
        "textures",
        ["untextured", "textured"],
        textured,
        bare,
        textured,
    )?);
    let blended = Look {
        cubes_alpha: AlphaMode::Blend,
        ..bare
    };
    rows.push(feature_row(
        "blending",
        ["opaque cubes", "blended cubes"],
        blended,
        bare,
        blended,
    )?);
    let masked = Look {
        cubes_alpha: AlphaMode::Mask(0.5),
        ..textured
    };
    rows.push(feature_row(
        "alpha masking",
        ["textured opaque cubes", "textured masked cubes"],
        masked,
        textured,
        masked,
    )?);
    let shiny = Look {
        model: ShadingModel::BlinnPhong,
        ..bare
    };
    rows.push(feature_row(
        "specular",
        ["Lambert", "Blinn-Phong"],
        shiny,
        bare,
        shiny,
    )?);
    rows.push(Row {
        feature: "many lights",
        labels: ["1 light".into(), "64 lights".into()],
        runs: vec![
            wall(gpu, o, "1 light", bare, Unused::None)?,
            wall(
                gpu,
                o,
                "64 lights",
                Look { lights: 64, ..bare },
                Unused::None,
            )?,
            wall(gpu, o, "unused", bare, Unused::LightsOutOfReach(63))?,
        ],
        zero: Some((0, 2, "63 more lights that reach no visible object")),
        note: None,
    });
    if gpu.caps.multiview_feature {
        let forced = gpu.caps.multiview_broken.as_ref().map(|why| {
            format!("multiview forced (under Auto the renderer would not use it: {why})")
        });
        rows.push(Row {
            feature: "multiview",
            labels: ["two passes".into(), "multiview".into()],
            runs: vec![
                wall(gpu, o, "two passes", bare, Unused::None)?.with_stereo(StereoMode::TwoPass),
                wall(gpu, o, "multiview", bare, Unused::None)?
                    .with_stereo(StereoMode::ForceMultiview),
            ],
            zero: None,
            note: forced,
        });
    }
    let n = 1_000;
    rows.push(Row {
        feature: "culling",
        labels: ["1000 cubes in view".into(), "900 of them behind".into()],
        runs: vec![
            run_of(
                gpu,
                o,
                "in view",
                scenes::block_scene(n, |_| false),
                StereoMode::Auto,
            )?,
            run_of(
                gpu,
                o,
                "behind",
                scenes::block_scene(n, |i| i % 10 != 0),
                StereoMode::Auto,
            )?,
            wall(gpu, o, "wall", bare, Unused::None)?,
            wall(gpu, o, "unused", bare, Unused::CubesBehind(n))?,
        ],
        zero: Some((2, 3, "1000 cubes behind the viewer (the wall scene)")),
        note: None,
    });
    let plain_block = |occlusion| {
        let mut s = scenes::block_scene(n, |_| false);
        scenes::with_occlusion(&mut s, occlusion);
        run_of(gpu, o, "block", s, StereoMode::Auto)
    };
    let (block_off, block_on) = (plain_block(false)?, plain_block(true)?);
    rows.push(Row {
        feature: "occlusion culling",
        labels: [
            "wall before 1000 cubes, off".into(),
            "wall before 1000 cubes, on".into(),
        ],
        runs: vec![
            run_of(
                gpu,
                o,
                "off",
                scenes::walled_block_scene(n, false),
                StereoMode::Auto,
            )?,
            run_of(
                gpu,
                o,
                "on",
                scenes::walled_block_scene(n, true),
                StereoMode::Auto,
            )?,
            block_off,
            block_on,
        ],
        zero: Some((2, 3, "on, with nothing big enough to occlude (1000 cubes)")),
        note: None,
    });
    let masked_wall = || {
        let mut s = scenes::wall(bare, Unused::None);
        s.world.insert_resource(scenes::lens_mask(Vec2::ONE, 32));
        s.update();
        s
    };
    rows.push(Row {
        feature: "visibility mask",
        labels: ["no mask".into(), "lens-shaped hidden mesh".into()],
        runs: vec![
            wall(gpu, o, "no mask", bare, Unused::None)?,
            run_of(gpu, o, "mask", masked_wall(), StereoMode::Auto)?,
        ],
        zero: None,
        note: None,
    });
    // Only where the renderer clips (the fragment stage writes the depth, GL's path, and
    // the device has clip distances): elsewhere both variants would be the same frame.
    if gpu.caps.clip_distances && gpu.caps.depth_precision_lost.is_some() {
        let depth_only = RendererSettings {
            clip_hidden_area: false,
            ..RendererSettings::default()
        };
        rows.push(Row {
            feature: "the mask's clip planes",
            labels: [
                "lens mask, its depth alone".into(),
                "lens mask, draws clipped to its octagon".into(),
            ],
            runs: vec![
                SceneRun::new(gpu, "mask, depth alone", masked_wall(), depth_only, o.size)?,
                run_of(gpu, o, "mask, clipped", masked_wall(), StereoMode::Auto)?,
            ],
            zero: None,
            note: Some("the GPU ms columns of skip.csv show the fragment work it saves".into()),
        });
    }
    rows.push(Row {
        feature: "change-detected uploads",
        labels: [
            "1000 cubes static".into(),
            "every transform changing".into(),
        ],
        runs: vec![
            run_of(
                gpu,
                o,
                "static",
                scenes::block_scene(n, |_| false),
                StereoMode::Auto,
            )?,
            run_of(
                gpu,
                o,
                "moving",
                scenes::block_scene(n, |_| false),
                StereoMode::Auto,
            )?
            .with_step(scenes::move_all),
        ],
        zero: None,
        note: None,
    });
    let block = |share_materials| {
        let settings = RendererSettings {
            share_materials,
            ..RendererSettings::default()
        };
        SceneRun::new(
            gpu,
            "block",
            scenes::block_scene(n, |_| false),
            settings,
            o.size,
        )
    };
    rows.push(Row {
        feature: "one material read per draw",
        labels: [
            "1000 cubes, each slot's material".into(),
            "1000 cubes, the draw's one material".into(),
        ],
        runs: vec![block(false)?, block(true)?],
        zero: None,
        note: Some(
            "the cubes share one material: read once per draw from a uniform entry instead \
             of per fragment from each instance's slot"
                .into(),
        ),
    });
    let shelf = |settings: RendererSettings| {
        SceneRun::new(gpu, "shelf", scenes::mesh_shelf(SHELF), settings, o.size)
    };
    let recorded = RendererSettings {
        replay_draws: false,
        ..RendererSettings::default()
    };
    rows.push(Row {
        feature: "replayed draws",
        labels: [
            format!("{SHELF} meshes, every draw recorded"),
            format!("{SHELF} meshes, draws replayed from a bundle"),
        ],
        runs: vec![shelf(recorded)?, shelf(RendererSettings::default())?],
        zero: None,
        note: Some(
            "a still scene of one draw per mesh, whose passes draw the same commands every \
             frame: the CPU's time (the mark; `a_cpu_ms` and `b_cpu_ms` in skip.csv) is what \
             it saves"
                .into(),
        ),
    });
    let own_buffers = RendererSettings {
        share_mesh_buffers: false,
        ..RendererSettings::default()
    };
    rows.push(Row {
        feature: "shared mesh buffers",
        labels: [
            format!("{SHELF} meshes, buffers of their own"),
            format!("{SHELF} meshes in shared buffers"),
        ],
        runs: vec![shelf(own_buffers)?, shelf(RendererSettings::default())?],
        zero: None,
        note: Some(
            "the replayed-draws row's shelf, its draws replayed in both: each mesh's vertex \
             and index buffers bound for its draw, against the buffers all its meshes share \
             bound once a pass (`buffer_binds` in skip.csv); the CPU's time is the mark"
                .into(),
        ),
    });
    rows.push(Row {
        feature: "still frames left in their targets",
        labels: [
            format!("{SHELF} meshes, every frame drawn"),
            format!("{SHELF} meshes, a still frame's image left in its targets"),
        ],
        runs: vec![
            shelf(RendererSettings::default())?,
            shelf(RendererSettings::default())?.reusing_still_frames(),
        ],
        zero: None,
        note: Some(
            "the replayed-draws row's shelf, standing still before a still head: drawn every \
             frame (its draws replayed) against the engine's default, which records and \
             submits nothing while the targets hold the frame's image (`reused` frames; the \
             GPU does no work)"
                .into(),
        ),
    });
    Ok(rows)
}

/// Runs the suite.
pub fn run(gpu: &GpuContext, o: &BenchOptions) -> R<SuiteReport> {
    let mut rows = rows(gpu, o)?;
    let per_run = (o.frames.warm_up + o.frames.measured) as u64;
    // A row with an unused variant measures its runs but that one, then the base and the
    // unused variant again as a pair of their own.
    let total: u64 = rows
        .iter()
        .map(|r| (r.runs.len() as u64 + u64::from(r.zero.is_some())) * per_run)
        .sum();
    let bar = o.bar(total, "bench skip");
    let mut results = Vec::new();
    for row in &mut rows {
        bar.set_message(row.feature);
        let unused = row.zero.map(|(_, j, _)| j);
        let mut vs: Vec<&mut dyn Variant> = row
            .runs
            .iter_mut()
            .enumerate()
            .filter(|&(i, _)| Some(i) != unused)
            .map(|(_, r)| r as &mut dyn Variant)
            .collect();
        let m = ab::interleave(&mut vs, o.frames, &bar)?;
        // Base and unused alternate alone: each frame of either follows one of the other,
        // never the feature's own (a heavy frame, such as 64 lights' 70 ms, leaves the
        // frame after it colder, and that one alone would pay for it).
        let zero_m = match row.zero {
            Some((i, j, _)) => {
                let (lo, hi) = row.runs.split_at_mut(i.max(j));
                let (base, unused) = if i < j {
                    (&mut lo[i], &mut hi[0])
                } else {
                    (&mut hi[0], &mut lo[j])
                };
                let mut pair: [&mut dyn Variant; 2] = [base, unused];
                let mut m = ab::interleave(&mut pair, o.frames, &bar)?.into_iter();
                Some([m.next().expect("base"), m.next().expect("unused")])
            }
            None => None,
        };
        results.push(Outcome {
            feature: row.feature,
            labels: row.labels.clone(),
            m,
            zero: row.zero.map(|(_, _, what)| what),
            zero_m,
            note: row.note.take(),
        });
    }
    bar.finish_and_clear();
    Ok(report::report(gpu, o, &results))
}
