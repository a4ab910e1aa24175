//! The floor's WGSL: a bare-wgpu program that knows its scene, so the lights and the shared
//! material numbers are constants and each light's term is unrolled.

use eyelet_scene::{GatheredFrame, Material, ShadingModel};
use eyelet_shading::LightKind;

/// The floor's whole shader module for `frame`'s lights and `material`: one-eye or
/// multiview vertex entry, rasterized or fragment-written depth.
pub(super) fn source(
    frame: &GatheredFrame,
    material: &Material,
    multiview: bool,
    fragment_depth: bool,
) -> String {
    format!(
        "{}{}{}",
        lighting_wgsl(frame, material),
        if multiview { VS_MULTIVIEW } else { VS_ONE_EYE },
        if !fragment_depth {
            FS_RASTERIZED_DEPTH.to_string()
        } else if frame.constant_clip_z() {
            // The same depth for every finite point as the whole row gives.
            FS_FRAGMENT_DEPTH.replace("CLIP_Z", "m[3].z")
        } else {
            FS_FRAGMENT_DEPTH.replace("CLIP_Z", CLIP_Z_ROW)
        }
    )
}

const FLOOR_WGSL: &str = "
struct View {
    clip_from_origin: mat4x4<f32>,
    position: vec4<f32>,
};
struct Views {
    eyes: array<View, 2>,
    // Unused (the lights are constants); kept so the uniform's size stays as it was.
    spare: vec4<f32>,
};
@group(0) @binding(0) var<uniform> views: Views;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    // kD, linear (the one material number that differs between the items).
    @location(6) kd: vec4<f32>,
};
struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) eye: u32,
    @location(3) @interpolate(flat) kd: vec3<f32>,
};

fn vertex(in: VertexInput, eye: u32) -> VertexOutput {
    let model = mat4x4<f32>(in.m0, in.m1, in.m2, in.m3);
    let p = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = clip_from_origin(eye) * p;
    out.position = p.xyz;
    // Translation and uniform scale only: the model matrix's linear part is a normal matrix.
    out.normal = (model * vec4<f32>(in.normal, 0.0)).xyz;
    out.eye = eye;
    out.kd = in.kd.rgb;
    return out;
}

fn fragment(in: VertexOutput) -> vec4<f32> {
    let n = normalize(in.normal);
    let v = normalize(views.eyes[in.eye].position.xyz - in.position);
    var c = EMISSIVE + KA * AMBIENT;
    LIGHTS
    return vec4<f32>(clamp(c * EXPOSURE, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
";

/// The eye's `clip_from_origin` with its third row `(0, 0, 0, c)` built from `c` alone, as
/// the engine's vertex stage reads it where the clip z is a constant.
const CLIP_CONSTANT_Z: &str = "
fn clip_from_origin(eye: u32) -> mat4x4<f32> {
    let m = views.eyes[eye].clip_from_origin;
    return mat4x4<f32>(
        vec4<f32>(m[0].xy, 0.0, m[0].w),
        vec4<f32>(m[1].xy, 0.0, m[1].w),
        vec4<f32>(m[2].xy, 0.0, m[2].w),
        m[3],
    );
}
";

/// The eye's `clip_from_origin` as it is.
const CLIP_GENERAL: &str = "
fn clip_from_origin(eye: u32) -> mat4x4<f32> { return views.eyes[eye].clip_from_origin; }
";

/// A WGSL `vec3<f32>` constant.
fn vec3(v: glam::Vec3) -> String {
    format!("vec3<f32>({:?}, {:?}, {:?})", v.x, v.y, v.z)
}

/// The floor's fragment lighting for `frame`'s lights and `material` (its kD comes per
/// instance), written out as a bare-wgpu program that knows its scene would have it: the
/// lights and material numbers as constants, one unrolled block per light, the same
/// equations as the engine's (`shaders/lighting.wgsl`) without its guards for degenerate
/// input. Directional and point lights only (the benchmark scenes have no spot lights).
fn lighting_wgsl(frame: &GatheredFrame, material: &Material) -> String {
    use std::fmt::Write as _;
    let mut lights = String::new();
    let model = material.model;
    for light in &frame.lights {
        let l = &light.origin;
        let _ = write!(lights, "\n    {{\n");
        match l.kind {
            LightKind::Directional => {
                let to_light = (-l.direction).normalize_or_zero();
                let _ = writeln!(lights, "        let l = {};", vec3(to_light));
                lights.push_str("        let att = 1.0;\n");
            }
            LightKind::Point => {
                let _ = writeln!(
                    lights,
                    "        let to_light = {} - in.position;",
                    vec3(l.position)
                );
                lights.push_str(
                    "        let d = max(length(to_light), 1e-3);\n        \
                     let l = to_light / d;\n",
                );
                if l.range.is_finite() && l.range > 0.0 {
                    let _ = writeln!(
                        lights,
                        "        let r = d / {:?};\n        \
                         let att = clamp(1.0 - r * r * r * r, 0.0, 1.0) / (d * d);",
                        l.range
                    );
                } else {
                    lights.push_str("        let att = 1.0 / (d * d);\n");
                }
            }
            LightKind::Spot => panic!("the floor draws directional and point lights only"),
        }
        lights.push_str("        let nl = dot(n, l);\n");
        let spec = match model {
            ShadingModel::Phong => "pow(max(dot(2.0 * n * nl - l, v), 0.0), NS)",
            ShadingModel::BlinnPhong => "pow(max(dot(n, normalize(l + v)), 0.0), NS)",
            _ => "",
        };
        let _ = write!(
            lights,
            "        c += {} * att * (in.kd * max(nl, 0.0)",
            vec3(l.radiance)
        );
        if spec.is_empty() {
            lights.push_str(");\n");
        } else {
            let _ = writeln!(
                lights,
                " + KS * select(0.0, smoothstep(0.0, 0.01, nl) * {spec}, nl > 0.0));"
            );
        }
        lights.push_str("    }");
    }
    let unlit = model == ShadingModel::Unlit;
    let ambient = if unlit {
        glam::Vec3::ZERO
    } else {
        frame.ambient.as_vec3()
    };
    let mut consts = String::new();
    let _ = writeln!(consts, "const AMBIENT: vec3<f32> = {};", vec3(ambient));
    let _ = writeln!(consts, "const KA: vec3<f32> = {};", vec3(material.ka));
    let _ = writeln!(consts, "const KS: vec3<f32> = {};", vec3(material.ks));
    let _ = writeln!(consts, "const NS: f32 = {:?};", material.ns);
    let _ = writeln!(
        consts,
        "const EMISSIVE: vec3<f32> = {};",
        vec3(material.emissive)
    );
    let _ = writeln!(consts, "const EXPOSURE: f32 = {:?};", frame.exposure as f32);
    let body = if unlit {
        "c = in.kd + EMISSIVE;".to_string()
    } else {
        lights
    };
    // The view's matrix as the engine's vertex stage reads it (`shaders/mesh.wgsl`).
    let clip = if frame.constant_clip_z() {
        CLIP_CONSTANT_Z
    } else {
        CLIP_GENERAL
    };
    format!("{consts}{clip}{}", FLOOR_WGSL.replace("LIGHTS", &body))
}

const FS_RASTERIZED_DEPTH: &str = "
@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> { return fragment(in); }
";

/// The engine's `fragment_depth` (shaders/fragment.wgsl): the view's clip z of the point
/// (`CLIP_Z`: the row's constant where it has one, else the whole row) times the
/// interpolated `1 / w`.
const FS_FRAGMENT_DEPTH: &str = "
struct FragmentOutput {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};
@fragment
fn fs_main(in: VertexOutput) -> FragmentOutput {
    let m = views.eyes[in.eye].clip_from_origin;
    let z = CLIP_Z;
    return FragmentOutput(fragment(in), saturate(z * in.clip.w));
}
";

/// The clip z of the point from the view's whole third row.
const CLIP_Z_ROW: &str =
    "dot(vec4<f32>(m[0].z, m[1].z, m[2].z, m[3].z), vec4<f32>(in.position, 1.0))";

const VS_ONE_EYE: &str = "
@vertex
fn vs_main(in: VertexInput) -> VertexOutput { return vertex(in, 0u); }
";

const VS_MULTIVIEW: &str = "
@vertex
fn vs_main(in: VertexInput, @builtin(view_index) view: u32) -> VertexOutput {
    return vertex(in, view);
}
";
