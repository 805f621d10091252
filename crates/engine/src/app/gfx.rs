//! The window's graphics: the surface, adapter and device, the renderer
//! and egui, and the reduced-resolution target software adapters draw the
//! scene into.

use std::sync::Arc;

use anyhow::Context as _;
use winit::dpi::PhysicalSize;
use winit::event_loop::{ActiveEventLoop, OwnedDisplayHandle};
use winit::window::Window;

use crate::render::Renderer;
use crate::render::builders::render_target;
use crate::ui::Ui;

/// The window and everything drawn into it.
pub(super) struct Gfx {
    pub window: Arc<Window>,
    pub instance: wgpu::Instance,
    pub surface: wgpu::Surface<'static>,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub config: wgpu::SurfaceConfiguration,
    /// sRGB view of the surface textures (the scene).
    pub view_format: wgpu::TextureFormat,
    /// Non-sRGB view of the same textures (egui blends in gamma space).
    pub ui_format: wgpu::TextureFormat,
    pub renderer: Renderer,
    pub ui: Ui,
    /// The 3D scene is drawn at this fraction of the window's resolution
    /// and scaled up (egui stays sharp): 0.5 on software adapters, where
    /// every pixel is shaded on the CPU; 1 on GPUs. `ONDE_RENDER_SCALE`
    /// overrides it (0.25 ..= 1).
    pub render_scale: f32,
    pub scaled: Option<((u32, u32), wgpu::TextureView)>,
    pub blitter: wgpu::util::TextureBlitter,
    /// A window size past the adapter's largest texture was clamped (and
    /// said so, once).
    clamp_warned: bool,
}

impl Gfx {
    pub fn new(
        event_loop: &ActiveEventLoop,
        display: OwnedDisplayHandle,
        size: (u32, u32),
        vsync: bool,
    ) -> anyhow::Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("Onde")
            .with_inner_size(PhysicalSize::new(size.0.max(1), size.1.max(1)));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .context("creating the window")?,
        );
        let backends = onde_sph::device::backends_from_env()?;
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(display));
        desc.backends = backends;
        desc.flags = onde_sph::device::instance_flags(desc.flags);
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .context("creating the window surface")?;
        let adapter = match onde_sph::device::best_adapter(&instance, backends)
            .filter(|a| a.is_surface_supported(&surface))
        {
            Some(a) => a,
            None => pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            }))
            .context("no graphics adapter can present to this window")?,
        };
        let info = adapter.get_info();
        log::info!("adapter: {} on {:?}", info.name, info.backend);
        let (device, queue) = onde_sph::device::open_device(&adapter)?;
        // a broken frame repeats its error every frame: say the first few,
        // then one line per thousand, not megabytes of log
        let errors = std::sync::atomic::AtomicU64::new(0);
        device.on_uncaptured_error(Arc::new(move |e| {
            let n = errors.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if n < 5 || n.is_multiple_of(1000) {
                log::error!("wgpu ({} so far): {e}", n + 1);
            }
        }));

        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the surface supports no format")?;
        let view_format = format.add_srgb_suffix();
        let ui_format = format.remove_srgb_suffix();
        let inner = window.inner_size();
        let max = device.limits().max_texture_dimension_2d;
        if inner.width > max || inner.height > max {
            anyhow::bail!(
                "the window is {}x{}, larger than this adapter's largest image ({max} pixels a side); give --width and --height of at most {max}",
                inner.width,
                inner.height
            );
        }
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: inner.width,
            height: inner.height,
            present_mode: if vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: [view_format, ui_format]
                .into_iter()
                .filter(|f| *f != format)
                .collect(),
        };
        // a software adapter (lavapipe, llvmpipe) pays for every sample on
        // the CPU: draw without MSAA there to stay interactive
        let software = adapter.get_info().device_type == wgpu::DeviceType::Cpu;
        let render_scale = std::env::var("ONDE_RENDER_SCALE")
            .ok()
            .and_then(|v| v.parse::<f32>().ok())
            .filter(|v| v.is_finite())
            .map(|v| v.clamp(0.25, 1.0))
            .unwrap_or(if software { 0.5 } else { 1.0 });
        let blitter = wgpu::util::TextureBlitter::new(&device, view_format);
        let renderer = if software {
            Renderer::with_sample_count(&device, &queue, view_format, 1)
        } else {
            Renderer::new(&device, &queue, view_format)
        };
        let ui = Ui::new(&window, &device, ui_format);
        let mut gfx = Self {
            window,
            instance,
            surface,
            adapter,
            device,
            queue,
            config,
            view_format,
            ui_format,
            renderer,
            ui,
            render_scale,
            scaled: None,
            blitter,
            clamp_warned: false,
        };
        gfx.configure();
        Ok(gfx)
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// The reduced-resolution target for a window of `w` x `h`.
    pub fn scaled_target(&mut self, w: u32, h: u32) -> ((u32, u32), wgpu::TextureView) {
        let size = (
            ((w as f32 * self.render_scale) as u32).max(1),
            ((h as f32 * self.render_scale) as u32).max(1),
        );
        if self.scaled.as_ref().is_none_or(|(s, _)| *s != size) {
            let view = render_target(
                &self.device,
                "app::scaled scene",
                size,
                self.view_format,
                1,
                true,
            );
            self.scaled = Some((size, view));
        }
        self.scaled.clone().expect("just made")
    }

    pub fn minimised(&self) -> bool {
        self.config.width == 0 || self.config.height == 0
    }

    /// Follows the window's size, clamped to the adapter's largest image:
    /// a larger window is asked back to that size, with one warning.
    pub fn resize(&mut self, size: PhysicalSize<u32>) {
        let max = self.device.limits().max_texture_dimension_2d;
        let clamped = PhysicalSize::new(size.width.min(max), size.height.min(max));
        if clamped != size {
            if !self.clamp_warned {
                log::warn!(
                    "the window asked for {}x{}; this adapter draws at most {max} pixels a side, so it stays at {}x{}",
                    size.width,
                    size.height,
                    clamped.width,
                    clamped.height
                );
                self.clamp_warned = true;
            }
            let _ = self.window.request_inner_size(clamped);
        }
        self.config.width = clamped.width;
        self.config.height = clamped.height;
        self.configure();
    }

    /// Configures the surface unless the window has no area.
    pub fn configure(&mut self) {
        if !self.minimised() {
            self.surface.configure(&self.device, &self.config);
        }
    }

    /// After `Lost`: a new surface for the same window.
    pub fn recreate_surface(&mut self) {
        match self.instance.create_surface(self.window.clone()) {
            Ok(surface) => {
                self.surface = surface;
                if !self.adapter.is_surface_supported(&self.surface) {
                    log::error!("the recreated surface is not supported by the adapter");
                }
                self.configure();
            }
            Err(e) => log::error!("recreating the surface: {e}"),
        }
    }
}
