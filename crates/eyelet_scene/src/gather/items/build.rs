//! One entity's draw item, built from its components and the assets they name: the
//! features its pipeline needs, its alpha mode, its maps (those the mesh can carry), its
//! light list. What cannot be drawn is said once through `tracing`, never dropped silently.

use super::{Ctx, ItemData, ItemMemory};
use crate::AlphaMode;
use crate::gather::{DrawFeatures, DrawItem, DrawMaps, DrawPass, GatheredLight};
use crate::light_lists::build_list;

impl ItemMemory {
    /// The item of one entity (its light list in `self.list`) and how many light-list
    /// entries were cut from it; `None` when it is not drawn (hidden, out of view, or an
    /// asset it names is gone, which is reported once).
    #[inline]
    pub(super) fn build(
        &mut self,
        ctx: &Ctx,
        lights: &[GatheredLight],
        (entity, mesh3d, material3d, global, bounds, visible): ItemData,
        slot: u32,
    ) -> Option<(DrawItem, u32)> {
        let (Some(mesh), Some(material)) =
            (ctx.meshes.get(mesh3d.0), ctx.materials.get(material3d.0))
        else {
            // Not drawn, but never silently: said once while it lasts.
            if self.reported_missing.insert(entity) {
                tracing::warn!(
                    ?entity,
                    "not drawn: its {} was removed from the asset store",
                    if ctx.meshes.contains(mesh3d.0) {
                        "material"
                    } else {
                        "mesh"
                    }
                );
            }
            return None;
        };
        if !self.reported_missing.is_empty() {
            self.reported_missing.remove(&entity);
        }
        if !visible.0 {
            return None;
        }
        self.list.clear();
        let mut cut_count = 0;
        if let Some((i, n)) = build_list(lights, bounds, ctx.cap, &mut self.list, &mut self.ranked)
        {
            cut_count = n;
            let light = lights[i as usize].entity;
            // Each light once; while others are reported, at debug level, so a scene of
            // hundreds of lights over the cap says so in one line, not one per light.
            let first = self.reported_cut.is_empty();
            if self.reported_cut.insert(light) {
                if first {
                    tracing::warn!(
                        ?light,
                        item = ?entity,
                        cap = ctx.cap,
                        "a light was left out of an item's light list: more than \
                         MaxLightsPerItem lights reach it and this one is among the least \
                         significant (the next lights cut are logged at debug level; \
                         FrameStats::lights_cut counts the entries cut each frame)"
                    );
                } else {
                    tracing::debug!(
                        ?light,
                        item = ?entity,
                        cap = ctx.cap,
                        "another light was left out of an item's light list"
                    );
                }
            }
        }
        let world_from_local = global.affine();
        let mirrored = global.is_mirrored();
        let has_uvs = mesh.uvs().is_some();
        let texture = material.base_color_texture.filter(|_| has_uvs);
        let normal_usable = has_uvs && mesh.tangents().is_some();
        if material.normal_texture.is_some()
            && !normal_usable
            && self.reported_unmapped.insert(entity)
        {
            tracing::warn!(
                ?entity,
                "its material's normal map is not drawn: the mesh has no UVs or no tangents \
                 (Mesh::with_tangents or Mesh::with_generated_tangents)"
            );
        }
        let maps = DrawMaps {
            normal: material.normal_texture.filter(|_| normal_usable),
            occlusion: material.occlusion_texture.filter(|_| has_uvs),
            emissive: material.emissive_texture.filter(|_| has_uvs),
        };
        let (pass, alpha_cutoff) = match material.alpha_mode {
            AlphaMode::Opaque => (DrawPass::Opaque, 0.0),
            AlphaMode::Mask(c) => (DrawPass::Mask, c),
            AlphaMode::Blend => (DrawPass::Blend, 0.0),
        };
        let item = DrawItem {
            entity,
            slot,
            mesh: mesh3d.0,
            material: material3d.0,
            texture,
            maps,
            features: DrawFeatures {
                pass,
                model: material.model,
                textured: texture.is_some(),
                vertex_colors: mesh.colors().is_some(),
                double_sided: material.double_sided,
                mirrored,
                normal_mapped: maps.normal.is_some(),
                occlusion_mapped: maps.occlusion.is_some(),
                emissive_mapped: maps.emissive.is_some(),
            },
            alpha_cutoff,
            world_from_local,
            view_depth: (bounds.center - ctx.head).dot(ctx.forward),
            lights: 0..0,
        };
        Some((item, cut_count))
    }
}
