//! Hostile input refused, never rendered silently black: an invalid light is left out (the
//! image is the image without it), an invalid frame value fails `render` with the field
//! named, and eye targets must be sRGB (or float) because the shader writes linear colour.

mod common;

use common::*;
use eyelet_render::{EyeTargets, EyeTextures, RenderError, Renderer, RendererSettings};
use eyelet_scene::ShadingModel;
use eyelet_testkit::scenes as test_scenes;
use glam::{DVec3, Vec3};

#[test]
fn a_nan_intensity_light_renders_as_the_scene_without_it_not_black() {
    let mut scene = test_scenes::shading(ShadingModel::Phong);
    let (without, _) = render_srgb(&scene, RendererSettings::default());
    let lit = without[0].rgba8.iter().filter(|p| p[0] > 60).count();
    assert!(lit > 100, "expected a lit scene, got {lit} bright pixels");

    scene.point_light(DVec3::new(-1.0, 2.0, -2.0), Vec3::ONE, f32::NAN, None);
    scene.update();
    let (with, stats) = render_srgb(&scene, RendererSettings::default());
    assert_eq!(
        stats.lights, 2,
        "expected the NaN light left out of the array"
    );
    assert_same_images("with a NaN light against without it", &with, &without);
}

#[test]
fn an_invalid_exposure_ambient_or_eye_view_fails_render_naming_the_field() {
    let scene = test_scenes::shading(ShadingModel::BlinnPhong);
    let c = ctx();
    let eyes = EyeTextures::new(c, 8, 8, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let mut r = Renderer::new(c, RendererSettings::default());
    assert!(
        r.render(scene.frame(), &scene.assets(), eyes.targets())
            .is_ok()
    );

    type Break = fn(&mut eyelet_scene::GatheredFrame);
    let cases: [(&str, Break); 5] = [
        ("exposure", |f| f.exposure = f64::NAN),
        ("ambient", |f| f.ambient.x = f64::INFINITY),
        ("views[0].position", |f| f.views[0].position.y = f64::NAN),
        ("views[1].fov", |f| f.views[1].fov.angle_down = 2.0),
        ("views[0].near", |f| f.views[0].near = -0.1),
    ];
    for (field, break_it) in cases {
        let mut frame = scene.frame().clone();
        break_it(&mut frame);
        match r.render(&frame, &scene.assets(), eyes.targets()) {
            Err(RenderError::Frame(e)) => assert_eq!(e.field(), field, "{e}"),
            other => panic!("{field}: expected RenderError::Frame, got {other:?}"),
        }
    }
}

#[test]
fn eye_targets_must_be_srgb_or_float() {
    let scene = test_scenes::inside_view();
    let c = ctx();
    let unorm = wgpu::TextureFormat::Rgba8Unorm;
    match EyeTextures::new(c, 8, 8, unorm) {
        Err(RenderError::InvalidTargets(m)) => assert!(m.contains("Rgba8Unorm"), "{m}"),
        other => panic!("expected InvalidTargets naming Rgba8Unorm, got {other:?}"),
    }

    // Targets a headset could hand over, built from a plain UNORM texture.
    let texture = c.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("unorm eyes"),
        size: wgpu::Extent3d {
            width: 8,
            height: 8,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: unorm,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    assert!(matches!(
        EyeTargets::from_texture(&texture),
        Err(RenderError::InvalidTargets(_))
    ));
    let layer = |i| {
        texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: i,
            array_layer_count: Some(1),
            ..Default::default()
        })
    };
    let targets = EyeTargets {
        layers: [layer(0), layer(1)],
        array: texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        }),
        format: unorm,
        width: 8,
        height: 8,
        depth: None,
        keeps_image: true,
    };
    let mut r = Renderer::new(c, RendererSettings::default());
    match r.render(scene.frame(), &scene.assets(), &targets) {
        Err(RenderError::InvalidTargets(m)) => assert!(m.contains("Rgba8Unorm"), "{m}"),
        other => panic!("expected InvalidTargets naming Rgba8Unorm, got {other:?}"),
    }

    for format in [
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Rgba16Float,
    ] {
        let eyes = EyeTextures::new(c, 8, 8, format).unwrap();
        let got = r.render(scene.frame(), &scene.assets(), eyes.targets());
        assert!(got.is_ok(), "{format:?}: expected Ok, got {got:?}");
    }
}
