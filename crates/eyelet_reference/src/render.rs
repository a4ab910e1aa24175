//! The pipeline, stage by stage, for both eyes: prepare the items once (assets resolved,
//! world-space vertices, shaders), then per eye and per item in draw order:
//! vertex → clip → raster → interpolate → shade → merge, each its own module.

use std::collections::HashMap;

use eyelet_scene::{
    DrawItem, GatheredFrame, GatheredView, Handle, LightingRate, Material, Mesh, ShadingModel,
    Texture,
};
use eyelet_shading::lighting::f64::VertexLight;
use glam::{DVec2, DVec3, DVec4};

use crate::clip::{ClipVertex, clip_triangle};
use crate::interpolate::{Varyings, depth, on_original, perspective_weights};
use crate::merge::Target;
use crate::order::draw_order;
use crate::raster::{ScreenVertex, is_front_facing, rasterize, signed_area, to_screen};
use crate::sample::Sampled;
use crate::shade::Maps;
use crate::shade::Shader;
use crate::{Coverage, EyeImage, MAX_DIMENSION, ReferenceError, RenderSettings, SceneAssets};

/// Renders both eyes of `frame`: `views[0]` is the left eye, `views[1]` the right.
///
/// Refused (nothing drawn) when the frame fails
/// [`GatheredFrame::validate`] (a NaN exposure, an invalid eye pose, …) or does not have
/// exactly two views, the size is zero or above [`MAX_DIMENSION`], the clear colour is not
/// finite, or an item's mesh, material or texture is not in `assets` or its light list does
/// not fit the frame.
pub fn render(
    frame: &GatheredFrame,
    assets: &SceneAssets,
    settings: &RenderSettings,
) -> Result<[EyeImage; 2], ReferenceError> {
    frame.validate()?;
    let [left, right] = frame.views.as_slice() else {
        return Err(ReferenceError::ViewCount(frame.views.len()));
    };
    let clear = check_settings(settings)?;
    let textures = decode_textures(frame, assets, settings.mipmaps)?;
    let items = prepare(frame, assets, &textures)?;
    Ok([
        render_prepared(&items, left, settings, clear),
        render_prepared(&items, right, settings, clear),
    ])
}

/// Renders `frame` as seen from one `view` (any view, not only the frame's own), with the
/// same checks as [`render`] except the view count, and `view` checked as the frame's are.
pub fn render_view(
    frame: &GatheredFrame,
    assets: &SceneAssets,
    settings: &RenderSettings,
    view: &GatheredView,
) -> Result<EyeImage, ReferenceError> {
    frame.validate()?;
    view.validate()?;
    let clear = check_settings(settings)?;
    let textures = decode_textures(frame, assets, settings.mipmaps)?;
    let items = prepare(frame, assets, &textures)?;
    Ok(render_prepared(&items, view, settings, clear))
}

/// The clear colour clamped to [0, 1] (what a `Unorm` target stores), after the size checks.
fn check_settings(s: &RenderSettings) -> Result<DVec4, ReferenceError> {
    let ok = |n: u32| (1..=MAX_DIMENSION).contains(&n);
    if !ok(s.width) || !ok(s.height) {
        return Err(ReferenceError::InvalidSize {
            width: s.width,
            height: s.height,
        });
    }
    if !s.clear_color.is_finite() {
        return Err(ReferenceError::NonFiniteClearColor(s.clear_color));
    }
    Ok(s.clear_color.clamp(DVec4::ZERO, DVec4::ONE))
}

/// Each texture the frame uses, decoded to linear once (several items may share one).
fn decode_textures(
    frame: &GatheredFrame,
    assets: &SceneAssets,
    mipmaps: bool,
) -> Result<HashMap<Handle<Texture>, Sampled>, ReferenceError> {
    let mut out = HashMap::new();
    for (i, item) in frame.items.iter().enumerate() {
        let m = item.maps;
        for h in [item.texture, m.normal, m.occlusion, m.emissive]
            .into_iter()
            .flatten()
        {
            if out.contains_key(&h) {
                continue;
            }
            let t = assets
                .textures
                .get(h)
                .ok_or(ReferenceError::MissingTexture { item: i })?;
            out.insert(h, Sampled::with_mipmaps(t, mipmaps));
        }
    }
    Ok(out)
}

/// One draw item, ready for both eyes.
struct Prepared<'a> {
    /// Index into the frame's items (for coverage).
    index: u32,
    mesh: &'a Mesh,
    /// Every mesh vertex in world space, shared by both eyes.
    world: Vec<Varyings>,
    shader: Shader<'a>,
    double_sided: bool,
    mirrored: bool,
}

/// Resolves and checks every item, in draw order.
fn prepare<'a>(
    frame: &GatheredFrame,
    assets: &SceneAssets<'a>,
    textures: &'a HashMap<Handle<Texture>, Sampled>,
) -> Result<Vec<Prepared<'a>>, ReferenceError> {
    draw_order(&frame.items)
        .into_iter()
        .map(|i| prepare_item(frame, i, assets, textures))
        .collect()
}

fn prepare_item<'a>(
    frame: &GatheredFrame,
    i: usize,
    assets: &SceneAssets<'a>,
    textures: &'a HashMap<Handle<Texture>, Sampled>,
) -> Result<Prepared<'a>, ReferenceError> {
    let item = &frame.items[i];
    let mesh: &'a Mesh = assets
        .meshes
        .get(item.mesh)
        .ok_or(ReferenceError::MissingMesh { item: i })?;
    let material: &'a Material = assets
        .materials
        .get(item.material)
        .ok_or(ReferenceError::MissingMaterial { item: i })?;
    let texture = match item.texture {
        None => None,
        Some(_) if mesh.uvs().is_none() => return Err(ReferenceError::MissingUvs { item: i }),
        Some(h) => Some(
            textures
                .get(&h)
                .ok_or(ReferenceError::MissingTexture { item: i })?,
        ),
    };
    let map = |h: Option<Handle<Texture>>| -> Result<Option<&'a Sampled>, ReferenceError> {
        match h {
            None => Ok(None),
            Some(_) if mesh.uvs().is_none() => Err(ReferenceError::MissingUvs { item: i }),
            Some(h) => textures
                .get(&h)
                .map(Some)
                .ok_or(ReferenceError::MissingTexture { item: i }),
        }
    };
    let maps = Maps {
        normal: map(item.maps.normal)?,
        occlusion: map(item.maps.occlusion)?,
        emissive: map(item.maps.emissive)?,
    };
    check_indices(i, mesh)?;
    Ok(Prepared {
        index: i as u32,
        mesh,
        world: crate::vertex::world_vertices(item, mesh),
        shader: Shader {
            model: item.features.model,
            material,
            texture,
            maps,
            lights: lights_of(frame, i, item)?,
            ambient: frame.ambient,
            exposure: frame.exposure,
            pass: item.features.pass,
            cutoff: item.alpha_cutoff as f64,
        },
        double_sided: item.features.double_sided,
        mirrored: item.features.mirrored,
    })
}

/// The world-space lights of `item`, with its light list checked against the frame (a
/// hand-built frame could name lights that are not there).
fn lights_of(
    frame: &GatheredFrame,
    i: usize,
    item: &DrawItem,
) -> Result<Vec<eyelet_shading::lighting::f64::Light>, ReferenceError> {
    let (start, end) = (item.lights.start, item.lights.end);
    let indices = frame
        .light_indices
        .get(start as usize..end as usize)
        .ok_or(ReferenceError::LightRange {
            item: i,
            start,
            end,
            len: frame.light_indices.len(),
        })?;
    indices
        .iter()
        .map(|&l| {
            frame
                .lights
                .get(l as usize)
                .map(|g| g.world)
                .ok_or(ReferenceError::LightIndex {
                    item: i,
                    index: l,
                    len: frame.lights.len(),
                })
        })
        .collect()
}

/// Meshes validate their indices on the way into a store; this keeps the rasterizer safe
/// even if that ever changed.
fn check_indices(item: usize, mesh: &Mesh) -> Result<(), ReferenceError> {
    let len = mesh.positions().len();
    for (triangle, tri) in mesh.indices().chunks_exact(3).enumerate() {
        if let Some(&vertex) = tri.iter().find(|&&v| v as usize >= len) {
            return Err(ReferenceError::VertexIndex {
                item,
                triangle,
                vertex,
                len,
            });
        }
    }
    Ok(())
}

fn render_prepared(
    items: &[Prepared],
    view: &GatheredView,
    settings: &RenderSettings,
    clear: DVec4,
) -> EyeImage {
    let mut target = Target::new(settings.width, settings.height, clear);
    crate::hidden::cover_hidden_area(&mut target, view);
    let per_vertex = settings.lighting == LightingRate::PerVertex;
    for item in items {
        let clip = crate::vertex::clip_positions(&item.world, &view.clip_from_world);
        let lit = (per_vertex && item.shader.model != ShadingModel::Unlit)
            .then(|| crate::vertex::vertex_lights(&item.world, &item.shader, view.position));
        for (t, tri) in item.mesh.indices().chunks_exact(3).enumerate() {
            let idx = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
            let lit = lit.as_deref();
            draw_triangle(
                &mut target,
                item,
                t as u32,
                idx,
                (&clip, lit),
                view.position,
            );
        }
    }
    target.into_image()
}

/// Clips, rasterizes, shades and merges triangle `t` (vertex indices `idx`) of `item`;
/// `lit` holds each vertex's light (front, back) where the item is lit per vertex.
fn draw_triangle(
    target: &mut Target,
    item: &Prepared,
    t: u32,
    idx: [usize; 3],
    (clip, lit): (&[DVec4], Option<&[[VertexLight; 2]]>),
    eye: DVec3,
) {
    let verts = idx.map(|i| item.world[i]);
    let lit = lit.map(|l| idx.map(|i| l[i]));
    let polygon = clip_triangle(idx.map(|i| clip[i]));
    let coverage = Coverage {
        item: item.index,
        triangle: t,
    };
    let (w, h) = (target.width(), target.height());
    for sub in polygon.fan() {
        let Some(screen) = screen_triangle(&sub, w, h) else {
            continue;
        };
        let pos = screen.map(|s| s.pos);
        let front = is_front_facing(signed_area(pos[0], pos[1], pos[2]), item.mirrored);
        if !front && !item.double_sided {
            continue;
        }
        let depths = screen.map(|s| s.depth);
        let inv_w = screen.map(|s| s.inv_w);
        let bary = sub.map(|v| v.bary);
        // The UV at any screen point of the sub-triangle's plane (inside or not, as a GPU's
        // helper pixels see it), for the footprint that picks the min or mag filter.
        let uv_at = |p: DVec2| {
            let l = screen_weights(pos, p);
            Varyings::interpolate(&verts, on_original(perspective_weights(l, inv_w), bary)).uv
        };
        let footprint_needed = item
            .shader
            .texture
            .into_iter()
            .chain(item.shader.maps.iter())
            .any(Sampled::needs_footprint);
        rasterize(pos, w, h, |x, y, l| {
            let z = depth(l, depths);
            if !target.depth_test(x, y, z) {
                return;
            }
            let b = on_original(perspective_weights(l, inv_w), bary);
            let v = Varyings::interpolate(&verts, b);
            // Differences across the pixel's 2×2 quad (from its top-left pixel), as a GPU
            // takes them for its level of detail.
            let footprint = footprint_needed.then(|| {
                let q = DVec2::new((x & !1) as f64 + 0.5, (y & !1) as f64 + 0.5);
                let o = uv_at(q);
                (uv_at(q + DVec2::X) - o, uv_at(q + DVec2::Y) - o)
            });
            let vertex_lit = lit.map(|l| interpolate_light(&l, b, front));
            if let Some(color) = item
                .shader
                .shade(&v, footprint, front, eye, vertex_lit.as_ref())
            {
                target.write(x, y, item.shader.pass, color, z, coverage);
            }
        });
    }
}

/// The per-vertex light at weights `b` on the three vertices, for the face's side.
fn interpolate_light(l: &[[VertexLight; 2]; 3], b: DVec3, front: bool) -> VertexLight {
    let side = usize::from(!front);
    let (a, c, d) = (l[0][side], l[1][side], l[2][side]);
    VertexLight {
        diffuse: a.diffuse * b.x + c.diffuse * b.y + d.diffuse * b.z,
        specular: a.specular * b.x + c.specular * b.y + d.specular * b.z,
    }
}

/// The screen-space (affine) weights of point `c` on triangle `p`, inside it or not.
fn screen_weights(p: [DVec2; 3], c: DVec2) -> [f64; 3] {
    let area = signed_area(p[0], p[1], p[2]);
    [
        signed_area(c, p[1], p[2]) / area,
        signed_area(p[0], c, p[2]) / area,
        signed_area(p[0], p[1], c) / area,
    ]
}

/// The three vertices of a clipped sub-triangle on screen, or `None` if one has no place
/// there (`w ≤ 0` or non-finite after the divide).
fn screen_triangle(sub: &[ClipVertex; 3], w: u32, h: u32) -> Option<[ScreenVertex; 3]> {
    let [a, b, c] = sub.map(|v| to_screen(v.clip, w, h));
    Some([a?, b?, c?])
}
