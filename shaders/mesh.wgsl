// The mesh vertex stage: per-eye view-projection uniforms, per-instance placement fetched as
// instance-rate vertex attributes in draw order (`Placement`), clip position and varyings.
//
// `eyelet_render::pipeline` prepends the structural features (the `VertexInput` struct with
// the attributes the pipeline has, `with_uv_color`, `with_tangent` and the
// `vs_main` entry point, which passes its `Placement` and `@builtin(view_index)` in a
// multiview pass and 0 in a one-eye pass), then appends lighting.wgsl and fragment.wgsl. In a normal-mapped pipeline
// it also replaces the TANGENT_VARYING line below with the tangent varying (xyz in
// render-origin space, unnormalized; w the handedness, negated under a mirroring placement).

// One eye's view. In a one-eye pass the uniform is bound at that eye's dynamic offset, so
// its view is always `eyes[0]`; the multiview pass indexes `eyes[view_index]`.
struct View {
    // Render-origin-relative space to clip space: reversed-Z, infinite far.
    clip_from_origin: mat4x4<f32>,
    // xyz: the eye position relative to the render origin; w: the exposure scale.
    position_exposure: vec4<f32>,
    // The reach h_k of the hidden area's eight clip planes n_k · ndc <= h_k, n_k at k · 45°
    // (eyelet_render's hidden_clip): read only where the pipeline clips to them.
    hidden_reach: array<vec4<f32>, 2>,
};

struct Views {
    eyes: array<View, 2>,
};

// One draw item's slot: its material numbers (its placement comes as vertex attributes, in
// `Placement`; its lights are the slot's list in `light_lists`). 80 bytes (the GPU side of
// `eyelet_render::upload`'s `GpuInstance` follows this).
struct Instance {
    // kD and alpha, linear.
    base_color: vec4<f32>,
    // kA, and ns in w.
    ka_ns: vec4<f32>,
    // kS, and the alpha-mask cutoff in w.
    ks_cutoff: vec4<f32>,
    // Emitted radiance; w unused.
    emissive: vec4<f32>,
    // x: the normal map's scale; y: the occlusion map's strength; zw unused.
    maps: vec4<f32>,
};

// One draw position's placement, an instance-rate vertex buffer written in draw order (the
// GPU side of `eyelet_render::upload`'s `GpuPlacement`, 56 bytes), so the vertex stage
// fetches it as the bare-wgpu floor does, with no storage read through an order list.
struct Placement {
    // Local to render-origin-relative space: the linear part's columns and the
    // translation; x's w is the signed normal scale `k` (see `normal_from_local`).
    @location(5) x_k: vec4<f32>,
    @location(6) y: vec3<f32>,
    @location(7) z: vec3<f32>,
    @location(8) t: vec3<f32>,
    // The instance slot (index into `instances` and, by stride, `light_lists`).
    @location(9) slot: u32,
};

@group(0) @binding(0) var<uniform> views: Views;
@group(0) @binding(2) var<storage, read> instances: array<Instance>;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    // Position relative to the render origin.
    @location(0) position: vec3<f32>,
    // The transformed, not yet normalized, normal.
    @location(1) normal: vec3<f32>,
    // UV_COLOR_VARYINGS: only where the key has them (eyelet_render::pipeline), `uv` at
    // location 2 and the linear RGBA vertex colour `color` at location 3: a constant passed
    // as a varying still costs every vertex and triangle on a software rasterizer.
    // FLAT_VARYINGS: only where the fragment stage reads them (eyelet_render::pipeline):
    // `instance` at location 4, the instance slot (index into `instances` and, by stride,
    // `light_lists`), unless the draw shares one material and reads no light list; `eye` at
    // location 5, the entry of the bound `views`, in a multiview pass only (0 in a one-eye
    // pass). Each costs every triangle's set-up on a software rasterizer.
    // TANGENT_VARYING
    // VERTEX_LIGHTING_VARYINGS: per-vertex pipelines get their `lit_*` varyings here
    // (eyelet_render::pipeline, vertex_lighting.wgsl).
};

// The normal matrix of the linear part M (columns a, b, c), up to a positive factor: the
// cofactor matrix of k·M, (kb × kc, kc × ka, ka × kb), is k²·det(M)·M⁻ᵀ. `k` = sign(det M) /
// (M's longest column), from the f64 placement: the scaled columns are at most unit length,
// so the cofactors neither overflow nor vanish (for axes within ~1e18 of each other in
// length), the sign turns a mirroring placement's normals outwards, and k = 0 (a singular
// placement) gives the zero normal. The fragment stage normalizes, so the factor never
// shows. (Using M itself for conformal placements, behind a per-instance flag or even for
// all, measured no faster on lavapipe: docs/benchmarks.md, "placements in draw order".)
fn normal_from_local(m: mat3x3<f32>, k: f32) -> mat3x3<f32> {
    let s = abs(k);
    let a = m[0] * s;
    let b = m[1] * s;
    let c = m[2] * s;
    return mat3x3<f32>(cross(b, c), cross(c, a), cross(a, b)) * sign(k);
}

// The eye's `clip_from_origin`. Where every view's third row is (0, 0, 0, c)
// (CONSTANT_CLIP_Z: the engine's infinite reversed-Z), that row is built from c alone: the
// same product for any finite point, and three uniform numbers fewer read per vertex (each
// costs a CPU rasterizer per batch of vertices).
fn clip_from_origin(eye: u32) -> mat4x4<f32> {
    let m = views.eyes[eye].clip_from_origin;
    if !CONSTANT_CLIP_Z {
        return m;
    }
    return mat4x4<f32>(
        vec4<f32>(m[0].xy, 0.0, m[0].w),
        vec4<f32>(m[1].xy, 0.0, m[1].w),
        vec4<f32>(m[2].xy, 0.0, m[2].w),
        m[3],
    );
}

// The clip distances of the hidden area's octagon, h_k·w − n_k · (x, y): clip space is
// linear, so the clipper cuts each triangle where its ndc crosses a plane. Written only by
// pipelines that clip (HIDDEN_CLIP in eyelet_render::pipeline), into their vertex output.
fn hidden_clip_distances(clip: vec4<f32>, eye: u32) -> array<f32, 8> {
    let a = views.eyes[eye].hidden_reach[0] * clip.w;
    let b = views.eyes[eye].hidden_reach[1] * clip.w;
    let d = (clip.x + clip.y) * 0.70710677;
    let e = (clip.y - clip.x) * 0.70710677;
    return array<f32, 8>(
        a.x - clip.x, a.y - d, a.z - clip.y, a.w - e,
        b.x + clip.x, b.y + d, b.z + clip.y, b.w + e,
    );
}

fn vertex(in: VertexInput, place: Placement, eye: u32) -> VertexOutput {
    // `mat4 × p`, as the engine always computed it (see `GpuInstance` in upload).
    let model = mat4x4<f32>(
        vec4<f32>(place.x_k.xyz, 0.0),
        vec4<f32>(place.y, 0.0),
        vec4<f32>(place.z, 0.0),
        vec4<f32>(place.t, 1.0),
    );
    let linear = mat3x3<f32>(place.x_k.xyz, place.y, place.z);
    let p = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = clip_from_origin(eye) * p;
    out.position = p.xyz;
    out.normal = normal_from_local(linear, place.x_k.w) * in.normal;
    return with_flat(with_tangent(with_uv_color(out, in), in, linear), place.slot, eye);
}
