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

use anyhow::{Context, bail};
use glam::{Mat4, Vec3};
use onde_sph::setup::{fill_box, remove_inside};
use onde_sph::{Aabb, Collider, ColliderShape, Fluid, FluidParams, Sim};
use onde_water::{Particles, SceneTextures, WaterConfig, WaterRenderer, WaterStyle, WaterView};

mod scene;
mod window;

use scene::Scene;
use window::Windowed;

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const SIZE: (u32, u32) = (960, 540);
/// The box the water breaks on: centre and half size (m).
const BOX: (Vec3, Vec3) = (Vec3::new(1.3, 0.15, 0.4), Vec3::new(0.1, 0.15, 0.25));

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
        // the GPU's compute passes, or the CPU backend on a software
        // rasterizer: the same API and buffers either way
        let mut fluid = Fluid::with_sim(&device, &queue, params, &particles, Sim::Auto)?;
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
            count: self.fluid.capacity() as u32,
            live: Some(self.fluid.count_buffer()),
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
                    live: None,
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
