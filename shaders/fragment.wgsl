// The fragment stage: base colour (texture × vertex colour × material), the alpha mode, the
// double-sided normal flip, the lighting model summed over the instance's lights, exposure.
//
// `eyelet_render::pipeline` prepends SHADING_MODEL, ALPHA_MODE, DOUBLE_SIDED and
// `base_texture` (a sample of the base-colour texture, or 1 in an untextured pipeline, which
// then declares no texture at all).

const ALPHA_OPAQUE: u32 = 0u;
const ALPHA_MASK: u32 = 1u;
const ALPHA_BLEND: u32 = 2u;

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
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
    let radiance = shade(SHADING_MODEL, s, n, v, in.position, in.instance);
    return vec4<f32>(expose(radiance, view.position_exposure.w), alpha);
}
