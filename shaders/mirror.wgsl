// The mirror blit: one fullscreen triangle, drawn with the viewport set to the letterboxed
// rectangle of the window, samples the 2-layer eye texture and shows one eye or both side by
// side. It never renders the scene: it copies the eye images already rendered.
//
// Colour: the eye texture is sRGB, so sampling it decodes to linear. An sRGB surface encodes
// on write; a plain UNORM surface would store the linear value as it is (too dark), so for
// one the shader encodes it here. Either way the window holds the eye image's 8-bit values.
// At scale 1 the texel is fetched, not filtered, so those values are copied exactly.

struct Blit {
    // The letterboxed rectangle in the surface, pixels: x, y, width, height.
    rect: vec4<f32>,
    // x: the first layer shown (0 left, 1 right); y: how many eyes side by side (1 or 2);
    // z: 1 when the surface is not sRGB (encode here); w: 1 when the rectangle is exactly
    // the content's size (fetch texels instead of filtering).
    params: vec4<u32>,
};

@group(0) @binding(0) var eyes: texture_2d_array<f32>;
@group(0) @binding(1) var filtered: sampler;
@group(0) @binding(2) var<uniform> blit: Blit;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // (-1,-1), (3,-1), (-1,3): one triangle over the whole viewport.
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(xy * 2.0 - 1.0, 0.0, 1.0);
}

// The sRGB transfer function (IEC 61966-2-1), linear -> encoded, per channel.
fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0031308)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(eyes));
    let count = blit.params.y;
    // This pixel centre in the content (`count` eyes side by side), in eye texels.
    let content = vec2<f32>(size.x * f32(count), size.y);
    let p = (pos.xy - blit.rect.xy) / blit.rect.zw * content;
    let eye = min(u32(max(p.x, 0.0) / size.x), count - 1u);
    let local = vec2<f32>(p.x - f32(eye) * size.x, p.y);
    let layer = i32(blit.params.x + eye);
    var c: vec4<f32>;
    if blit.params.w == 1u {
        let texel = clamp(vec2<i32>(floor(local)), vec2<i32>(0), vec2<i32>(size) - 1);
        c = textureLoad(eyes, texel, layer, 0);
    } else {
        c = textureSampleLevel(eyes, filtered, local / size, layer, 0.0);
    }
    if blit.params.z == 1u {
        return vec4<f32>(encode_srgb(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0))), 1.0);
    }
    return vec4<f32>(c.rgb, 1.0);
}
