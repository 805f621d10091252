//! Screen-space fluid surface: the particles are splatted as spheres into a
//! view-distance texture (`render::fluid_splat`), which a separable
//! bilateral blur melts into one surface (`render::fluid_blur`); the
//! engine's main pass then shades it as water with its own depth
//! (`render::fluid_composite`). Thickness, splatted additively, tints it.

use bytemuck::{Pod, Zeroable};

use onde_sph::bindings;

use crate::camera::Camera;
use crate::render::DEPTH_FORMAT;
use crate::render::builders::{
    PARTICLE_INSTANCES, PipelineSpec, UniformBlock, depth_state, render_pipeline, render_target,
};
use crate::render::shaders;

/// Renderable everywhere, OpenGL included (32-bit float targets are not);
/// the shaders split the distance over two halves.
const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const THICKNESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// Horizontal + vertical blur rounds.
const BLUR_ROUNDS: usize = 2;
/// The surface is built at half the target's resolution (a quarter of the
/// pixels to splat and blur); the blur hides the difference.
const RESOLUTION_SCALE: f32 = 0.5;

/// `FluidView` in `shaders/render/fluid_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FluidView {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub inv_proj: [[f32; 4]; 4],
    /// width, height, 1/width, 1/height (px) of the surface textures.
    pub viewport: [f32; 4],
    /// Particle radius (m).
    pub radius: f32,
    /// [`super::ColorMode`] as a number.
    pub mode: u32,
    pub rest_density: f32,
    /// Blur radius in particle radii.
    pub blur_scale: f32,
    /// (1, 0) or (0, 1) in the blur passes.
    pub blur_dir: [f32; 2],
    pub _pad: [f32; 2],
}

/// What one frame of the surface needs to know.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceStyle {
    pub radius: f32,
    pub mode: u32,
    pub rest_density: f32,
}

struct Targets {
    size: (u32, u32),
    surface: [wgpu::TextureView; 2],
    thickness: wgpu::TextureView,
    depth: wgpu::TextureView,
    blur_groups: [wgpu::BindGroup; 2],
    composite_group: wgpu::BindGroup,
}

pub struct SurfaceRenderer {
    splat_depth: wgpu::RenderPipeline,
    splat_thickness: wgpu::RenderPipeline,
    blur: wgpu::RenderPipeline,
    composite: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    composite_layout: wgpu::BindGroupLayout,
    /// The view of the splat and composite passes, then of the horizontal
    /// and the vertical blur.
    views: [UniformBlock<FluidView>; 3],
    targets: Option<Targets>,
}

impl SurfaceRenderer {
    pub fn new(
        device: &wgpu::Device,
        camera_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let view_size = size_of::<FluidView>() as u64;
        let view_entry =
            |b| bindings::uniform(b, wgpu::ShaderStages::VERTEX_FRAGMENT, false, view_size);
        let view_layout = bindings::layout(device, "render::fluid view", &[view_entry(0)]);
        let texture_layout =
            bindings::layout(device, "render::fluid_blur source", &[bindings::texture(0)]);
        let composite_layout = bindings::layout(
            device,
            "render::fluid_composite inputs",
            &[view_entry(0), bindings::texture(1), bindings::texture(2)],
        );
        let splat = shaders::FLUID_SPLAT.module(device);
        let blur = shaders::FLUID_BLUR.module(device);
        let composite = shaders::FLUID_COMPOSITE.module(device);
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::OVER,
        };
        // [main, horizontal blur, vertical blur]
        let views = [0, 1, 2]
            .map(|_| UniformBlock::with_layout(device, "render::fluid view", &view_layout));
        let less = || Some(depth_state(true, wgpu::CompareFunction::Less));
        let spec = |label, module, vertex, fragment, groups, particles: bool| PipelineSpec {
            label,
            module,
            vertex,
            fragment,
            groups,
            buffers: if particles { &PARTICLE_INSTANCES } else { &[] },
            primitive: wgpu::PrimitiveState::default(),
            target: SURFACE_FORMAT.into(),
            depth: None,
            samples: 1,
        };
        let view = &view_layout;
        Self {
            splat_depth: render_pipeline(
                device,
                PipelineSpec {
                    depth: less(),
                    ..spec(
                        "render::fluid_splat depth",
                        &splat,
                        "vs_main",
                        "fs_depth",
                        &[view],
                        true,
                    )
                },
            ),
            splat_thickness: render_pipeline(
                device,
                PipelineSpec {
                    target: wgpu::ColorTargetState {
                        format: THICKNESS_FORMAT,
                        blend: Some(additive),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                    ..spec(
                        "render::fluid_splat thickness",
                        &splat,
                        "vs_thickness",
                        "fs_thickness",
                        &[view],
                        true,
                    )
                },
            ),
            blur: render_pipeline(
                device,
                spec(
                    shaders::FLUID_BLUR.label,
                    &blur,
                    "vs_fullscreen",
                    "fs_main",
                    &[view, &texture_layout],
                    false,
                ),
            ),
            composite: render_pipeline(
                device,
                PipelineSpec {
                    target: color_format.into(),
                    depth: less(),
                    samples: sample_count,
                    ..spec(
                        shaders::FLUID_COMPOSITE.label,
                        &composite,
                        "vs_fullscreen",
                        "fs_main",
                        &[camera_layout, &composite_layout],
                        false,
                    )
                },
            ),
            texture_layout,
            composite_layout,
            views,
            targets: None,
        }
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label, format| render_target(device, label, size, format, 1, true);
        let surface = [
            texture("render::fluid surface a", SURFACE_FORMAT),
            texture("render::fluid surface b", SURFACE_FORMAT),
        ];
        let thickness = texture("render::fluid thickness", THICKNESS_FORMAT);
        let depth = texture("render::fluid depth", DEPTH_FORMAT);
        let blur_groups = [0, 1].map(|i| {
            let source = wgpu::BindingResource::TextureView(&surface[i]);
            bindings::group(
                device,
                "render::fluid_blur source",
                &self.texture_layout,
                [source],
            )
        });
        let composite_group = bindings::group(
            device,
            "render::fluid_composite inputs",
            &self.composite_layout,
            [
                self.views[0].buffer.as_entire_binding(),
                wgpu::BindingResource::TextureView(&surface[0]),
                wgpu::BindingResource::TextureView(&thickness),
            ],
        );
        self.targets = Some(Targets {
            size,
            surface,
            thickness,
            depth,
            blur_groups,
            composite_group,
        });
    }

    /// Splats and blurs this frame's surface (before the main pass).
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        camera: &Camera,
        size: (u32, u32),
        style: SurfaceStyle,
        particles: (&wgpu::Buffer, &wgpu::Buffer, u32),
    ) {
        let size = (
            ((size.0 as f32 * RESOLUTION_SCALE) as u32).max(1),
            ((size.1 as f32 * RESOLUTION_SCALE) as u32).max(1),
        );
        self.ensure_targets(device, size);
        let (w, h) = (size.0 as f32, size.1 as f32);
        let proj = camera.projection(w / h);
        let base = FluidView {
            view: camera.view().to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            inv_proj: proj.inverse().to_cols_array_2d(),
            viewport: [w, h, 1.0 / w, 1.0 / h],
            radius: style.radius,
            mode: style.mode,
            rest_density: style.rest_density,
            blur_scale: 4.0,
            blur_dir: [0.0, 0.0],
            _pad: [0.0; 2],
        };
        for (i, dir) in [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]].into_iter().enumerate() {
            let v = FluidView {
                blur_dir: dir,
                ..base
            };
            self.views[i].write(queue, &v);
        }
        let Some(t) = &self.targets else { return };
        let (positions, velocities, count) = particles;
        let color = |view, load| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render::fluid_splat depth"),
                color_attachments: &[color(&t.surface[0], clear)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_depth);
            pass.set_bind_group(0, &self.views[0].group, &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render::fluid_splat thickness"),
                color_attachments: &[color(&t.thickness, clear)],
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_thickness);
            pass.set_bind_group(0, &self.views[0].group, &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        for _ in 0..BLUR_ROUNDS {
            // a -> b horizontally, b -> a vertically
            for (src, dst, uniform) in [(0usize, 1usize, 1usize), (1, 0, 2)] {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("render::fluid_blur"),
                    color_attachments: &[color(&t.surface[dst], wgpu::LoadOp::Load)],
                    ..Default::default()
                });
                pass.set_pipeline(&self.blur);
                pass.set_bind_group(0, &self.views[uniform].group, &[]);
                pass.set_bind_group(1, &t.blur_groups[src], &[]);
                pass.draw(0..3, 0..1);
            }
        }
    }

    /// Shades the surface inside the main pass.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, camera_group: &wgpu::BindGroup) {
        let Some(t) = &self.targets else { return };
        pass.set_pipeline(&self.composite);
        pass.set_bind_group(0, camera_group, &[]);
        pass.set_bind_group(1, &t.composite_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
