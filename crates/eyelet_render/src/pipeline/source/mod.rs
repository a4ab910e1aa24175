//! The WGSL of a pipeline: `shaders/mesh.wgsl`, `lighting.wgsl` and `fragment.wgsl` behind
//! a short prelude written from the [`PipelineKey`] (vertex attributes, constants, the entry
//! points, and each texture binding only where the key has that texture: the base colour in
//! group 1; the normal, occlusion and emissive maps in group 2 at bindings 0/1, 2/3 and 4/5,
//! texture then sampler); per-vertex pipelines ([`PipelineKey::vertex_lighting`]) also get
//! `vertex_lighting.wgsl` and its varyings. `instance_lights` (and per vertex
//! `instance_vertex_lights`) add the lights of an instance: its light list, or the
//! [`LightSet`] the key is specialised for, unrolled. A key that clips to the hidden area's
//! octagon ([`PipelineKey::hidden_clip`]) enables `clip_distances`, and its vertex stage
//! returns `ClippedOutput`: the `VertexOutput` fields and the eight distances.

use std::fmt::Write as _;

use eyelet_scene::{DrawPass, ShadingModel};

use eyelet_shading::LightKind;

use super::{LightSet, PipelineKey};

const MESH_WGSL: &str = include_str!("../../../../../shaders/mesh.wgsl");
const LIGHTING_WGSL: &str = include_str!("../../../../../shaders/lighting.wgsl");
const FRAGMENT_WGSL: &str = include_str!("../../../../../shaders/fragment.wgsl");
const VERTEX_LIGHTING_WGSL: &str = include_str!("../../../../../shaders/vertex_lighting.wgsl");

/// The line of `mesh.wgsl`'s `VertexOutput` where per-vertex pipelines insert their varyings.
const VARYINGS_MARKER: &str = "    // VERTEX_LIGHTING_VARYINGS";

/// The varyings of per-vertex lighting (read only by `vertex_lighting.wgsl`), before the
/// marker's comment.
const VERTEX_LIGHTING_VARYINGS: &str = "    @location(12) lit_diffuse: vec3<f32>,\n    \
     @location(13) lit_specular: vec3<f32>,\n    @location(14) lit_back_diffuse: vec3<f32>,\n    \
     @location(15) lit_back_specular: vec3<f32>,\n    // VERTEX_LIGHTING_VARYINGS";

/// The line of `shaders/mesh.wgsl`'s `VertexOutput` before which a pipeline with uvs or vertex
/// colours declares those varyings.
const UV_COLOR_MARKER: &str = "    // UV_COLOR_VARYINGS";

/// The line of `shaders/mesh.wgsl`'s `VertexOutput` before which a pipeline declares the
/// flat varyings its fragment stage reads ([`flat_varyings`]).
const FLAT_MARKER: &str = "    // FLAT_VARYINGS";

/// Whether the fragment stage of `key` reads the instance slot and the eye: the slot where
/// it reads its instance's material numbers or walks its light list (not in a draw that
/// shares one material and is lit per vertex, unlit, or specialised for its lights); the
/// eye in a multiview pass only (a one-eye pass binds its view as `eyes[0]`). Each flat
/// varying costs every triangle's set-up on a software rasterizer.
fn flat_varyings(key: &PipelineKey) -> (bool, bool) {
    let walks_list =
        !key.vertex_lighting && key.model != ShadingModel::Unlit && key.light_set.is_none();
    (!key.shared_material || walks_list, key.multiview)
}

/// The line of `shaders/mesh.wgsl`'s `VertexOutput` that a normal-mapped pipeline replaces
/// with its tangent varying.
const TANGENT_MARKER: &str = "    // TANGENT_VARYING\n";

/// Declares map `name` at group 2, `binding` and `binding + 1`, and `fn {name}` returning
/// `swizzle` of its sample, or `fallback` where the key has no such map.
fn map_function(
    s: &mut String,
    name: &str,
    binding: u32,
    present: bool,
    ty: &str,
    swizzle: &str,
    fallback: &str,
) {
    if present {
        let _ = writeln!(
            s,
            "@group(2) @binding({binding}) var {name}_texture: texture_2d<f32>;\n\
             @group(2) @binding({}) var {name}_sampler: sampler;\n\
             fn {name}(uv: vec2<f32>) -> {ty} {{ return textureSample({name}_texture, {name}_sampler, uv){swizzle}; }}",
            binding + 1
        );
    } else {
        let _ = writeln!(
            s,
            "fn {name}(uv: vec2<f32>) -> {ty} {{ return {fallback}; }}"
        );
    }
}

/// Writes `fn {name}(acc: {ty}, {params}, slot: u32) -> {ty}`: `acc` with each light that
/// shades instance `slot` added by `{add}(acc, {args}, light, kind)`, in list order. The
/// general pipeline walks the slot's list in `light_lists`; one specialised for `set`
/// adds the frame's lights `0..N` (from the `frame_lights` uniform block) unrolled, each with its kind as a constant (so the
/// driver drops the other kinds' branches), in the same order, hence the same sum.
fn light_sum(
    s: &mut String,
    set: Option<&LightSet>,
    name: &str,
    ty: &str,
    add: (&str, &str, &str),
) {
    let (add, params, args) = add;
    let _ = writeln!(
        s,
        "fn {name}(acc: {ty}, {params}, slot: u32) -> {ty} {{\n    var sum = acc;"
    );
    match set {
        None => {
            let _ = writeln!(
                s,
                "    let stride = lights.count_stride.y;\n    \
                 let base = slot * stride;\n    \
                 let count = min(light_lists[base], stride - 1u);\n    \
                 for (var k = 0u; k < count; k++) {{\n        \
                 let light = lights.lights[light_lists[base + 1u + k]];\n        \
                 sum = {add}(sum, {args}, light, light.kind.x);\n    }}"
            );
        }
        Some(set) => {
            for (k, kind) in set.kinds().enumerate() {
                let kind = match kind {
                    LightKind::Directional => "LIGHT_DIRECTIONAL",
                    LightKind::Point => "LIGHT_POINT",
                    LightKind::Spot => "LIGHT_SPOT",
                };
                let _ = writeln!(
                    s,
                    "    sum = {add}(sum, {args}, frame_lights.first[{k}], {kind});"
                );
            }
        }
    }
    s.push_str("    return sum;\n}\n");
}

/// The WGSL source of the pipeline for `key`.
#[must_use]
pub fn shader_source(key: &PipelineKey) -> String {
    let mut s = String::with_capacity(16 * 1024);
    if key.hidden_clip {
        // A directive: before any declaration.
        s.push_str("enable clip_distances;\n");
    }
    s.push_str("// Generated by eyelet_render::pipeline from the pipeline key.\n");
    s.push_str("struct VertexInput {\n    @location(0) position: vec3<f32>,\n");
    s.push_str("    @location(1) normal: vec3<f32>,\n");
    if key.uses_uvs() {
        s.push_str("    @location(2) uv: vec2<f32>,\n");
    }
    if key.vertex_colors {
        s.push_str("    @location(3) color: vec4<f32>,\n");
    }
    if key.normal_mapped {
        s.push_str("    @location(4) tangent: vec4<f32>,\n");
    }
    s.push_str("};\n");
    if key.normal_mapped {
        let handedness = if key.mirrored { "-1.0" } else { "1.0" };
        let _ = writeln!(
            s,
            "fn with_tangent(out: VertexOutput, in: VertexInput, m: mat3x3<f32>) -> VertexOutput {{\n    \
             var o = out;\n    \
             o.tangent = vec4<f32>(m * in.tangent.xyz, \
             in.tangent.w * {handedness});\n    return o;\n}}\n\
             fn fragment_tangent(in: VertexOutput) -> vec4<f32> {{ return in.tangent; }}"
        );
    } else {
        s.push_str(
            "fn with_tangent(out: VertexOutput, in: VertexInput, m: mat3x3<f32>) -> VertexOutput \
             { return out; }\n\
             fn fragment_tangent(in: VertexOutput) -> vec4<f32> { return vec4<f32>(0.0); }\n",
        );
    }
    // uv and the vertex colour are varyings only where the key has them (each one costs
    // every vertex and triangle on a software rasterizer); else the fragment stage reads
    // the constant.
    let mut with = String::new();
    if key.uses_uvs() {
        with.push_str("o.uv = in.uv; ");
    }
    if key.vertex_colors {
        with.push_str("o.color = in.color; ");
    }
    let _ = writeln!(
        s,
        "fn with_uv_color(out: VertexOutput, in: VertexInput) -> VertexOutput \
         {{ var o = out; {with}return o; }}"
    );
    let _ = writeln!(
        s,
        "fn fragment_uv(in: VertexOutput) -> vec2<f32> {{ return {}; }}",
        if key.uses_uvs() {
            "in.uv"
        } else {
            "vec2<f32>(0.0)"
        }
    );
    let _ = writeln!(
        s,
        "fn fragment_color(in: VertexOutput) -> vec4<f32> {{ return {}; }}",
        if key.vertex_colors {
            "in.color"
        } else {
            "vec4<f32>(1.0)"
        }
    );
    let alpha = match key.pass {
        DrawPass::Opaque => 0,
        DrawPass::Mask => 1,
        DrawPass::Blend => 2,
    };
    let _ = writeln!(s, "const SHADING_MODEL: u32 = {}u;", key.model.index());
    let _ = writeln!(s, "const ALPHA_MODE: u32 = {alpha}u;");
    let _ = writeln!(s, "const DOUBLE_SIDED: bool = {};", key.double_sided);
    let _ = writeln!(s, "const NORMAL_MAPPED: bool = {};", key.normal_mapped);
    let _ = writeln!(s, "const UNIT_EXPOSURE: bool = {};", key.unit_exposure);
    let _ = writeln!(s, "const CONSTANT_CLIP_Z: bool = {};", key.constant_clip_z);
    // Per-vertex pipelines light what `vertex` placed (vertex_lighting.wgsl).
    let (lit, lit_end) = if key.vertex_lighting {
        (
            "light_vertex(",
            if key.multiview {
                ", place.slot, view)"
            } else {
                ", place.slot, 0u)"
            },
        )
    } else {
        ("", "")
    };
    // Clipping pipelines return the output with the clip distances (a vertex output only,
    // so not `VertexOutput`, which the fragment stage reads).
    let (out, clip, clip_end) = if key.hidden_clip {
        (
            "ClippedOutput",
            "clipped(",
            if key.multiview { ", view)" } else { ", 0u)" },
        )
    } else {
        ("VertexOutput", "", "")
    };
    if key.multiview {
        let _ = writeln!(
            s,
            "@vertex\nfn vs_main(in: VertexInput, place: Placement, \
             @builtin(view_index) view: u32) -> {out} {{\n    \
             return {clip}{lit}vertex(in, place, view){lit_end}{clip_end};\n}}"
        );
    } else {
        let _ = writeln!(
            s,
            "@vertex\nfn vs_main(in: VertexInput, place: Placement) \
             -> {out} {{\n    return {clip}{lit}vertex(in, place, 0u){lit_end}{clip_end};\n}}"
        );
    }
    // The flat varyings the fragment stage reads, and 0 for those it does not need.
    let (slot, eye) = flat_varyings(key);
    let mut with = String::new();
    if slot {
        with.push_str("o.instance = slot; ");
    }
    if eye {
        with.push_str("o.eye = eye; ");
    }
    let _ = writeln!(
        s,
        "fn with_flat(out: VertexOutput, slot: u32, eye: u32) -> VertexOutput \
         {{ var o = out; {with}return o; }}\n\
         fn fragment_slot(in: VertexOutput) -> u32 {{ return {}; }}\n\
         fn fragment_eye(in: VertexOutput) -> u32 {{ return {}; }}",
        if slot { "in.instance" } else { "0u" },
        if eye { "in.eye" } else { "0u" },
    );
    if key.vertex_lighting {
        s.push_str(
            "fn surface_radiance(in: VertexOutput, front: bool, s: Surface, n: vec3<f32>, \
             v: vec3<f32>, base: vec3<f32>) -> vec3<f32> {\n    \
             return vertex_lit_radiance(in, front, base, s.emissive);\n}\n",
        );
    } else {
        s.push_str(
            "fn surface_radiance(in: VertexOutput, front: bool, s: Surface, n: vec3<f32>, \
             v: vec3<f32>, base: vec3<f32>) -> vec3<f32> {\n    \
             return shade(SHADING_MODEL, s, n, v, in.position, fragment_slot(in));\n}\n",
        );
    }
    // The material numbers: the draw's uniform entry where its instances share one
    // material, else the instance's slot.
    if key.shared_material {
        s.push_str(
            "struct DrawMaterial {\n    material: Instance,\n    ambient_emissive: vec4<f32>,\n};\n\
             @group(0) @binding(6) var<uniform> draw_material: DrawMaterial;\n\
             fn material(slot: u32) -> Instance { return draw_material.material; }\n",
        );
    } else {
        s.push_str("fn material(slot: u32) -> Instance { return instances[slot]; }\n");
    }
    // emissive + kA·La: made once for the draw on the CPU (the same f32 products) where
    // nothing per pixel scales kA or the emissive colour; else per pixel. A CPU rasterizer
    // repeats every operation on a uniform number for each group of pixels.
    let constant_base =
        !(key.textured || key.vertex_colors || key.occlusion_mapped || key.emissive_mapped);
    if key.shared_material && constant_base {
        s.push_str(
            "fn ambient_emissive(s: Surface) -> vec3<f32> { \
             return draw_material.ambient_emissive.xyz; }\n",
        );
    } else {
        s.push_str(
            "fn ambient_emissive(s: Surface) -> vec3<f32> { \
             return s.emissive + s.ka * frame_lights.ambient.xyz; }\n",
        );
    }
    let set = key.light_set.as_ref();
    light_sum(
        &mut s,
        set,
        "instance_lights",
        "vec3<f32>",
        (
            "add_light",
            "model: u32, s: Surface, n: vec3<f32>, v: vec3<f32>, p: vec3<f32>",
            "model, s, n, v, p",
        ),
    );
    if key.vertex_lighting {
        light_sum(
            &mut s,
            set,
            "instance_vertex_lights",
            "VertexLight",
            (
                "add_vertex_light",
                "model: u32, inst: Instance, n: vec3<f32>, v: vec3<f32>, p: vec3<f32>",
                "model, inst, n, v, p",
            ),
        );
    }
    if key.fragment_depth {
        s.push_str(
            "struct FragmentOutput {\n    @location(0) color: vec4<f32>,\n    \
             @builtin(frag_depth) depth: f32,\n};\n\
             @fragment\nfn fs_main(in: VertexOutput, @builtin(front_facing) front: bool) \
             -> FragmentOutput {\n    \
             return FragmentOutput(fragment(in, front), fragment_depth(in));\n}\n",
        );
    } else {
        s.push_str(
            "@fragment\nfn fs_main(in: VertexOutput, @builtin(front_facing) front: bool) \
             -> @location(0) vec4<f32> {\n    return fragment(in, front);\n}\n",
        );
    }
    if key.textured {
        s.push_str(
            "@group(1) @binding(0) var base_color_texture: texture_2d<f32>;\n\
             @group(1) @binding(1) var base_color_sampler: sampler;\n\
             fn base_texture(uv: vec2<f32>) -> vec4<f32> {\n    \
             return textureSample(base_color_texture, base_color_sampler, uv);\n}\n",
        );
    } else {
        s.push_str("fn base_texture(uv: vec2<f32>) -> vec4<f32> { return vec4<f32>(1.0); }\n");
    }
    map_function(
        &mut s,
        "normal_map",
        0,
        key.normal_mapped,
        "vec3<f32>",
        ".rgb",
        "vec3<f32>(0.5, 0.5, 1.0)",
    );
    map_function(
        &mut s,
        "occlusion_map",
        2,
        key.occlusion_mapped,
        "f32",
        ".r",
        "1.0",
    );
    map_function(
        &mut s,
        "emissive_map",
        4,
        key.emissive_mapped,
        "vec3<f32>",
        ".rgb",
        "vec3<f32>(1.0)",
    );
    let mut mesh = std::borrow::Cow::Borrowed(MESH_WGSL);
    let mut uv_color = String::new();
    if key.uses_uvs() {
        uv_color.push_str("    @location(2) uv: vec2<f32>,\n");
    }
    if key.vertex_colors {
        uv_color.push_str("    @location(3) color: vec4<f32>,\n");
    }
    if !uv_color.is_empty() {
        uv_color.push_str(UV_COLOR_MARKER);
        mesh = mesh.replacen(UV_COLOR_MARKER, &uv_color, 1).into();
    }
    if key.normal_mapped {
        mesh = mesh
            .replace(TANGENT_MARKER, "    @location(6) tangent: vec4<f32>,\n")
            .into();
    }
    let mut flat = String::new();
    if slot {
        flat.push_str("    @location(4) @interpolate(flat) instance: u32,\n");
    }
    if eye {
        flat.push_str("    @location(5) @interpolate(flat) eye: u32,\n");
    }
    if !flat.is_empty() {
        flat.push_str(FLAT_MARKER);
        mesh = mesh.replacen(FLAT_MARKER, &flat, 1).into();
    }
    if key.vertex_lighting {
        mesh = mesh
            .replacen(VARYINGS_MARKER, VERTEX_LIGHTING_VARYINGS, 1)
            .into();
    }
    s.push_str(&mesh);
    if key.hidden_clip {
        s.push_str(&clipped_output(&mesh));
    }
    s.push_str(LIGHTING_WGSL);
    s.push_str(FRAGMENT_WGSL);
    if key.vertex_lighting {
        s.push_str(VERTEX_LIGHTING_WGSL);
    }
    s
}

/// `ClippedOutput`, the fields of `mesh`'s `VertexOutput` (as the key made them) and the
/// clip distances of the hidden area's octagon, and `fn clipped` making one from the other.
fn clipped_output(mesh: &str) -> String {
    let body = mesh
        .split_once("struct VertexOutput {\n")
        .and_then(|(_, rest)| rest.split_once("\n};"))
        .map_or("", |(body, _)| body);
    let fields: Vec<&str> = body
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with("//") && l.contains(':'))
        .filter_map(|l| l.split_once(':')?.0.split_whitespace().last())
        .collect();
    let mut s = format!(
        "struct ClippedOutput {{\n{body}\n    \
         @builtin(clip_distances) clip_distances: array<f32, 8>,\n}};\n\
         fn clipped(o: VertexOutput, eye: u32) -> ClippedOutput {{\n    var c: ClippedOutput;\n"
    );
    for f in fields {
        let _ = writeln!(s, "    c.{f} = o.{f};");
    }
    s.push_str("    c.clip_distances = hidden_clip_distances(o.clip, eye);\n    return c;\n}\n");
    s
}

/// Parses and validates WGSL with naga as the device would (multiview and clip distances
/// allowed), for the tests of every shader this crate writes; a panic names `what` and the
/// error.
#[cfg(test)]
pub(crate) fn validate_wgsl(source: &str, what: &str) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::MULTIVIEW | naga::valid::Capabilities::CLIP_DISTANCES,
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(source)));
}

#[cfg(test)]
mod tests;
