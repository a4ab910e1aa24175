// The lighting model, term by term as `eyelet_shading::lighting` (f32), with the same clamps:
//
//   L = emissive + kA·La + Σ_i Li·att_i·spot_i·( kD·max(N·Li, 0)
//                                              + kS·gate(N·Li)·max(c_i, 0)^ns )
//   Phong:       c_i = R·V,  R = 2N(N·L) − L
//   Blinn-Phong: c_i = N·H,  H = normalize(L + V)
//   gate(x)    = smoothstep(0, SPECULAR_GATE_WIDTH, x), and 0 for x <= 0
//
// The gate is continuous (the notes' hard `[N·L > 0]` turns rounding noise at grazing light
// into full-strength speckle). The constants below copy eyelet_shading's (and
// eyelet_render::MAX_LIGHTS); crates/eyelet_render/tests/shader_constants.rs checks them.
//
// Every function returns a finite value for finite input: `pow` only ever sees a positive
// base, a zero normal gives no diffuse and no specular, a light at the shaded point has no
// direction and contributes nothing.

const MIN_LIGHT_DISTANCE: f32 = 1e-3;
const MIN_CONE_COS_DELTA: f32 = 1e-3;
const HALFWAY_EPSILON: f32 = 1e-6;
// Specular fades in over 0 < N·L < SPECULAR_GATE_WIDTH.
const SPECULAR_GATE_WIDTH: f32 = 0.01;
// The largest finite f32: a reciprocal above it is infinite.
const F32_MAX: f32 = 3.40282347e38;

const LIGHT_DIRECTIONAL: u32 = 0u;
const LIGHT_POINT: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;

const MODEL_UNLIT: u32 = 0u;
const MODEL_LAMBERT: u32 = 1u;
const MODEL_PHONG: u32 = 2u;
const MODEL_BLINN_PHONG: u32 = 3u;

struct Light {
    // Position relative to the render origin; w: range (0 for no range window).
    position_range: vec4<f32>,
    // Unit direction the light shines along; w: cos(inner cone).
    direction_cos_inner: vec4<f32>,
    // Colour times intensity; w: cos(outer cone).
    radiance_cos_outer: vec4<f32>,
    // x: LIGHT_DIRECTIONAL, LIGHT_POINT or LIGHT_SPOT.
    kind: vec4<u32>,
};

struct Lights {
    // x: the number of lights; y: the words per instance slot in `light_lists`.
    count_stride: vec4<u32>,
    lights: array<Light>,
};

// Every light of the frame, growing with the scene (`eyelet_render::lights`).
@group(0) @binding(1) var<storage, read> lights: Lights;

// How many of the frame's lights `FrameLights` holds (eyelet_render::LightSet::MAX).
const FIRST_LIGHTS: u32 = 8u;

// The ambient term and the frame's first lights again, as a uniform block: every pipeline
// reads the ambient here and a specialised one its lights, by constant index. On a CPU
// rasterizer a uniform read is one load for the whole draw, a storage read a bounds-checked
// gather per lane even at a constant index.
struct FrameLights {
    // La (linear); w unused.
    ambient: vec4<f32>,
    // The frame's lights 0..FIRST_LIGHTS (zero past its count).
    first: array<Light, FIRST_LIGHTS>,
};
@group(0) @binding(5) var<uniform> frame_lights: FrameLights;
// Per instance slot, `count_stride.y` words: the number of lights that shade it, then their
// indices into `lights.lights` (the gathered frame's light list).
@group(0) @binding(4) var<storage, read> light_lists: array<u32>;

struct Surface {
    ka: vec3<f32>,
    kd: vec3<f32>,
    ks: vec3<f32>,
    ns: f32,
    emissive: vec3<f32>,
};

struct Incident {
    // Unit vector towards the light; zero when there is none.
    l: vec3<f32>,
    // Distance attenuation times cone factor.
    scale: f32,
};

// glam's `normalize_or_zero`: `v / |v|`, or zero if |v| is zero, tiny or not finite.
fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let rcp = 1.0 / length(v);
    let ok = rcp > 0.0 && rcp <= F32_MAX;
    return select(vec3<f32>(0.0), v * rcp, ok);
}

// The notes' mirror direction `R = 2N(N·L) − L` (L points towards the light).
fn reflect_light(n: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    return 2.0 * n * dot(n, l) - l;
}

// `normalize(L + V)`, or zero where |L + V| < HALFWAY_EPSILON (no halfway direction).
fn halfway(l: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let sum = l + v;
    let len = length(sum);
    let ok = len >= HALFWAY_EPSILON && len <= F32_MAX;
    return select(vec3<f32>(0.0), sum / select(1.0, len, ok), ok);
}

// `max(c, 0)^ns` with the clamp before the power: ns <= 0 gives 1, c <= 0 gives 0 for any
// positive ns. `pow` never sees a base of 0 (which a GPU evaluates as exp2(ns·log2(0)),
// NaN for ns = 0): the base is replaced by 1 there and the result selected away.
fn specular_power(c: f32, ns: f32) -> f32 {
    let c1 = min(c, 1.0);
    let lit = c1 > 0.0;
    let p = pow(select(1.0, c1, lit), max(ns, 0.0));
    return select(select(0.0, p, lit), 1.0, !(ns > 0.0));
}

// KHR_lights_punctual: clamp(1 − (d/range)⁴, 0, 1) / d², d clamped to MIN_LIGHT_DISTANCE;
// range <= 0 means no window.
fn range_attenuation(distance: f32, range: f32) -> f32 {
    let d = max(distance, MIN_LIGHT_DISTANCE);
    var window = 1.0;
    if range > 0.0 {
        let r = d / range;
        let r2 = r * r;
        window = clamp(1.0 - r2 * r2, 0.0, 1.0);
    }
    return window / (d * d);
}

// KHR_lights_punctual's cone: a squared linear ramp from 0 at the outer to 1 at the inner cone.
fn spot_factor(cos_angle: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let scale = 1.0 / max(cos_inner - cos_outer, MIN_CONE_COS_DELTA);
    let offset = -cos_outer * scale;
    let t = clamp(cos_angle * scale + offset, 0.0, 1.0);
    return t * t;
}

// The direction to `light` from `p` and the factor its radiance arrives with; `kind` is
// the light's kind (`light.kind.x`, or the constant a specialised pipeline knows it to be,
// which then drops the other kinds' branches).
fn incident(light: Light, kind: u32, p: vec3<f32>) -> Incident {
    var inc: Incident;
    if kind == LIGHT_DIRECTIONAL {
        // Already the model's `normalize_or_zero(-direction)` up to its sign: the renderer
        // packs a directional light's direction normalized, once per light, not per pixel.
        inc.l = -light.direction_cos_inner.xyz;
        inc.scale = 1.0;
        return inc;
    }
    let to_light = light.position_range.xyz - p;
    let distance = length(to_light);
    inc.l = normalize_or_zero(to_light);
    inc.scale = range_attenuation(distance, light.position_range.w);
    if kind == LIGHT_SPOT {
        let cos_angle = dot(light.direction_cos_inner.xyz, -inc.l);
        inc.scale *= spot_factor(cos_angle, light.direction_cos_inner.w, light.radiance_cos_outer.w);
    }
    return inc;
}

// Lambert's `max(N·L, 0)`.
fn diffuse_term(n: vec3<f32>, l: vec3<f32>) -> f32 {
    return max(dot(n, l), 0.0);
}

// Phong: `max(R·V, 0)^ns` times the gate `smoothstep(0, SPECULAR_GATE_WIDTH, N·L)`
// (0 for N·L <= 0 and NaN).
fn phong_specular(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, ns: f32) -> f32 {
    let n_dot_l = dot(n, l);
    if !(n_dot_l > 0.0) {
        return 0.0;
    }
    let gate = smoothstep(0.0, SPECULAR_GATE_WIDTH, n_dot_l);
    return gate * specular_power(dot(reflect_light(n, l), v), ns);
}

// Blinn-Phong: `max(N·H, 0)^ns` times the same gate; 0 where L + V ≈ 0.
fn blinn_phong_specular(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, ns: f32) -> f32 {
    let n_dot_l = dot(n, l);
    if !(n_dot_l > 0.0) {
        return 0.0;
    }
    let h = halfway(l, v);
    if all(h == vec3<f32>(0.0)) {
        return 0.0;
    }
    let gate = smoothstep(0.0, SPECULAR_GATE_WIDTH, n_dot_l);
    return gate * specular_power(dot(n, h), ns);
}

// `sum` plus one light's contribution (`light` of kind `kind`, as `incident`); `n` and `v`
// are already unit length (or zero).
fn add_light(sum: vec3<f32>, model: u32, s: Surface, n: vec3<f32>, v: vec3<f32>, p: vec3<f32>, light: Light, kind: u32) -> vec3<f32> {
    let inc = incident(light, kind, p);
    var specular = 0.0;
    if model == MODEL_PHONG {
        specular = phong_specular(n, inc.l, v, s.ns);
    } else if model == MODEL_BLINN_PHONG {
        specular = blinn_phong_specular(n, inc.l, v, s.ns);
    }
    let diffuse = diffuse_term(n, inc.l);
    return sum + light.radiance_cos_outer.xyz * inc.scale * (s.kd * diffuse + s.ks * specular);
}

// The radiance leaving `p` towards the viewer: Unlit gives kD + emissive, the others
// emissive + kA·La + the sum over the lights on instance `slot`'s list (only those).
// `instance_lights` (written by `eyelet_render::pipeline` from the key) adds them one by
// one through `add_light`: walking the slot's list in `light_lists`, or, in a pipeline
// specialised for a light set (every instance of its draws lit by the frame's lights 0..N),
// lights 0..N of `frame_lights` unrolled with their kinds as constants.
fn shade(model: u32, s: Surface, n_in: vec3<f32>, v_in: vec3<f32>, p: vec3<f32>, slot: u32) -> vec3<f32> {
    if model == MODEL_UNLIT {
        return s.kd + s.emissive;
    }
    let n = normalize_or_zero(n_in);
    let v = normalize_or_zero(v_in);
    // emissive + kA·La (`ambient_emissive`, written by `eyelet_render::pipeline`: the
    // draw's entry where a shared material's kA and emissive colour are not scaled per pixel).
    let sum = ambient_emissive(s);
    return instance_lights(sum, model, s, n, v, p, slot);
}

// One exposure scale, then a clamp to [0, 1]; NaN becomes 0.
fn expose(radiance: vec3<f32>, exposure: f32) -> vec3<f32> {
    let x = radiance * exposure;
    return min(select(vec3<f32>(0.0), x, x > vec3<f32>(0.0)), vec3<f32>(1.0));
}
