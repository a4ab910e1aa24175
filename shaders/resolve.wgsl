// MSAA resolve as a draw: one eye's multisampled image averaged into its target layer.
//
// Used where the driver's resolve attachment cannot address a layer of a 2-layer target
// (Mesa 22's lavapipe resolves layer 0 into layer 0 whatever the views say). textureLoad
// decodes an sRGB texture to linear, so the average is taken in linear space, as a
// hardware resolve of an sRGB format does.

@group(0) @binding(0) var eye: texture_multisampled_2d<f32>;

// Two triangles covering the view exactly: nothing to clip.
@vertex
fn vs_resolve(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
        vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0),
    );
    return vec4<f32>(corners[i], 0.0, 1.0);
}

@fragment
fn fs_resolve(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(position.xy);
    let samples = textureNumSamples(eye);
    var sum = vec4<f32>(0.0);
    for (var s = 0u; s < samples; s++) {
        sum += textureLoad(eye, texel, i32(s));
    }
    return sum / f32(samples);
}
