//! What the checks share: the eye size, a window, eye textures holding a known pattern,
//! a small lit scene and the flatscreen headset.

use super::*;

/// Pixels per eye: small, as every GPU test here.
pub(crate) const EYE: (u32, u32) = (96, 64);

pub(crate) fn open(
    desktop: &mut Desktop,
    size: (u32, u32),
) -> Result<std::sync::Arc<Window>, String> {
    desktop
        .open_window(
            Window::default_attributes()
                .with_title("eyelet test")
                .with_inner_size(PhysicalSize::new(size.0, size.1))
                .with_resizable(true),
        )
        .map_err(|e| e.to_string())
}

/// A 2-layer sRGB texture holding a known pattern per eye (every 8-bit value in each
/// channel, the eyes and the top and bottom told apart), as a headset's eye image would be.
pub(crate) struct PatternEyes {
    pub _texture: wgpu::Texture,
    pub targets: EyeTargets,
    pub images: [Frame; 2],
}

pub(crate) fn pattern_eyes(gpu: &GpuContext) -> Result<PatternEyes, String> {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("pattern eyes"),
        size: wgpu::Extent3d {
            width: EYE.0,
            height: EYE.1,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let images = [eye_pattern(EYE, 0), eye_pattern(EYE, 1)];
    for (layer, image) in images.iter().enumerate() {
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            image.rgba.as_flattened(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(EYE.0 * 4),
                rows_per_image: Some(EYE.1),
            },
            wgpu::Extent3d {
                width: EYE.0,
                height: EYE.1,
                depth_or_array_layers: 1,
            },
        );
    }
    let targets = EyeTargets::from_texture(&texture).map_err(|e| e.to_string())?;
    Ok(PatternEyes {
        _texture: texture,
        targets,
        images,
    })
}

/// A lit sphere left of centre and a box to the right in front of the default head, so the
/// eyes differ and left, right and top, bottom are told apart.
pub(crate) fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let sphere = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::uv_sphere(0.4, 24, 12))
        .unwrap();
    let cube = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.5))
        .unwrap();
    let red = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(ShadingModel::Phong, Vec3::new(0.8, 0.1, 0.1)))
        .unwrap();
    let green = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(
            ShadingModel::Lambert,
            Vec3::new(0.1, 0.7, 0.2),
        ))
        .unwrap();
    world.spawn((
        Mesh3d(sphere),
        Material3d(red),
        Transform::from_xyz(-0.4, 1.8, -2.0),
    ));
    world.spawn((
        Mesh3d(cube),
        Material3d(green),
        Transform::from_xyz(0.5, 1.3, -2.5),
    ));
    world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 6.0,
            range: None,
        },
        Transform::from_xyz(1.0, 2.5, 0.0),
    ));
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

pub(crate) fn frames_of(images: &[eyelet_render::EyeImage; 2]) -> [Frame; 2] {
    images.clone().map(|i| Frame {
        width: i.width,
        height: i.height,
        rgba: i.rgba8,
    })
}

pub(crate) fn flatscreen(gpu: &GpuContext) -> Result<FlatscreenHeadset, String> {
    let mut headset = FlatscreenHeadset::new(
        gpu,
        FlatscreenSettings {
            width: EYE.0,
            height: EYE.1,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    headset.set_read_back(true);
    Ok(headset)
}
