//! One frame of the water: the prepasses into its own textures, then the
//! composite and the foam in the caller's pass.

use glam::Mat4;

use crate::targets::Targets;
use crate::{
    AIR_OVER_WATER, FILTER_PASSES, FILTER_RADII, FILTER_RANGE_RADII, FILTERED, FluidView,
    PREPASSES, Particles, SceneTextures, WaterRenderer, WaterStyle, WaterView,
};

fn uniform(
    view: &WaterView,
    surface: (u32, u32),
    target: (u32, u32),
    style: WaterStyle,
    renderer: &WaterRenderer,
) -> FluidView {
    let (w, h) = (surface.0 as f32, surface.1 as f32);
    let (tw, th) = (target.0.max(1) as f32, target.1.max(1) as f32);
    let a = renderer.absorption;
    let cols = |m: Mat4| m.to_cols_array_2d();
    FluidView {
        view: cols(view.view),
        proj: cols(view.proj),
        inv_proj: cols(view.proj.inverse()),
        viewport: [w, h, 1.0 / w, 1.0 / h],
        target_size: [tw, th, 1.0 / tw, 1.0 / th],
        absorption: [a.x, a.y, a.z, AIR_OVER_WATER],
        radius: style.radius,
        mode: style.mode,
        rest_density: style.rest_density,
        filter_radius: FILTER_RADII * style.radius,
        filter_range: FILTER_RANGE_RADII * style.radius,
        particle_volume: style.particle_volume,
        debug: renderer.debug as u32,
        _pad: 0.0,
        sun_dir: view
            .sun_dir
            .normalize_or(glam::Vec3::Y)
            .extend(0.0)
            .to_array(),
        sun_color: view.sun_color.extend(view.ambient).to_array(),
    }
}

fn color<'a>(
    view: &'a wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> Option<wgpu::RenderPassColorAttachment<'a>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    })
}

impl WaterRenderer {
    /// Records this frame's splats, filter and normals into `encoder`,
    /// after the caller's opaque scene, clipped by its depth in `scene`.
    /// `target_size` is the frame's (px); the surface is drawn at
    /// [`WaterRenderer::scale`] of it. Call once a frame, before
    /// [`WaterRenderer::draw`]; it blocks on nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        view: &WaterView,
        target_size: (u32, u32),
        style: WaterStyle,
        particles: Particles,
        scene: SceneTextures,
    ) {
        let scale = self.scale.clamp(0.25, 1.0);
        let size = (
            ((target_size.0 as f32 * scale).round() as u32).max(1),
            ((target_size.1 as f32 * scale).round() as u32).max(1),
        );
        let layouts = &self.pipelines.layouts;
        if self.targets.as_ref().is_none_or(|t| t.size != size) {
            self.targets = Some(Targets::new(device, layouts, size));
        }
        let value = uniform(view, size, target_size, style, self);
        self.view.write(queue, &value);
        let Some(t) = &mut self.targets else { return };
        t.bind_scene(
            device,
            layouts,
            scene.color,
            scene.depth,
            self.depth_stand_in.as_ref(),
        );
        let Some(groups) = &t.scene else { return };
        let p = &self.pipelines;
        let timer = self.timer.as_mut().filter(|t| t.can_time());
        let writes = |i| timer.as_ref().map(|t| t.render_writes(i));
        let clear = wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT);
        if let Some((count, at)) = particles.live {
            self.splats.copy_count(encoder, count, at);
        }
        let splats = [
            (&p.splat_depth, &t.surface[0], Some(&t.depth)),
            (&p.splat_thickness, &t.thickness, None),
        ];
        for (i, (pipeline, out, depth)) in splats.into_iter().enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(PREPASSES[i]),
                color_attachments: &[color(out, clear)],
                depth_stencil_attachment: depth.map(|view| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }
                }),
                timestamp_writes: writes(i),
                ..Default::default()
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.view.group, &[]);
            pass.set_bind_group(1, &groups.splat, &[]);
            pass.set_vertex_buffer(0, particles.positions.slice(..));
            pass.set_vertex_buffer(1, particles.velocities.slice(..));
            match particles.live {
                Some(_) => self.splats.draw(&mut pass),
                None => pass.draw(0..6, 0..particles.count),
            }
        }
        // filter a -> b -> a ..., then the normals of the last
        let filters = (0..FILTER_PASSES).map(|k| (&p.filter, k % 2, &t.surface[1 - k % 2]));
        let normals = std::iter::once((&p.normals, FILTERED, &t.normals));
        for (i, (pipeline, source, out)) in filters.chain(normals).enumerate() {
            let i = 2 + i;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(PREPASSES[i]),
                color_attachments: &[color(out, wgpu::LoadOp::Load)],
                timestamp_writes: writes(i),
                ..Default::default()
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.view.group, &[]);
            pass.set_bind_group(1, &t.source_groups[source], &[]);
            pass.draw(0..3, 0..1);
        }
        if let Some(t) = timer {
            t.finish(encoder);
        }
    }

    /// Draws the water over the scene, full screen, into `pass`: a pass over
    /// the frame (colour of [`crate::WaterConfig::color_format`]) with the
    /// scene's depth attached read-only; then the diffuse particles `foam`
    /// (positions, velocities, slots: Onde's `Fluid::foam_buffers`) over it.
    /// Draws nothing before the first [`WaterRenderer::prepare`].
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, foam: Option<Particles>) {
        let Some(groups) = self.targets.as_ref().and_then(|t| t.scene.as_ref()) else {
            return;
        };
        pass.set_pipeline(&self.pipelines.composite);
        pass.set_bind_group(0, &self.view.group, &[]);
        pass.set_bind_group(1, &groups.composite, &[]);
        pass.draw(0..3, 0..1);
        if let Some(f) = foam {
            pass.set_pipeline(&self.pipelines.foam);
            pass.set_vertex_buffer(0, f.positions.slice(..));
            pass.set_vertex_buffer(1, f.velocities.slice(..));
            pass.draw(0..6, 0..f.count);
        }
    }

    /// The last frame's view-space normals, row by row (w = 1 where there
    /// is fluid), read back with a stall: for tests and tools.
    pub fn read_normals(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<[f32; 4]>, onde_gpu::ReadBackError> {
        let t = self
            .targets
            .as_ref()
            .ok_or_else(|| onde_gpu::ReadBackError("no surface drawn yet".into()))?;
        let bytes = onde_gpu::read_texture(device, queue, &t.normals_texture, 8)?;
        Ok(bytes
            .chunks_exact(8)
            .map(|c| {
                std::array::from_fn(|i| f16_to_f32(u16::from_le_bytes([c[2 * i], c[2 * i + 1]])))
            })
            .collect())
    }
}

/// An IEEE half float's value.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let mantissa = (h & 0x3ff) as f32 / 1024.0;
    sign * match exp {
        0 => mantissa * 2f32.powi(-14),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        _ => (1.0 + mantissa) * 2f32.powi(exp - 15),
    }
}
