//! The unit meshes every entity is drawn from: a box (±1), a sphere
//! (radius 1) and a plane (±1 in XZ, normal +Y). Triangles wind
//! counter-clockwise seen from outside.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// One mesh vertex. `expand` is where the outline pushes the vertex: the
/// corner direction of a box, the normal of a sphere.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub expand: [f32; 3],
}

impl Vertex {
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 3] =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];

    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct MeshData {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Flips any triangle that faces inwards (towards the origin).
    fn orient_outwards(&mut self) {
        for tri in self.indices.chunks_exact_mut(3) {
            let p = |i: u32| Vec3::from(self.vertices[i as usize].position);
            let (a, b, c) = (p(tri[0]), p(tri[1]), p(tri[2]));
            let centroid = (a + b + c) / 3.0;
            if (b - a).cross(c - a).dot(centroid) < 0.0 {
                tri.swap(1, 2);
            }
        }
    }
}

pub fn unit_box() -> MeshData {
    let mut m = MeshData::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let mut u = Vec3::ZERO;
            u[(axis + 1) % 3] = 1.0;
            let v = n.cross(u);
            let base = m.vertices.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let p = n + u * a + v * b;
                m.vertices.push(Vertex {
                    position: p.to_array(),
                    normal: n.to_array(),
                    expand: p.to_array(),
                });
            }
            m.indices
                .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    m.orient_outwards();
    m
}

pub fn unit_sphere(stacks: u32, slices: u32) -> MeshData {
    let mut m = MeshData::default();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            let p = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            m.vertices.push(Vertex {
                position: p.to_array(),
                normal: p.to_array(),
                expand: p.to_array(),
            });
        }
    }
    let row = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * row + j;
            let b = a + row;
            if i != 0 {
                m.indices.extend([a, b, a + 1]);
            }
            if i != stacks - 1 {
                m.indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    m.orient_outwards();
    m
}

pub fn unit_plane() -> MeshData {
    let mut m = MeshData::default();
    for (x, z) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        m.vertices.push(Vertex {
            position: [x, 0.0, z],
            normal: [0.0, 1.0, 0.0],
            expand: [x, 0.0, z],
        });
    }
    // counter-clockwise seen from +Y
    m.indices.extend([0, 2, 1, 0, 3, 2]);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_outward(m: &MeshData) {
        for tri in m.indices.chunks_exact(3) {
            let p = |i: u32| Vec3::from(m.vertices[i as usize].position);
            let (a, b, c) = (p(tri[0]), p(tri[1]), p(tri[2]));
            let n = (b - a).cross(c - a);
            assert!(n.length() > 0.0, "degenerate triangle {tri:?}");
            assert!(n.dot(a + b + c) > 0.0, "inward triangle {tri:?}");
        }
    }

    #[test]
    fn closed_meshes_wind_outwards() {
        check_outward(&unit_box());
        check_outward(&unit_sphere(12, 24));
        let p = unit_plane();
        for tri in p.indices.chunks_exact(3) {
            let v = |i: u32| Vec3::from(p.vertices[i as usize].position);
            let n = (v(tri[1]) - v(tri[0])).cross(v(tri[2]) - v(tri[0]));
            assert!(n.y > 0.0);
        }
    }
}
