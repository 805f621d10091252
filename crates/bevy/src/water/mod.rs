//! The fluid drawn into each 3D camera's view, after Bevy's opaque and
//! transparent passes (`Core3d`'s main pass), before its post-processing:
//! Bevy's depth becomes standard depth for the water's projection
//! ([`depth`]), the view's colour is copied for the water to refract, and
//! onde-water's surface (or the spheres) is drawn over the view.

use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::renderer::{RenderContext, RenderQueue, ViewQuery};
use bevy::render::view::{ExtractedView, ViewDepthStencilTexture, ViewTarget};
use onde_water::{Particles, SceneTextures, WaterConfig, WaterRenderer, WaterStyle, WaterView};

use crate::components::WaterLook;
use crate::convert::{mat_from_onde, mat_to_onde};
use crate::extract::ExtractedFluid;
use crate::simulate::FluidRender;

pub mod depth;
mod spheres;

use depth::{ConvertUniform, DepthConvert, WATER_DEPTH_FORMAT};
use spheres::{Spheres, SpheresUniform};

/// The water of one view: its renderer, its copy of the view's colour and
/// its depth, remade when the view's format, size or samples change.
struct ViewWater {
    key: (wgpu::TextureFormat, (u32, u32), u32),
    renderer: WaterRenderer,
    spheres: Spheres,
    convert: DepthConvert,
    scene_copy: wgpu::Texture,
    scene_view: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl ViewWater {
    fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        key: (wgpu::TextureFormat, (u32, u32), u32),
        scale: Option<f32>,
    ) -> Self {
        let (format, size, samples) = key;
        let mut config = WaterConfig::new(format, WATER_DEPTH_FORMAT).scaled_for(device);
        if let Some(s) = scale {
            config.scale = s.clamp(0.25, 1.0);
        }
        let scene_copy = onde_gpu::render::render_texture(
            device,
            "onde_bevy::scene copy",
            size,
            format,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let depth = onde_gpu::render::render_texture(
            device,
            "onde_bevy::water depth",
            size,
            WATER_DEPTH_FORMAT,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        Self {
            key,
            renderer: WaterRenderer::new(device, queue, &config),
            spheres: Spheres::new(device, format),
            convert: DepthConvert::new(device, samples),
            scene_view: scene_copy.create_view(&Default::default()),
            scene_copy,
            depth: depth.create_view(&Default::default()),
        }
    }
}

/// Every view's water, and the views already told why they get none.
#[derive(Resource, Default)]
pub struct ViewWaters {
    views: HashMap<Entity, ViewWater>,
    refused: HashSet<Entity>,
}

/// The water's projection for Bevy's `clip_from_view`: the same
/// perspective with standard depth (0 near, 1 far); `None` for an
/// orthographic or a custom projection.
pub fn water_projection(clip_from_view: Mat4) -> Option<Mat4> {
    let m = clip_from_view;
    // Bevy's perspective is infinite reverse Z: w = -z, z_clip = near
    if m.z_axis.w != -1.0 || m.w_axis.w != 0.0 || m.z_axis.z != 0.0 {
        return None;
    }
    let near = m.w_axis.z;
    let (fy, aspect) = (m.y_axis.y, m.y_axis.y / m.x_axis.x);
    if !(near > 0.0 && fy > 0.0 && aspect > 0.0) {
        return None;
    }
    let fov = 2.0 * (1.0 / fy).atan();
    let far = (near * 1.0e5).max(1000.0);
    let mut p = mat_from_onde(onde_glam::Mat4::perspective_rh(fov, aspect, near, far));
    // an off-centre (jittered or sub-view) projection keeps its offset
    p.z_axis.x = m.z_axis.x;
    p.z_axis.y = m.z_axis.y;
    Some(p)
}

/// Draws the fluid into the view the `Core3d` schedule runs for.
#[allow(clippy::too_many_arguments)]
pub fn draw_water(
    view: ViewQuery<(
        &ExtractedView,
        &ExtractedCamera,
        &ViewTarget,
        &ViewDepthStencilTexture,
    )>,
    state: Res<FluidRender>,
    frame: Res<ExtractedFluid>,
    mut waters: ResMut<ViewWaters>,
    queue: Res<RenderQueue>,
    mut ctx: RenderContext,
) {
    let entity = view.entity();
    let (extracted, camera, target, depth) = view.into_inner();
    let Some(fluid) = &state.fluid else { return };
    let look = frame.settings.look;
    if look == WaterLook::Hidden || fluid.is_empty() {
        return;
    }
    let Some(size) = camera.physical_target_size else {
        return;
    };
    let size = (size.x, size.y);
    let depth_texture = depth.texture();
    let usable = depth_texture
        .usage()
        .contains(wgpu::TextureUsages::TEXTURE_BINDING);
    let Some(proj) = water_projection(extracted.clip_from_view).filter(|_| usable) else {
        if waters.refused.insert(entity) {
            error!(
                "onde: the water is not drawn in view {entity}: {}",
                if usable {
                    "it needs a perspective projection"
                } else {
                    "its depth texture is not bindable (spawn the camera with the plugin \
                     added, or add TEXTURE_BINDING to Camera3d::depth_texture_usages)"
                }
            );
        }
        return;
    };
    let device = ctx.render_device().wgpu_device().clone();
    let queue: &wgpu::Queue = &queue;
    let samples = depth_texture.sample_count();
    let key = (target.main_texture_format(), size, samples);
    if waters.views.get(&entity).is_none_or(|w| w.key != key) {
        let water = ViewWater::new(&device, queue, key, frame.settings.scale);
        waters.views.insert(entity, water);
    }
    let Some(water) = waters.views.get_mut(&entity) else {
        return;
    };
    let view_matrix = extracted.world_from_view.to_matrix().inverse();
    let encoder = ctx.command_encoder();
    // the view's depth as the water reads it, and its colour to see through
    let bevy_depth = depth_texture.create_view(&wgpu::TextureViewDescriptor {
        aspect: wgpu::TextureAspect::DepthOnly,
        ..Default::default()
    });
    water.convert.record(
        &device,
        queue,
        encoder,
        &ConvertUniform {
            bevy_inv_proj: extracted.clip_from_view.inverse().to_cols_array_2d(),
            water_proj: proj.to_cols_array_2d(),
            size: [size.0 as f32, size.1 as f32, 0.0, 0.0],
        },
        &bevy_depth,
        &water.depth,
    );
    let main = target.main_texture();
    encoder.copy_texture_to_texture(
        main.as_image_copy(),
        water.scene_copy.as_image_copy(),
        wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
    );
    let params = fluid.params();
    let particles = Particles {
        positions: fluid.positions_buffer(),
        velocities: fluid.velocities_buffer(),
        count: fluid.capacity() as u32,
        live: Some(fluid.count_buffer()),
    };
    let water_view = WaterView::new(mat_to_onde(view_matrix), mat_to_onde(proj));
    match look {
        WaterLook::Water => water.renderer.prepare(
            &device,
            queue,
            encoder,
            &water_view,
            size,
            WaterStyle::water(params.particle_spacing, params.rest_density),
            particles,
            SceneTextures {
                color: &water.scene_view,
                depth: &water.depth,
            },
        ),
        _ => {
            let sun =
                view_matrix.transform_vector3(Vec3::from_array(water_view.sun_dir.to_array()));
            water.spheres.write(
                queue,
                &SpheresUniform {
                    view: view_matrix.to_cols_array_2d(),
                    proj: proj.to_cols_array_2d(),
                    light: sun.normalize_or_zero().extend(0.0).to_array(),
                    radius: 0.5 * params.particle_spacing,
                    speed_scale: 3.0,
                    _pad: [0.0; 2],
                },
            );
            water.spheres.copy_count(encoder, fluid.count_buffer());
        }
    }
    let spheres = look == WaterLook::Spheres;
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("onde_bevy::water"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target.main_texture_view(),
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &water.depth,
            // the spheres sort against each other; the water only tests
            depth_ops: spheres.then_some(wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    });
    if spheres {
        water
            .spheres
            .draw(&mut pass, particles.positions, particles.velocities);
    } else {
        let foam = fluid
            .foam_buffers()
            .map(|(positions, velocities, count)| Particles {
                positions,
                velocities,
                count,
                live: None,
            });
        water.renderer.draw(&mut pass, foam);
    }
}

/// Forgets the water of views that are gone.
pub fn forget_views(mut waters: ResMut<ViewWaters>, views: Query<Entity, With<ExtractedView>>) {
    let live: HashSet<Entity> = views.iter().collect();
    waters.views.retain(|e, _| live.contains(e));
    waters.refused.retain(|e| live.contains(e));
}
