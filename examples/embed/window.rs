//! The windowed run: winit 0.30's application handler around [`App`].

use std::sync::Arc;

use anyhow::Context;

use super::{App, SIZE, instance};

/// A window drawn until it is closed or `frames` have been shown.
pub struct Windowed {
    pub frames: Option<u32>,
    pub shown: u32,
    pub state: Option<(
        Arc<winit::window::Window>,
        wgpu::Surface<'static>,
        wgpu::SurfaceConfiguration,
        App,
    )>,
    pub error: Option<anyhow::Error>,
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
