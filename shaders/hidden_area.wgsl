// The hidden area (OpenXR's visibility mask): triangles in normalized device coordinates,
// drawn before the scene at reversed-Z depth 1 (the near plane) with no colour written, so
// no fragment of the scene passes the depth test there and those pixels keep the clear
// colour. A vertex is (x, y, eye): a one-eye pass draws its eye's range; the multiview pass
// draws both and moves the other eye's triangles outside the clip volume.

@vertex
fn vs_hidden(@location(0) v: vec3<f32>) -> @builtin(position) vec4<f32> {
    return vec4<f32>(v.xy, 1.0, 1.0);
}

@fragment
fn fs_hidden() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
