// The fragment stage: base colour (texture × vertex colour × material), the alpha mode, the
// double-sided normal flip, the lighting model summed over the instance's lights, exposure.
//
// `eyelet_render::pipeline` prepends SHADING_MODEL, ALPHA_MODE, DOUBLE_SIDED, NORMAL_MAPPED,
// UNIT_EXPOSURE, CONSTANT_CLIP_Z,
// `base_texture` (a sample of the base-colour texture, or 1 in an untextured pipeline, which
// then declares no texture at all), `normal_map`, `occlusion_map` and `emissive_map` (a
// sample of that map, or a constant where the key has none, which then declares none),
// `fragment_uv` and `fragment_color` (the varying, or 0 and 1 where the key has none),
// `fragment_slot` and `fragment_eye` (the flat varying, or 0 where the key needs none),
// `fragment_tangent`, `surface_radiance` (per pixel `shade`, per vertex
// `vertex_lit_radiance`), `instance_lights` (lighting.wgsl: the instance's light list, or
// the light set a specialised pipeline knows), `material` (the instance's material numbers:
// its slot's, or the draw's uniform entry where all its instances share one material) and
// the `fs_main` entry point, which returns
// `fragment(in, front)`, and in a pipeline whose key has `fragment_depth` also writes
// `fragment_depth(in)` as the fragment's depth.

const ALPHA_OPAQUE: u32 = 0u;
const ALPHA_MASK: u32 = 1u;
const ALPHA_BLEND: u32 = 2u;

// The fragment's reversed-Z depth, `near / d`, computed here instead of by the rasterizer:
// the clip z of its point (the view's third row; `near` for every point of the engine's
// infinite-far projection) times the interpolated `1 / w` that `@builtin(position)` carries
// in w. Written where the driver remaps clip z (wgpu's GL backend writes 2z - w, and GL's
// window transform (ndc + 1) / 2 then rounds the depth to ~6e-8 absolute), so it keeps the
// float's relative precision, as the rasterized depth does elsewhere. Clamped to the depth
// range (a pixel centre just past the near plane would give slightly above 1). Where the
// row is (0, 0, 0, near) for every view (CONSTANT_CLIP_Z), the dot product is `near` for any
// finite point, and only that number is read (each uniform number a CPU rasterizer reads
// costs it per block of pixels).
fn fragment_depth(in: VertexOutput) -> f32 {
    let m = views.eyes[fragment_eye(in)].clip_from_origin;
    var z = m[3].z;
    if !CONSTANT_CLIP_Z {
        z = dot(vec4<f32>(m[0].z, m[1].z, m[2].z, m[3].z), vec4<f32>(in.position, 1.0));
    }
    return saturate(z * in.clip.w);
}

// The map's tangent-space normal from a linear texel (eyelet_shading::surface_maps).
fn map_normal(texel: vec3<f32>, scale: f32) -> vec3<f32> {
    return (texel * 2.0 - 1.0) * vec3<f32>(scale, scale, 1.0);
}

// The shading normal for unit (or zero) `n`, tangent `t4` (w's sign: handedness) and map
// normal `m`: normalize(t·m.x + B·m.y + n·m.z) with t orthogonalised against n and
// B = sign(w)·(n × t); `n` itself where n, t or the result is zero.
fn perturb_normal(n: vec3<f32>, t4: vec4<f32>, m: vec3<f32>) -> vec3<f32> {
    let t = normalize_or_zero(t4.xyz - n * dot(n, t4.xyz));
    let b = cross(n, t) * select(1.0, -1.0, t4.w < 0.0);
    let p = normalize_or_zero(t * m.x + b * m.y + n * m.z);
    let zero = vec3<f32>(0.0);
    return select(p, n, all(n == zero) || all(t == zero) || all(p == zero));
}

// The factor occlusion puts on the ambient term: 1 + strength·(ao − 1).
fn occlusion_factor(ao: f32, strength: f32) -> f32 {
    return 1.0 + strength * (ao - 1.0);
}

// The fragment's colour; `discard`s a masked fragment below the cutoff.
fn fragment(in: VertexOutput, front: bool) -> vec4<f32> {
    // Sampled before any discard, in uniform control flow.
    let uv = fragment_uv(in);
    let texel = base_texture(uv);
    let normal_texel = normal_map(uv);
    let ao = occlusion_map(uv);
    let emissive_texel = emissive_map(uv);
    let inst = material(fragment_slot(in));
    let base = texel * fragment_color(in);
    // clamp(base.a · material alpha, 0, 1), NaN to 0, before the cutoff test.
    let a = inst.base_color.a * base.a;
    var alpha = select(0.0, min(a, 1.0), a > 0.0);
    if ALPHA_MODE == ALPHA_MASK {
        if alpha < inst.ks_cutoff.w {
            discard;
        }
        alpha = 1.0;
    } else if ALPHA_MODE == ALPHA_OPAQUE {
        alpha = 1.0;
    }
    var n = in.normal;
    if NORMAL_MAPPED {
        let m = map_normal(normal_texel, inst.maps.x);
        n = perturb_normal(normalize_or_zero(n), fragment_tangent(in), m);
    }
    if DOUBLE_SIDED && !front {
        n = -n;
    }
    var s: Surface;
    s.ka = inst.ka_ns.xyz * base.rgb * occlusion_factor(ao, inst.maps.y);
    s.kd = inst.base_color.rgb * base.rgb;
    s.ks = inst.ks_cutoff.xyz;
    s.ns = inst.ka_ns.w;
    s.emissive = inst.emissive.xyz * emissive_texel;
    let view = views.eyes[fragment_eye(in)];
    let v = view.position_exposure.xyz - in.position;
    // `shade` per pixel; per vertex the interpolated light (vertex_lighting.wgsl).
    let radiance = surface_radiance(in, front, s, n, v, base.rgb);
    // An exposure of exactly 1 changes nothing: a pipeline that knows it reads none.
    let exposure = select(view.position_exposure.w, 1.0, UNIT_EXPOSURE);
    return vec4<f32>(expose(radiance, exposure), alpha);
}
