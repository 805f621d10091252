//! The app's own scene, drawn with its own shader: nothing of Onde.

use glam::Vec3;
use wgpu::util::DeviceExt;

use super::{BOX, DEPTH};

/// The app's own scene: a ground and a box, lit by one sun.
pub struct Scene {
    pub fill: wgpu::RenderPipeline,
    pub overlay: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    count: u32,
    pub camera: wgpu::Buffer,
    group: wgpu::BindGroup,
}

const SHADER: &str = r"
@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;
struct Out { @builtin(position) clip: vec4<f32>, @location(0) color: vec3<f32> }
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>, @location(2) c: vec3<f32>) -> Out {
    let sun = normalize(vec3<f32>(0.45, 0.85, 0.55));
    return Out(view_proj * vec4<f32>(p, 1.0), c * (0.35 + 0.65 * max(dot(n, sun), 0.0)));
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.color, 1.0); }
";

/// Position, normal and colour of each vertex of an axis-aligned box.
fn cuboid(center: Vec3, half: Vec3, color: Vec3, out: &mut Vec<[f32; 9]>) {
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let (u, v) = (Vec3::AXES[(axis + 1) % 3], Vec3::AXES[(axis + 2) % 3]);
            let corner = |a: f32, b: f32| center + half * (n + u * a + v * b);
            let quad = [
                corner(-1., -1.),
                corner(1., -1.),
                corner(1., 1.),
                corner(-1., 1.),
            ];
            let order = if sign > 0.0 {
                [0, 1, 2, 0, 2, 3]
            } else {
                [0, 2, 1, 0, 3, 2]
            };
            for i in order {
                let p = quad[i];
                out.push([p.x, p.y, p.z, n.x, n.y, n.z, color.x, color.y, color.z]);
            }
        }
    }
}

impl Scene {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let mut v = Vec::new();
        // sand-coloured ground, a terracotta box
        let ground = (Vec3::new(1.0, -0.05, 0.4), Vec3::new(6.0, 0.05, 6.0));
        cuboid(ground.0, ground.1, Vec3::new(0.62, 0.55, 0.42), &mut v);
        cuboid(BOX.0, BOX.1, Vec3::new(0.7, 0.32, 0.22), &mut v);
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("embed scene"),
            contents: bytemuck::cast_slice(&v),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("embed camera"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("embed scene"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("embed camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("embed scene"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let pipeline = |write: bool, compare| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("embed scene"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: 36,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3],
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // the scene once with depth, then again under the water's pass,
        // whose depth is read-only
        let fill = pipeline(true, wgpu::CompareFunction::Less);
        let overlay = pipeline(false, wgpu::CompareFunction::LessEqual);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("embed camera"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera.as_entire_binding(),
            }],
        });
        Self {
            fill,
            overlay,
            vertices,
            count: v.len() as u32,
            camera,
            group,
        }
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.count, 0..1);
    }
}
