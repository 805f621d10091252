//! Rendering without a window: into a texture, read back as an image.

use std::path::Path;

use anyhow::Context as _;

use crate::game::Game;
use crate::hook::FluidHook;
use crate::level::load_level;
use crate::render::Renderer;
use crate::render::builders::render_texture;
use onde_sph::output::OutputPath;

/// Colour format of offscreen targets (sRGB: PNG bytes as they are).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A colour texture to render into and read back.
pub struct Offscreen {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub size: (u32, u32),
    readback: wgpu::Buffer,
    padded_row: u32,
}

impl Offscreen {
    /// Any size works (rows are padded to 256 bytes for the copy); widths
    /// that are multiples of 64 need no padding.
    pub fn new(device: &wgpu::Device, size: (u32, u32)) -> Self {
        let size = (size.0.max(1), size.1.max(1));
        let texture = render_texture(
            device,
            "offscreen::colour",
            size,
            OFFSCREEN_FORMAT,
            1,
            wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("offscreen::colour view"),
            ..Default::default()
        });
        let padded_row = (size.0 * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen::readback"),
            size: padded_row as u64 * size.1 as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self {
            texture,
            view,
            size,
            readback,
            padded_row,
        }
    }

    /// Records the copy of the texture into the read-back buffer.
    pub fn copy_out(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size.1),
                },
            },
            wgpu::Extent3d {
                width: self.size.0,
                height: self.size.1,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy recorded by [`Offscreen::copy_out`] (submitted)
    /// and returns the pixels, sRGB-encoded RGBA.
    pub fn read(&self, device: &wgpu::Device) -> anyhow::Result<image::RgbaImage> {
        let (w, h) = self.size;
        let pixels = onde_gpu::read_rows(device, &self.readback, self.padded_row, w * 4)?;
        image::RgbaImage::from_raw(w, h, pixels).context("image size mismatch")
    }
}

/// Renders `frames` frames of `game` at 1/60 s each into a `size` texture
/// and returns the last one.
pub fn render_game(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &mut Renderer,
    game: &mut Game,
    frames: u32,
    size: (u32, u32),
) -> anyhow::Result<image::RgbaImage> {
    let target = Offscreen::new(device, size);
    let dt = 1.0 / 60.0;
    for frame in 0..frames.max(1) {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen::frame"),
        });
        game.update(device, queue, &mut encoder, renderer, target.size, dt);
        game.render(renderer, &mut encoder, &target.view, target.size);
        if frame + 1 == frames.max(1) {
            target.copy_out(&mut encoder);
        }
        queue.submit([encoder.finish()]);
        renderer.fetch_timing();
        game.end_frame();
        // one frame in flight, as a window's presentation keeps it: the
        // fluid's read-backs (its time step, the bodies' forces) then come
        // a frame late, not however many frames the CPU ran ahead
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .context("waiting for a frame")?;
    }
    target.read(device)
}

/// Checks, before any work, that `out` can take a PNG: named `.png` (or
/// `-`, standard output) in a folder that exists (made if missing), not a
/// folder itself.
pub fn png_output(out: &Path) -> anyhow::Result<OutputPath> {
    let is_png = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png && out.as_os_str() != "-" {
        anyhow::bail!(
            "{}: screenshots are written as PNG only; name the file .png",
            out.display()
        );
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    Ok(OutputPath::check(out)?)
}

/// Encodes `image` as PNG into `out`, safely ([`onde_sph::output`]).
pub fn save_png(image: &image::RgbaImage, out: &OutputPath) -> anyhow::Result<()> {
    let mut file = out.create()?;
    image
        .write_with_encoder(image::codecs::png::PngEncoder::new(&mut file))
        .with_context(|| format!("encoding {}", out.given.display()))?;
    file.commit()?;
    Ok(())
}

/// Checks that a `size` target fits the device's textures.
pub fn check_size(device: &wgpu::Device, size: (u32, u32)) -> anyhow::Result<()> {
    let max = device.limits().max_texture_dimension_2d;
    for (name, v) in [("--width", size.0), ("--height", size.1)] {
        if v == 0 || v > max {
            anyhow::bail!(
                "{name} {v}: this adapter draws images of 1 to {max} pixels a side (max_texture_dimension_2d)"
            );
        }
    }
    Ok(())
}

/// `onde --level L --frames N --screenshot out.png`: opens a headless
/// device, runs the level `frames` frames with `hook` and writes the last
/// frame as a PNG.
pub fn render_to_png(
    level_path: &Path,
    frames: u32,
    out: &Path,
    size: (u32, u32),
    hook: Box<dyn FluidHook>,
) -> anyhow::Result<()> {
    let output = png_output(out)?;
    let (gpu, mut renderer, mut game) = offscreen_game(level_path, hook, size)?;
    let image = render_game(
        &gpu.device,
        &gpu.queue,
        &mut renderer,
        &mut game,
        frames,
        size,
    )?;
    save_png(&image, &output)
}

/// `--screenshot out.png --sequence-every K`: like [`render_to_png`], but
/// writes every K-th frame as `out_000020.png`, `out_000040.png`, ...
pub fn render_sequence(
    level_path: &Path,
    frames: u32,
    every: u32,
    out: &Path,
    size: (u32, u32),
    hook: Box<dyn FluidHook>,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    anyhow::ensure!(every >= 1, "--sequence-every must be at least 1");
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("frame");
    let name = |k: u32| out.with_file_name(format!("{stem}_{:06}.png", k * every));
    png_output(out)?;
    let outputs = (1..=frames / every)
        .map(|k| png_output(&name(k)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (gpu, mut renderer, mut game) = offscreen_game(level_path, hook, size)?;
    let mut written = Vec::new();
    for output in outputs {
        anyhow::ensure!(!onde_sph::output::interrupted(), "interrupted");
        let image = render_game(
            &gpu.device,
            &gpu.queue,
            &mut renderer,
            &mut game,
            every,
            size,
        )?;
        save_png(&image, &output)?;
        written.push(output.given);
    }
    Ok(written)
}

/// A headless device, a renderer for offscreen targets and the level's
/// game with `hook` loaded into it.
fn offscreen_game(
    level_path: &Path,
    hook: Box<dyn FluidHook>,
    size: (u32, u32),
) -> anyhow::Result<(onde_sph::device::Gpu, Renderer, Game)> {
    let level = load_level(level_path)?;
    let gpu = onde_sph::device::headless()?;
    log::info!("offscreen on {}", gpu.describe());
    check_size(&gpu.device, size)?;
    gpu.device.on_uncaptured_error(std::sync::Arc::new(|e| {
        log::error!("wgpu: {e}");
    }));
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT);
    let mut game = Game::new(level, level_path.to_path_buf(), hook);
    game.attach(&gpu.device, &gpu.queue, &mut renderer);
    if let Some(e) = &game.hook_error {
        anyhow::bail!("fluid: {e}");
    }
    Ok((gpu, renderer, game))
}
