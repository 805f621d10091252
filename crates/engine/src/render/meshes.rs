//! The unit meshes on the GPU: box, sphere and plane in one vertex and one
//! index buffer, each entity drawn from its range.

use wgpu::util::DeviceExt;

use super::geometry::{self, MeshData, Vertex};
use crate::level::MeshKind;

pub(super) struct MeshRange {
    pub indices: std::ops::Range<u32>,
    pub base_vertex: i32,
}

pub(super) struct UnitMeshes {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    /// box, sphere, plane
    ranges: [MeshRange; 3],
}

impl UnitMeshes {
    pub fn new(device: &wgpu::Device) -> Self {
        let meshes = [
            geometry::unit_box(),
            geometry::unit_sphere(24, 48),
            geometry::unit_plane(),
        ];
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let ranges = meshes.map(
            |MeshData {
                 vertices: v,
                 indices: i,
             }| {
                let start = indices.len() as u32;
                let range = MeshRange {
                    indices: start..start + i.len() as u32,
                    base_vertex: vertices.len() as i32,
                };
                vertices.extend_from_slice(&v);
                indices.extend_from_slice(&i);
                range
            },
        );
        Self {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("render::mesh vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("render::mesh indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            ranges,
        }
    }

    pub fn range(&self, kind: &MeshKind) -> &MeshRange {
        match kind {
            MeshKind::Box { .. } => &self.ranges[0],
            MeshKind::Sphere { .. } => &self.ranges[1],
            MeshKind::Plane { .. } => &self.ranges[2],
        }
    }
}
