//! The WGSL's copies of Rust constants (`shaders/lighting.wgsl`) hold the values the Rust
//! lighting model and renderer use: one definition in Rust, checked here, so the GPU and
//! the reference cannot drift apart. No GPU needed: the shader is parsed with naga.

use eyelet_render::{PipelineKey, shader_source};
use eyelet_scene::{DrawFeatures, DrawPass, ShadingModel};
use eyelet_shading::LightKind;
use eyelet_shading::lighting::{
    HALFWAY_EPSILON, MIN_CONE_COS_DELTA, MIN_LIGHT_DISTANCE, SPECULAR_GATE_WIDTH,
};

/// The constants a pipeline's WGSL declares, by name, as naga evaluated them.
fn wgsl_constants() -> Vec<(String, naga::Literal)> {
    let features = DrawFeatures {
        pass: DrawPass::Opaque,
        model: ShadingModel::BlinnPhong,
        textured: false,
        vertex_colors: false,
        double_sided: false,
        mirrored: false,
        ..DrawFeatures::default()
    };
    let key = PipelineKey::new(&features, false, 1, wgpu::TextureFormat::Rgba8UnormSrgb);
    let src = shader_source(&key);
    let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| {
        panic!(
            "the pipeline's WGSL does not parse: {}",
            e.emit_to_string(&src)
        )
    });
    module
        .constants
        .iter()
        .filter_map(|(_, c)| match module.global_expressions[c.init] {
            naga::Expression::Literal(value) => Some((c.name.clone()?, value)),
            _ => None,
        })
        .collect()
}

fn wgsl_constant(constants: &[(String, naga::Literal)], name: &str) -> naga::Literal {
    constants
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| *v)
        .unwrap_or_else(|| {
            panic!("expected a constant {name} in shaders/lighting.wgsl, found none")
        })
}

#[test]
fn wgsl_float_constants_equal_the_rust_lighting_models() {
    let constants = wgsl_constants();
    let expected = [
        ("MIN_LIGHT_DISTANCE", MIN_LIGHT_DISTANCE as f32),
        ("MIN_CONE_COS_DELTA", MIN_CONE_COS_DELTA as f32),
        ("HALFWAY_EPSILON", HALFWAY_EPSILON as f32),
        ("SPECULAR_GATE_WIDTH", SPECULAR_GATE_WIDTH as f32),
        ("F32_MAX", f32::MAX),
    ];
    let mut misses = Vec::new();
    for (name, rust) in expected {
        let got = wgsl_constant(&constants, name);
        if got != naga::Literal::F32(rust) {
            misses.push(format!(
                "{name}: expected {rust:e}f (Rust), got {got:?} (WGSL)"
            ));
        }
    }
    assert!(
        misses.is_empty(),
        "WGSL constants differ from Rust:\n{}",
        misses.join("\n")
    );
}

#[test]
fn wgsl_light_kinds_models_and_first_lights_equal_the_rust_numbers() {
    let constants = wgsl_constants();
    let expected = [
        ("LIGHT_DIRECTIONAL", LightKind::Directional.index()),
        ("LIGHT_POINT", LightKind::Point.index()),
        ("LIGHT_SPOT", LightKind::Spot.index()),
        ("MODEL_UNLIT", ShadingModel::Unlit.index()),
        ("MODEL_LAMBERT", ShadingModel::Lambert.index()),
        ("MODEL_PHONG", ShadingModel::Phong.index()),
        ("MODEL_BLINN_PHONG", ShadingModel::BlinnPhong.index()),
        ("FIRST_LIGHTS", eyelet_render::LightSet::MAX as u32),
    ];
    let mut misses = Vec::new();
    for (name, rust) in expected {
        let got = wgsl_constant(&constants, name);
        if got != naga::Literal::U32(rust) {
            misses.push(format!(
                "{name}: expected {rust}u (Rust), got {got:?} (WGSL)"
            ));
        }
    }
    assert!(
        misses.is_empty(),
        "WGSL constants differ from Rust:\n{}",
        misses.join("\n")
    );
}
