// The fragment stage: base colour (texture × vertex colour × material), the alpha mode, the
// double-sided normal flip, the lighting model summed over the instance's lights, exposure.
//
// `eyelet_render::pipeline` prepends SHADING_MODEL, ALPHA_MODE, DOUBLE_SIDED,
// `base_texture` (a sample of the base-colour texture, or 1 in an untextured pipeline, which
// then declares no texture at all) and the `fs_main` entry point, which returns
// `fragment(in, front)`, `surface_radiance` (per pixel `shade`, per vertex
// `vertex_lit_radiance`), and in a pipeline whose key has `fragment_depth` also writes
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
// range (a pixel centre just past the near plane would give slightly above 1).
fn fragment_depth(in: VertexOutput) -> f32 {
    let m = views.eyes[in.eye].clip_from_origin;
    let z = dot(vec4<f32>(m[0].z, m[1].z, m[2].z, m[3].z), vec4<f32>(in.position, 1.0));
    return saturate(z * in.clip.w);
}

// The fragment's colour; `discard`s a masked fragment below the cutoff.
fn fragment(in: VertexOutput, front: bool) -> vec4<f32> {
    // Sampled before any discard, in uniform control flow.
    let texel = base_texture(in.uv);
    let inst = instances[in.instance];
    let base = texel * in.color;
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
    if DOUBLE_SIDED && !front {
        n = -n;
    }
    var s: Surface;
    s.ka = inst.ka_ns.xyz * base.rgb;
    s.kd = inst.base_color.rgb * base.rgb;
    s.ks = inst.ks_cutoff.xyz;
    s.ns = inst.ka_ns.w;
    s.emissive = inst.emissive.xyz;
    let view = views.eyes[in.eye];
    let v = view.position_exposure.xyz - in.position;
    // `shade` per pixel; per vertex the interpolated light (vertex_lighting.wgsl).
    let radiance = surface_radiance(in, front, s, n, v, base.rgb);
    return vec4<f32>(expose(radiance, view.position_exposure.w), alpha);
}
