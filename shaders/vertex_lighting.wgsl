// ---- Per-vertex (Gouraud) lighting -------------------------------------------------------
// Appended by `eyelet_render::pipeline` only to pipelines whose key has `vertex_lighting`
// (`RendererSettings::lighting = LightingRate::PerVertex`, lit models). The vertex stage
// lights each vertex with the material's own colours and the frame's light list, as
// `eyelet_shading::lighting::f64::vertex_light` does in the reference:
//
//   D = kA·La + Σ_i Li·att_i·spot_i·kD·max(N·Li, 0)
//   S = Σ_i Li·att_i·spot_i·kS·gate(N·Li)·max(c_i, 0)^ns
//
// for the normal as it is and, in double-sided pipelines, negated (the back of the face).
// The rasterizer interpolates D and S perspective-correctly; each fragment gives
// `emissive + base·D + S` (`base` = texture × vertex colour), so a texture still varies per
// pixel and specular is untinted, as per pixel. Only this section reads the varyings
// `lit_*`, which the pipeline inserts into `VertexOutput` at locations 12 to 15.

struct VertexLight {
    diffuse: vec3<f32>,
    specular: vec3<f32>,
};

// `acc` plus what `light` (of kind `kind`, as in `incident`) gives a vertex at `p` with
// unit (or zero) normal `n`, seen from unit (or zero) `v`.
fn add_vertex_light(acc: VertexLight, model: u32, inst: Instance, n: vec3<f32>, v: vec3<f32>, p: vec3<f32>, light: Light, kind: u32) -> VertexLight {
    var out = acc;
    let inc = incident(light, kind, p);
    var specular = 0.0;
    if model == MODEL_PHONG {
        specular = phong_specular(n, inc.l, v, inst.ka_ns.w);
    } else if model == MODEL_BLINN_PHONG {
        specular = blinn_phong_specular(n, inc.l, v, inst.ka_ns.w);
    }
    let arriving = light.radiance_cos_outer.xyz * inc.scale;
    out.diffuse += arriving * inst.base_color.rgb * diffuse_term(n, inc.l);
    out.specular += arriving * inst.ks_cutoff.xyz * specular;
    return out;
}

// The light reaching a vertex at `p` with normal `n_in`, seen from `v_in`, from the lights
// on instance `slot`'s list (`instance_vertex_lights`, written from the key as
// `instance_lights` in lighting.wgsl: the slot's list, or a specialised pipeline's lights).
fn vertex_light(model: u32, inst: Instance, n_in: vec3<f32>, v_in: vec3<f32>, p: vec3<f32>, slot: u32) -> VertexLight {
    let n = normalize_or_zero(n_in);
    let v = normalize_or_zero(v_in);
    var out: VertexLight;
    out.diffuse = inst.ka_ns.xyz * frame_lights.ambient.xyz;
    out.specular = vec3<f32>(0.0);
    return instance_vertex_lights(out, model, inst, n, v, p, slot);
}

// The vertex stage's output with the vertex's light filled in (`vs_main` calls it on what
// `vertex` returns).
fn light_vertex(placed: VertexOutput, slot: u32, eye: u32) -> VertexOutput {
    var out = placed;
    let inst = material(slot);
    let v = views.eyes[eye].position_exposure.xyz - out.position;
    let front = vertex_light(SHADING_MODEL, inst, out.normal, v, out.position, slot);
    out.lit_diffuse = front.diffuse;
    out.lit_specular = front.specular;
    out.lit_back_diffuse = vec3<f32>(0.0);
    out.lit_back_specular = vec3<f32>(0.0);
    if DOUBLE_SIDED {
        let back = vertex_light(SHADING_MODEL, inst, -out.normal, v, out.position, slot);
        out.lit_back_diffuse = back.diffuse;
        out.lit_back_specular = back.specular;
    }
    return out;
}

// A fragment's radiance from the interpolated vertex light of its side of the face.
fn vertex_lit_radiance(in: VertexOutput, front: bool, base: vec3<f32>, emissive: vec3<f32>) -> vec3<f32> {
    var d = in.lit_diffuse;
    var s = in.lit_specular;
    if DOUBLE_SIDED && !front {
        d = in.lit_back_diffuse;
        s = in.lit_back_specular;
    }
    return emissive + base * d + s;
}
// ---- end of per-vertex lighting ----------------------------------------------------------
