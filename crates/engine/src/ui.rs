//! The egui layer: the on-screen overlay, and the one place panels are
//! built ([`build_panels`]); the fluid adds its own through
//! [`FluidHook::ui`].

use winit::window::Window;

use crate::hook::{FluidHook, Mode};

/// Everything the overlay shows, gathered by the app each frame.
#[derive(Clone, Debug, Default)]
pub struct Hud {
    pub fps: f32,
    pub frame_ms: f32,
    pub mode: Mode,
    pub cursor_captured: bool,
    pub level_name: String,
    /// 1-based position among the available levels and how many there are.
    pub level_slot: Option<(usize, usize)>,
    pub entities: usize,
    pub highlighted: Option<String>,
    pub camera_speed: f32,
    pub adapter: String,
    /// The last message (level loaded, level error), and whether it is an error.
    pub message: Option<(String, bool)>,
    pub hook_status: Option<String>,
    pub show_help: bool,
}

pub const HELP: &[(&str, &str)] = &[
    ("Tab", "movement / interaction mode"),
    ("Mouse, arrows", "look (movement mode)"),
    ("W A S D", "move"),
    ("Space / E, Shift / Q", "up, down"),
    ("Ctrl", "faster"),
    ("Wheel, + / -", "move speed"),
    ("Left click", "capture cursor / pick & drag (interaction)"),
    (
        "F (hold)",
        "pour water along the cursor's ray (interaction)",
    ),
    ("Esc", "release the cursor"),
    ("1-9, PgUp / PgDn", "switch level"),
    ("R", "reload the level"),
    ("H", "toggle this help"),
];

/// Builds every panel of a frame: the overlay, then the hook's.
pub fn build_panels(ctx: &egui::Context, hud: &Hud, hook: &mut dyn FluidHook) {
    overlay(ctx, hud);
    hook.ui(ctx);
}

fn overlay(ctx: &egui::Context, hud: &Hud) {
    let frame = egui::Frame::new()
        .fill(egui::Color32::from_black_alpha(150))
        .corner_radius(6.0)
        .inner_margin(8.0);
    egui::Area::new(egui::Id::unique("onde overlay"))
        .anchor(egui::Align2::LEFT_TOP, egui::vec2(8.0, 8.0))
        .interactable(false)
        .show(ctx, |ui| {
            frame.show(ui, |ui| {
                let strong = egui::Color32::from_rgb(235, 240, 255);
                let dim = egui::Color32::from_rgb(180, 190, 210);
                ui.label(
                    egui::RichText::new(format!("{:.0} fps  ({:.1} ms)", hud.fps, hud.frame_ms))
                        .color(strong)
                        .monospace(),
                );
                let slot = hud
                    .level_slot
                    .map(|(i, n)| format!(" [{i}/{n}]"))
                    .unwrap_or_default();
                ui.label(
                    egui::RichText::new(format!("level: {}{slot}", hud.level_name)).color(strong),
                );
                let mode_color = match hud.mode {
                    Mode::Movement => egui::Color32::from_rgb(120, 220, 140),
                    Mode::Interaction => egui::Color32::from_rgb(255, 190, 90),
                };
                let mode_hint = match (hud.mode, hud.cursor_captured) {
                    (Mode::Movement, true) => "Esc frees the cursor",
                    (Mode::Movement, false) => "click to look around",
                    (Mode::Interaction, _) => "click picks, drag moves",
                };
                ui.label(
                    egui::RichText::new(format!("mode: {} — {mode_hint}", hud.mode.label()))
                        .color(mode_color),
                );
                if let Some(h) = &hud.highlighted {
                    ui.label(egui::RichText::new(format!("selected: {h}")).color(strong));
                }
                ui.label(
                    egui::RichText::new(format!(
                        "{} entities · speed {:.1} m/s · {}",
                        hud.entities, hud.camera_speed, hud.adapter
                    ))
                    .color(dim)
                    .small(),
                );
                if let Some(s) = &hud.hook_status {
                    ui.label(egui::RichText::new(s).color(dim).small());
                }
                if let Some((msg, error)) = &hud.message {
                    let color = if *error {
                        egui::Color32::from_rgb(255, 110, 100)
                    } else {
                        egui::Color32::from_rgb(170, 210, 255)
                    };
                    ui.label(egui::RichText::new(msg).color(color));
                }
                if hud.show_help {
                    ui.separator();
                    egui::Grid::new("help").num_columns(2).show(ui, |ui| {
                        for (k, what) in HELP {
                            ui.label(egui::RichText::new(*k).color(strong).small());
                            ui.label(egui::RichText::new(*what).color(dim).small());
                            ui.end_row();
                        }
                    });
                } else {
                    ui.label(egui::RichText::new("H: help").color(dim).small());
                }
            });
        });
}

/// egui's context, its winit input state and its wgpu renderer.
pub struct Ui {
    pub ctx: egui::Context,
    state: egui_winit::State,
    renderer: egui_wgpu::Renderer,
}

impl Ui {
    pub fn new(window: &Window, device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let ctx = egui::Context::default();
        install_fonts(&ctx);
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let renderer =
            egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default());
        Self {
            ctx,
            state,
            renderer,
        }
    }

    /// Feeds a window event to egui; `consumed` when egui used it.
    pub fn on_window_event(
        &mut self,
        window: &Window,
        event: &winit::event::WindowEvent,
    ) -> egui_winit::EventResponse {
        self.state.on_window_event(window, event)
    }

    /// Whether egui is using the pointer (hovering or dragging a panel).
    pub fn wants_pointer(&self) -> bool {
        self.ctx.egui_wants_pointer_input()
    }

    /// Runs `build` for this frame and draws the result over `target`
    /// (a single-sample view of the renderer's colour format).
    #[allow(clippy::too_many_arguments)]
    pub fn paint(
        &mut self,
        window: &Window,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        build: impl FnMut(&egui::Context),
    ) {
        let mut build = build;
        let input = self.state.take_egui_input(window);
        let output = self.ctx.run_pass(input, |ctx| build(ctx));
        self.state
            .handle_platform_output(window, output.platform_output);
        let jobs = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point: output.pixels_per_point,
        };
        let mut textures = output.textures_delta;
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                self.renderer.update_texture(device, queue, id, delta);
            }
        }
        let extra = self
            .renderer
            .update_buffers(device, queue, encoder, &jobs, &screen);
        if !extra.is_empty() {
            queue.submit(extra);
        }
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("ui::egui pass"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.renderer.render(&mut pass, &jobs, &screen);
        }
        for id in std::mem::take(&mut textures.free) {
            self.renderer.free_texture(&id);
        }
    }
}

/// Proportional fonts tried in order (`ONDE_FONT` first): the build has no
/// bundled egui fonts, so the overlay uses the system's.
const SANS_FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/noto/NotoSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\segoeui.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

const MONO_FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf",
    "/usr/share/fonts/TTF/DejaVuSansMono.ttf",
    "/usr/share/fonts/dejavu/DejaVuSansMono.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationMono-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Courier New.ttf",
    "C:\\Windows\\Fonts\\consola.ttf",
];

fn first_font(env: &str, candidates: &[&str]) -> Option<(String, Vec<u8>)> {
    let from_env = std::env::var(env).ok();
    from_env
        .iter()
        .map(String::as_str)
        .chain(candidates.iter().copied())
        .find_map(|p| std::fs::read(p).ok().map(|bytes| (p.to_string(), bytes)))
}

/// Gives egui a proportional and a monospace font from the system.
pub fn install_fonts(ctx: &egui::Context) {
    let sans = first_font("ONDE_FONT", SANS_FONTS);
    let mono = first_font("ONDE_MONO_FONT", MONO_FONTS);
    if sans.is_none() && mono.is_none() {
        log::warn!(
            "no font found (tried ONDE_FONT and {}): on-screen text is hidden; install fonts-dejavu-core or set ONDE_FONT to a .ttf",
            SANS_FONTS[0]
        );
        return;
    }
    let mut fonts = egui::FontDefinitions::default();
    let mut names = Vec::new();
    for (name, font) in [("sans", sans), ("mono", mono)] {
        if let Some((path, bytes)) = font {
            log::debug!("font {name}: {path}");
            fonts.font_data.insert(
                name.to_string(),
                std::sync::Arc::new(egui::FontData::from_owned(bytes)),
            );
            names.push(name.to_string());
        }
    }
    let mut mono_first = names.clone();
    mono_first.sort_by_key(|n| n != "mono");
    fonts.families.insert(egui::FontFamily::Proportional, names);
    fonts
        .families
        .insert(egui::FontFamily::Monospace, mono_first);
    ctx.set_fonts(fonts);
}
