//! Onde's fluid in someone else's wgpu app: this program opens its own
//! window and device (with the limits `onde_sph::required_limits` asks
//! for), draws a ground and a box with its own shader, steps a dam break
//! around the box every frame and draws the water over its scene with
//! `onde_water`. Nothing of `onde-engine` is used.
//!
//! ```text
//! cargo run --release --example embed                      # a window
//! cargo run --example embed -- --frames 60 --screenshot out.png   # a PNG, no window
//! ```
//! `WGPU_BACKEND=vulkan|gl` picks the backend.

use std::sync::Arc;

use anyhow::{Context, bail};
use glam::{Mat4, Vec3};
use onde_sph::setup::{fill_box, remove_inside};
use onde_sph::{Aabb, Collider, ColliderShape, Fluid, FluidParams};
use onde_water::{Particles, SceneTextures, WaterConfig, WaterRenderer, WaterStyle, WaterView};
use wgpu::util::DeviceExt;

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const SIZE: (u32, u32) = (960, 540);
/// The box the water breaks on: centre and half size (m).
const BOX: (Vec3, Vec3) = (Vec3::new(1.3, 0.15, 0.4), Vec3::new(0.1, 0.15, 0.25));

/// The app's own scene: a ground and a box, lit by one sun.
struct Scene {
    fill: wgpu::RenderPipeline,
    overlay: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    count: u32,
    camera: wgpu::Buffer,
    group: wgpu::BindGroup,
}

const SHADER: &str = r"
@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;
struct Out { @builtin(position) clip: vec4<f32>, @location(0) color: vec3<f32> }
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>, @location(2) c: vec3<f32>) -> Out {
    let sun = normalize(vec3<f32>(0.45, 0.85, 0.55));
    return Out(view_proj * vec4<f32>(p, 1.0), c * (0.35 + 0.65 * max(dot(n, sun), 0.0)));
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.color, 1.0); }
";

/// Position, normal and colour of each vertex of an axis-aligned box.
fn cuboid(center: Vec3, half: Vec3, color: Vec3, out: &mut Vec<[f32; 9]>) {
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let (u, v) = (Vec3::AXES[(axis + 1) % 3], Vec3::AXES[(axis + 2) % 3]);
            let corner = |a: f32, b: f32| center + half * (n + u * a + v * b);
            let quad = [
                corner(-1., -1.),
                corner(1., -1.),
                corner(1., 1.),
                corner(-1., 1.),
            ];
            let order = if sign > 0.0 {
                [0, 1, 2, 0, 2, 3]
            } else {
                [0, 2, 1, 0, 3, 2]
            };
            for i in order {
                let p = quad[i];
                out.push([p.x, p.y, p.z, n.x, n.y, n.z, color.x, color.y, color.z]);
            }
        }
    }
}

impl Scene {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let mut v = Vec::new();
        // sand-coloured ground, a terracotta box
        let ground = (Vec3::new(1.0, -0.05, 0.4), Vec3::new(6.0, 0.05, 6.0));
        cuboid(ground.0, ground.1, Vec3::new(0.62, 0.55, 0.42), &mut v);
        cuboid(BOX.0, BOX.1, Vec3::new(0.7, 0.32, 0.22), &mut v);
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("embed scene"),
            contents: bytemuck::cast_slice(&v),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("embed camera"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("embed scene"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("embed camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("embed scene"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let pipeline = |write: bool, compare| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("embed scene"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: 36,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3],
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // the scene once with depth, then again under the water's pass,
        // whose depth is read-only
        let fill = pipeline(true, wgpu::CompareFunction::Less);
        let overlay = pipeline(false, wgpu::CompareFunction::LessEqual);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("embed camera"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera.as_entire_binding(),
            }],
        });
        Self {
            fill,
            overlay,
            vertices,
            count: v.len() as u32,
            camera,
            group,
        }
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.count, 0..1);
    }
}

/// The fluid, the water and the textures a frame draws through.
struct App {
    device: wgpu::Device,
    queue: wgpu::Queue,
    scene: Scene,
    fluid: Fluid,
    water: WaterRenderer,
    backdrop: wgpu::TextureView,
    depth: wgpu::TextureView,
    size: (u32, u32),
}

fn texture(device: &wgpu::Device, size: (u32, u32), format: wgpu::TextureFormat) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("embed target"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

impl App {
    fn new(
        adapter: &wgpu::Adapter,
        format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> anyhow::Result<Self> {
        // the app's own device, with what the fluid says it needs
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("embed"),
                required_features: onde_sph::required_features()
                    | onde_sph::optional_features(adapter),
                required_limits: onde_sph::required_limits(adapter),
                ..Default::default()
            }))?;
        // a dam break in a 2 × 1.2 × 0.8 m tank, around the box
        let params = FluidParams {
            particle_spacing: 0.04,
            container: Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.2, 0.8)),
            ..FluidParams::default()
        };
        let obstacle = Collider::fixed(
            ColliderShape::Box {
                half_extents: BOX.1,
            },
            BOX.0,
            glam::Quat::IDENTITY,
        );
        let mut particles = fill_box(
            Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.7, 0.8)),
            params.particle_spacing,
        );
        remove_inside(&mut particles, &[obstacle], params.particle_spacing);
        let mut fluid = Fluid::new(&device, &queue, params, &particles)?;
        fluid.set_colliders(&[obstacle])?;
        fluid.set_foam(Some(Default::default()))?;
        let water = WaterRenderer::new(
            &device,
            &queue,
            &WaterConfig::new(format, DEPTH).scaled_for(&device),
        );
        Ok(Self {
            scene: Scene::new(&device, format),
            backdrop: texture(&device, size, format).create_view(&Default::default()),
            depth: texture(&device, size, DEPTH).create_view(&Default::default()),
            device,
            queue,
            fluid,
            water,
            size,
        })
    }

    /// New targets for a window of `size`.
    fn resize(&mut self, size: (u32, u32), format: wgpu::TextureFormat) {
        self.size = size;
        self.backdrop = texture(&self.device, size, format).create_view(&Default::default());
        self.depth = texture(&self.device, size, DEPTH).create_view(&Default::default());
    }

    /// One frame into `target`: the scene, 1/60 s of fluid, the water.
    fn frame(&mut self, target: &wgpu::TextureView) {
        let (w, h) = self.size;
        let view = Mat4::look_at_rh(Vec3::new(2.5, 1.1, 2.1), Vec3::new(1.0, 0.15, 0.4), Vec3::Y);
        let proj = Mat4::perspective_rh(0.9, w as f32 / h as f32, 0.05, 50.0);
        self.queue
            .write_buffer(&self.scene.camera, 0, bytemuck::bytes_of(&(proj * view)));
        let mut encoder = self.device.create_command_encoder(&Default::default());
        // the fluid: at most 64 sub-steps per submission, one frame here
        self.fluid.step(&mut encoder, 1.0 / 60.0);
        let color = |view, load| wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        };
        // a neutral grey sky: only the water is blue
        let sky = wgpu::LoadOp::Clear(wgpu::Color {
            r: 0.6,
            g: 0.6,
            b: 0.6,
            a: 1.0,
        });
        {
            // the opaque scene, into the copy the water refracts
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("embed scene"),
                color_attachments: &[Some(color(&self.backdrop, sky))],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            self.scene.draw(&mut pass, &self.scene.fill);
        }
        let style = WaterStyle::water(
            self.fluid.params().particle_spacing,
            self.fluid.params().rest_density,
        );
        let particles = Particles {
            positions: self.fluid.positions_buffer(),
            velocities: self.fluid.velocities_buffer(),
            count: self.fluid.len() as u32,
        };
        let scene = SceneTextures {
            color: &self.backdrop,
            depth: &self.depth,
        };
        let (device, queue) = (&self.device, &self.queue);
        self.water.prepare(
            device,
            queue,
            &mut encoder,
            &WaterView::new(view, proj),
            self.size,
            style,
            particles,
            scene,
        );
        {
            // the frame: the scene again, then the water over it
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("embed frame"),
                color_attachments: &[Some(color(target, sky))],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: None,
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            self.scene.draw(&mut pass, &self.scene.overlay);
            let foam = self
                .fluid
                .foam_buffers()
                .map(|(positions, velocities, count)| Particles {
                    positions,
                    velocities,
                    count,
                });
            self.water.draw(&mut pass, foam);
        }
        self.queue.submit([encoder.finish()]);
        // after each submission: the time step of the next frame comes from these
        self.fluid.fetch_timings();
        self.water.fetch_timing();
    }
}

struct Args {
    frames: Option<u32>,
    screenshot: Option<std::path::PathBuf>,
}

fn args() -> anyhow::Result<Args> {
    let mut out = Args {
        frames: None,
        screenshot: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--frames" => {
                out.frames = Some(
                    it.next()
                        .context("--frames N")?
                        .parse()
                        .context("--frames: a whole number")?,
                )
            }
            "--screenshot" => {
                out.screenshot = Some(it.next().context("--screenshot out.png")?.into())
            }
            other => bail!("unknown argument {other}: use --frames N, --screenshot out.png"),
        }
    }
    Ok(out)
}

fn instance(mut desc: wgpu::InstanceDescriptor) -> wgpu::Instance {
    desc.backends = wgpu::Backends::from_env().unwrap_or(desc.backends);
    wgpu::Instance::new(desc)
}

/// `--screenshot`: `frames` frames offscreen, the last one saved, no window.
fn screenshot(path: &std::path::Path, frames: u32) -> anyhow::Result<()> {
    let instance = instance(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default())).context(
        "no adapter: install mesa-vulkan-drivers (Vulkan lavapipe) on a machine without a GPU",
    )?;
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let mut app = App::new(&adapter, format, SIZE)?;
    let target = texture(&app.device, SIZE, format);
    let view = target.create_view(&Default::default());
    for _ in 0..frames.max(1) {
        app.frame(&view);
        app.device.poll(wgpu::PollType::wait_indefinitely())?;
    }
    let pixels = onde_gpu::read_texture(&app.device, &app.queue, &target, 4)?;
    image::save_buffer(path, &pixels, SIZE.0, SIZE.1, image::ColorType::Rgba8)?;
    println!(
        "wrote {} ({} particles, t = {:.3} s)",
        path.display(),
        app.fluid.len(),
        app.fluid.time()
    );
    Ok(())
}

/// A window drawn until it is closed or `frames` have been shown.
struct Windowed {
    frames: Option<u32>,
    shown: u32,
    state: Option<(
        Arc<winit::window::Window>,
        wgpu::Surface<'static>,
        wgpu::SurfaceConfiguration,
        App,
    )>,
    error: Option<anyhow::Error>,
}

impl Windowed {
    fn open(&mut self, event_loop: &winit::event_loop::ActiveEventLoop) -> anyhow::Result<()> {
        let attributes = winit::window::Window::default_attributes()
            .with_title("Onde embedded")
            .with_inner_size(winit::dpi::PhysicalSize::new(SIZE.0, SIZE.1));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let display = event_loop.owned_display_handle();
        let instance = instance(wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
            display,
        )));
        let surface = instance.create_surface(window.clone())?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))?;
        let size = window.inner_size();
        let size = (size.width.max(1), size.height.max(1));
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .unwrap_or(caps.formats[0]);
        let app = App::new(&adapter, format, size)?;
        let mut config = surface
            .get_default_config(&adapter, size.0, size.1)
            .context("surface unsupported")?;
        config.format = format;
        surface.configure(&app.device, &config);
        self.state = Some((window, surface, config, app));
        Ok(())
    }
}

impl winit::application::ApplicationHandler for Windowed {
    fn resumed(&mut self, event_loop: &winit::event_loop::ActiveEventLoop) {
        if self.state.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.error = Some(e);
            event_loop.exit();
        }
    }

    fn window_event(
        &mut self,
        event_loop: &winit::event_loop::ActiveEventLoop,
        _: winit::window::WindowId,
        event: winit::event::WindowEvent,
    ) {
        use winit::event::WindowEvent;
        let Some((window, surface, config, app)) = &mut self.state else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                (config.width, config.height) = (size.width, size.height);
                surface.configure(&app.device, config);
                app.resize((size.width, size.height), config.format);
            }
            WindowEvent::RedrawRequested => {
                let frame = match surface.get_current_texture() {
                    wgpu::CurrentSurfaceTexture::Success(t)
                    | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                    _ => {
                        surface.configure(&app.device, config);
                        window.request_redraw();
                        return;
                    }
                };
                app.frame(&frame.texture.create_view(&Default::default()));
                window.pre_present_notify();
                app.queue.present(frame);
                self.shown += 1;
                if self.frames.is_some_and(|n| self.shown >= n) {
                    event_loop.exit();
                }
                window.request_redraw();
            }
            _ => {}
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args = args()?;
    if let Some(path) = &args.screenshot {
        return screenshot(path, args.frames.unwrap_or(60));
    }
    let event_loop =
        winit::event_loop::EventLoop::new().context("cannot open a window (no display?)")?;
    let mut windowed = Windowed {
        frames: args.frames,
        shown: 0,
        state: None,
        error: None,
    };
    event_loop.run_app(&mut windowed)?;
    windowed.error.map_or(Ok(()), Err)
}
