//! The uniforms and vertices the render shaders share with Rust, and how
//! each is filled from the camera, the light and an entity. Their WGSL
//! twins are in `shaders/render/common.wgsl` and `object.wgsl`;
//! `tests/shaders.rs` checks the layouts.

use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};

use crate::camera::Camera;
use crate::level::MeshKind;
use crate::scene::Entity;

/// Group 0 of every render shader (`struct Camera` in `shaders/render/common.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct CameraUniform {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    /// xyz: eye (m), w: time (s).
    pub position: [f32; 4],
    /// width, height, 1/width, 1/height (px).
    pub viewport: [f32; 4],
    /// xyz: unit vector towards the sun, w: fog density (1/m).
    pub sun_dir: [f32; 4],
    /// rgb: sun radiance, w: ambient strength.
    pub sun_color: [f32; 4],
}

/// Group 1 of `render::mesh` and `render::outline`, one per entity
/// (`struct Object` in `shaders/render/object.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ObjectUniform {
    pub model: [[f32; 4]; 4],
    pub normal: [[f32; 4]; 4],
    /// rgb: linear albedo, a: 1 when highlighted.
    pub color: [f32; 4],
    /// x: specular strength, y: shininess, z: checker cell (m, 0 = none).
    pub params: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    pub position: [f32; 3],
    pub color: [f32; 4],
}

/// The light of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Towards the sun.
    pub sun_dir: Vec3,
    /// Linear radiance.
    pub sun_color: Vec3,
    pub ambient: f32,
    /// Exponential fog density (1/m).
    pub fog: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            sun_dir: Vec3::new(0.45, 0.85, 0.55).normalize(),
            sun_color: Vec3::new(1.0, 0.95, 0.85) * 1.1,
            ambient: 0.32,
            fog: 0.02,
        }
    }
}

impl CameraUniform {
    /// The camera uniform for a frame of `size` pixels at `time` seconds.
    pub fn new(camera: &Camera, size: (u32, u32), lighting: &Lighting, time: f32) -> Self {
        let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
        let view = camera.view();
        let proj = camera.projection(w / h);
        let view_proj = proj * view;
        let l = lighting;
        Self {
            view: view.to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            position: camera.position.extend(time).to_array(),
            viewport: [w, h, 1.0 / w, 1.0 / h],
            sun_dir: l.sun_dir.normalize().extend(l.fog).to_array(),
            sun_color: l.sun_color.extend(l.ambient).to_array(),
        }
    }
}

impl ObjectUniform {
    /// The uniform of entity `e`; `highlighted` brightens it.
    pub fn new(e: &Entity, highlighted: bool) -> Self {
        let model = e.model_matrix();
        let normal = model.inverse().transpose();
        let (spec, shininess, checker) = match e.mesh {
            MeshKind::Plane { .. } => (0.08, 16.0, 0.5),
            MeshKind::Sphere { .. } => (0.5, 64.0, 0.0),
            MeshKind::Box { .. } => (0.25, 32.0, 0.0),
        };
        Self {
            model: model.to_cols_array_2d(),
            normal: normal.to_cols_array_2d(),
            color: e
                .color
                .extend(if highlighted { 1.0 } else { 0.0 })
                .to_array(),
            params: [spec, shininess, checker, 0.0],
        }
    }
}

impl LineVertex {
    /// The 12 edges of the box `a..b` as line-list vertices, appended to `out`.
    pub fn box_edges(out: &mut Vec<LineVertex>, a: Vec3, b: Vec3, color: Vec4) {
        let corner = |i: u32| {
            Vec3::new(
                if i & 1 != 0 { b.x } else { a.x },
                if i & 2 != 0 { b.y } else { a.y },
                if i & 4 != 0 { b.z } else { a.z },
            )
        };
        for i in 0..8u32 {
            for bit in [1u32, 2, 4] {
                if i & bit == 0 {
                    for p in [corner(i), corner(i | bit)] {
                        out.push(LineVertex {
                            position: p.to_array(),
                            color: color.to_array(),
                        });
                    }
                }
            }
        }
    }
}
