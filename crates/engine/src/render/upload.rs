//! What the main pass reads from the CPU each frame: one uniform per
//! entity, the container's wireframe lines.

use onde_gpu::bindings;

use super::{LineVertex, ObjectUniform, Renderer};
use crate::scene::Scene;

impl Renderer {
    /// One [`ObjectUniform`] slot per entity, bound at a dynamic offset.
    pub(super) fn object_resources(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        stride: u64,
        capacity: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer =
            bindings::uniform_buffer(device, "render::object uniforms", stride * capacity as u64);
        let resource = bindings::slot(&buffer, size_of::<ObjectUniform>() as u64);
        let group = bindings::group(device, "render::object bind group", layout, [resource]);
        (buffer, group)
    }

    pub(super) fn line_resources(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::line vertices"),
            size: (capacity * size_of::<LineVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    pub(super) fn upload_objects(&mut self, scene: &Scene) {
        let n = scene.entities.len();
        if n > self.object_capacity {
            self.object_capacity = n.next_power_of_two();
            let (buffer, bind_group) = Self::object_resources(
                &self.device,
                &self.object_layout,
                self.object_stride,
                self.object_capacity,
            );
            self.object_buffer = buffer;
            self.object_bind_group = bind_group;
        }
        let stride = self.object_stride as usize;
        self.object_staging.clear();
        self.object_staging.resize(stride * n, 0);
        for (i, e) in scene.entities.iter().enumerate() {
            let u = ObjectUniform::new(e, scene.highlighted.is_some_and(|h| h.0 == i));
            self.object_staging[i * stride..i * stride + size_of::<ObjectUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&u));
        }
        if n > 0 {
            self.queue
                .write_buffer(&self.object_buffer, 0, &self.object_staging);
        }
    }

    pub(super) fn upload_lines(&mut self, scene: &Scene) -> u32 {
        let mut lines = Vec::new();
        if self.show_container {
            LineVertex::box_edges(
                &mut lines,
                scene.container.min,
                scene.container.max,
                self.container_color,
            );
        }
        if self.show_fluid_blocks {
            for b in &scene.fluid_blocks {
                LineVertex::box_edges(&mut lines, b.min, b.max, self.fluid_block_color);
            }
        }
        if lines.is_empty() {
            return 0;
        }
        if lines.len() > self.line_capacity {
            self.line_capacity = lines.len().next_power_of_two();
            self.line_buffer = Self::line_resources(&self.device, self.line_capacity);
        }
        self.queue
            .write_buffer(&self.line_buffer, 0, bytemuck::cast_slice(&lines));
        lines.len() as u32
    }
}
