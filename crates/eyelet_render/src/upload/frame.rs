//! The upload stage of one frame, in the order [`Renderer::render`] runs it: the pipelines
//! the plan needs, then what changed (meshes and textures, instance slots and light lists,
//! the placements in draw order, the draws' materials, the light array, the views), and the
//! bytes each wrote.

use eyelet_scene::{GatheredFrame, SceneAssets};

use crate::Renderer;

/// Scene bytes one frame uploaded, by kind.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Uploaded {
    pub assets: u64,
    pub instances: super::InstanceBytes,
    pub order: u64,
    pub lights: u64,
    /// The hidden area's vertices.
    pub hidden: u64,
    /// The view uniforms (in no count of [`FrameStats`](crate::FrameStats)).
    pub views: u64,
}

impl Uploaded {
    /// Everything but the draw order (which `FrameStats::order_bytes` counts apart).
    pub fn total(&self) -> u64 {
        self.assets
            + self.instances.instances
            + self.instances.light_lists
            + self.lights
            + self.hidden
    }

    /// Whether anything at all was written.
    pub fn any(&self) -> bool {
        self.total() + self.order + self.views > 0
    }
}

impl Renderer {
    /// Builds the pipelines the plan needs and uploads what changed: meshes and textures,
    /// instance slots and light lists, the placements in draw order, the light array, the
    /// views.
    pub(crate) fn upload(&mut self, frame: &GatheredFrame, assets: &SceneAssets) -> Uploaded {
        let device = self.ctx.device.clone();
        let mut up = Uploaded::default();
        self.scene.free_removed(assets);
        self.pipelines.created = 0;
        for key in &self.plan.keys {
            self.pipelines.prepare(&device, key);
        }
        for b in &self.plan.batches {
            up.assets += self.scene.ensure_mesh(
                &self.ctx,
                assets.meshes,
                b.mesh,
                self.settings.share_mesh_buffers,
            );
            let m = b.maps;
            for t in [
                b.texture.filter(|_| b.key.textured),
                m.normal,
                m.occlusion,
                m.emissive,
            ]
            .into_iter()
            .flatten()
            {
                if let Some(tex) = assets.textures.get(t) {
                    let sampler = self.pipelines.sampler(&device, &tex.sampler);
                    up.assets += self.scene.ensure_texture(
                        &self.ctx,
                        &self.pipelines.layouts,
                        &sampler,
                        assets.textures,
                        t,
                        self.settings.mipmaps,
                    );
                }
            }
            if b.key.has_maps() {
                self.scene
                    .ensure_maps(&device, &self.pipelines.layouts, b.maps);
            }
        }
        let layouts = &self.pipelines.layouts;
        up.instances = self
            .scene
            .upload_instances(&self.ctx, layouts, frame, assets);
        let placed = self
            .scene
            .upload_placements(&self.ctx, self.plan.order(), self.plan.rebuilt);
        up.instances.instances += placed.moved;
        up.order = placed.order;
        up.instances.instances += self.scene.upload_draw_materials(
            &self.ctx,
            layouts,
            (&self.plan.batches, self.plan.shared_stamp),
            assets,
            frame,
        );
        up.lights = self.scene.upload_lights(&self.ctx, layouts, frame);
        up.views = self
            .scene
            .upload_views(&self.ctx, frame, self.hidden.reach());
        up
    }
}
