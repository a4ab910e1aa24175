//! Alpha-mask decisions: whether a renderer kept or discarded the same masked fragments as
//! the reference, judged on every pixel of the masked items' footprint.
//!
//! [`compare`](crate::compare) leaves out pixels next to a coverage edge, and a mask's
//! cut-out contour is one, so it cannot see decisions that differ right at the cutoff. The
//! probe renders the reference twice more, with the masked items opaque (their whole
//! footprint) and hidden (what shows through a discarded fragment), and asks of each
//! footprint pixel which of the two the rendered image is nearer.

use eyelet_reference::{Coverage, EyeImage as ReferenceImage, ReferenceError, RenderSettings};
use eyelet_scene::{AlphaMode, AssetError, Assets, DrawPass, Material, Visibility};

use crate::scenes::TestScene;

/// Why the mask references could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum MaskError {
    /// The scene's world has no asset stores.
    #[error("the scene has no asset stores (init_scene did not run)")]
    MissingStores,
    /// A material could not be switched.
    #[error(transparent)]
    Asset(#[from] AssetError),
    /// The reference refused the frame.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
}

/// Mask decisions judged and how many differ from the reference's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaskDecisions {
    /// Footprint pixels where a decision was judged.
    pub decided: u64,
    /// Of those, pixels where the renderer kept a fragment the reference discarded, or the
    /// reverse.
    pub disagreements: u64,
}

impl MaskDecisions {
    /// The share of decisions that differ (0 when none was judged).
    #[must_use]
    pub fn share(&self) -> f64 {
        self.disagreements as f64 / self.decided.max(1) as f64
    }

    /// Both counts added.
    #[must_use]
    pub fn plus(self, other: Self) -> Self {
        Self {
            decided: self.decided + other.decided,
            disagreements: self.disagreements + other.disagreements,
        }
    }
}

/// The reference's images of `scene`'s current frame, both eyes, `size` pixels a side.
pub fn reference(
    scene: &TestScene,
    settings: &RenderSettings,
) -> Result<[ReferenceImage; 2], MaskError> {
    let assets =
        eyelet_reference::SceneAssets::from_world(&scene.world).ok_or(MaskError::MissingStores)?;
    Ok(eyelet_reference::render(scene.frame(), &assets, settings)?)
}

/// The reference images mask decisions are judged with, both eyes.
pub struct MaskReferences {
    /// The masked items' indices in the frame.
    pub items: Vec<u32>,
    /// The masked items drawn opaque.
    pub unmasked: [ReferenceImage; 2],
    /// The masked items hidden.
    pub behind: [ReferenceImage; 2],
}

impl MaskReferences {
    /// Renders them for `scene`'s current frame; `None` when it has no masked item. Leaves
    /// the scene with the masked items hidden (their materials as they were).
    pub fn render(
        scene: &mut TestScene,
        settings: &RenderSettings,
    ) -> Result<Option<Self>, MaskError> {
        let masked: Vec<_> = (scene.frame().items.iter().enumerate())
            .filter(|(_, it)| it.features.pass == DrawPass::Mask)
            .map(|(i, it)| (i as u32, it.entity, it.material))
            .collect();
        if masked.is_empty() {
            return Ok(None);
        }
        let mut modes = Vec::with_capacity(masked.len());
        for (_, _, m) in &masked {
            scene
                .world
                .resource_mut::<Assets<Material>>()
                .modify(*m, |mat| {
                    modes.push(mat.alpha_mode);
                    mat.alpha_mode = AlphaMode::Opaque;
                })?;
        }
        scene.update();
        let unmasked = reference(scene, settings)?;
        for ((_, e, m), mode) in masked.iter().zip(modes) {
            let mut materials = scene.world.resource_mut::<Assets<Material>>();
            materials.modify(*m, |mat| mat.alpha_mode = mode)?;
            scene.world.entity_mut(*e).insert(Visibility::Hidden);
        }
        scene.update();
        let behind = reference(scene, settings)?;
        Ok(Some(Self {
            items: masked.iter().map(|m| m.0).collect(),
            unmasked,
            behind,
        }))
    }

    /// Judges `rendered` (eye `eye` of the frame, RGBA8 sRGB) against `masked`, the
    /// reference's image of the same frame.
    #[must_use]
    pub fn judge(
        &self,
        eye: usize,
        masked: &ReferenceImage,
        rendered: &[[u8; 4]],
    ) -> MaskDecisions {
        MaskProbe {
            masked,
            unmasked: &self.unmasked[eye],
            behind: &self.behind[eye],
            mask_items: &self.items,
        }
        .judge(rendered)
    }
}

/// `|a − b|` per colour channel.
#[must_use]
pub fn abs_diff(a: [u8; 4], b: [u8; 4]) -> [u8; 3] {
    [
        a[0].abs_diff(b[0]),
        a[1].abs_diff(b[1]),
        a[2].abs_diff(b[2]),
    ]
}

/// Whether pixel `i` of `cov` (`width` wide) has the coverage of all its 3×3 neighbours
/// inside the image.
fn interior(cov: &[Coverage], width: usize, height: usize, i: usize) -> bool {
    let (x, y) = (i % width, i / width);
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(width - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(height - 1));
    (y0..=y1).all(|j| (x0..=x1).all(|k| cov[j * width + k] == cov[i]))
}

/// One eye's reference images for judging alpha-mask decisions.
pub struct MaskProbe<'a> {
    /// The frame's own reference image.
    pub masked: &'a ReferenceImage,
    /// The same frame with every masked item drawn opaque: the items' whole footprint.
    pub unmasked: &'a ReferenceImage,
    /// The same frame without the masked items: what shows through a discarded fragment.
    pub behind: &'a ReferenceImage,
    /// The masked items' indices in the frame.
    pub mask_items: &'a [u32],
}

impl MaskProbe<'_> {
    /// Judges the mask decisions of `rendered` (this eye's image): on pixels inside a masked
    /// item's unmasked footprint (away from its geometric edges) where the surface and what
    /// is behind it differ clearly, the renderer kept the fragment when its pixel is nearer
    /// the surface's colour than the colour behind.
    #[must_use]
    pub fn judge(&self, rendered: &[[u8; 4]]) -> MaskDecisions {
        let (w, h) = (self.unmasked.width as usize, self.unmasked.height as usize);
        let cov = &self.unmasked.coverage;
        let mut out = MaskDecisions::default();
        for (i, (&g, &surface)) in rendered.iter().zip(cov).enumerate() {
            if !self.mask_items.contains(&surface.item) || !interior(cov, w, h, i) {
                continue;
            }
            let (s, b) = (self.unmasked.srgb8[i], self.behind.srgb8[i]);
            if abs_diff(s, b).into_iter().max().unwrap_or(0) < 16 {
                continue;
            }
            let dist = |p: [u8; 4]| abs_diff(g, p).iter().map(|&d| d as u32).sum::<u32>();
            let kept = dist(s) < dist(b);
            let reference_kept = self.masked.coverage[i] == surface;
            out.decided += 1;
            out.disagreements += u64::from(kept != reference_kept);
        }
        out
    }
}
