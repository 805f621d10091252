//! Small builders every renderer shares: render pipelines from a spec,
//! render targets, uniform blocks, and the particle instance layout.

use crate::bindings;

/// What differs between the render pipelines.
#[allow(missing_docs)]
pub struct PipelineSpec<'a> {
    pub label: &'a str,
    pub module: &'a wgpu::ShaderModule,
    pub vertex: &'a str,
    pub fragment: &'a str,
    /// Bind group layouts, group 0 first.
    pub groups: &'a [&'a wgpu::BindGroupLayout],
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub primitive: wgpu::PrimitiveState,
    pub target: wgpu::ColorTargetState,
    pub depth: Option<wgpu::DepthStencilState>,
    pub samples: u32,
}

/// A render pipeline of one colour target from `spec`.
pub fn render_pipeline(device: &wgpu::Device, spec: PipelineSpec) -> wgpu::RenderPipeline {
    let layout = bindings::pipeline_layout(device, spec.label, spec.groups);
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vertex),
            compilation_options: Default::default(),
            buffers: spec.buffers,
        },
        primitive: spec.primitive,
        depth_stencil: spec.depth,
        multisample: wgpu::MultisampleState {
            count: spec.samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(spec.fragment),
            compilation_options: Default::default(),
            targets: &[Some(spec.target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Depth testing against a `format` target with `compare`, writing if `write`.
pub fn depth_state(
    format: wgpu::TextureFormat,
    write: bool,
    compare: wgpu::CompareFunction,
) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// A 2-D texture to render into, usable also as `extra` says (read by
/// shaders, copied out).
pub fn render_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
        view_formats: &[],
    })
}

/// A [`render_texture`]'s view; `sampled`: shaders read it too.
pub fn render_target(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    sampled: bool,
) -> wgpu::TextureView {
    let extra = if sampled {
        wgpu::TextureUsages::TEXTURE_BINDING
    } else {
        wgpu::TextureUsages::empty()
    };
    render_texture(device, label, size, format, samples, extra).create_view(
        &wgpu::TextureViewDescriptor {
            label: Some(label),
            ..Default::default()
        },
    )
}

/// A uniform buffer holding one `T`, with its layout and bind group (the
/// block alone in its group, at binding 0).
pub struct UniformBlock<T> {
    /// The buffer, `size_of::<T>()` bytes.
    pub buffer: wgpu::Buffer,
    /// Its layout: one uniform at binding 0.
    pub layout: wgpu::BindGroupLayout,
    /// Its bind group.
    pub group: wgpu::BindGroup,
    _value: std::marker::PhantomData<T>,
}

impl<T: bytemuck::Pod> UniformBlock<T> {
    /// A block with its own layout, seen by `visibility`.
    pub fn new(device: &wgpu::Device, label: &str, visibility: wgpu::ShaderStages) -> Self {
        let size = size_of::<T>() as u64;
        let layout = bindings::layout(
            device,
            label,
            &[bindings::uniform(0, visibility, false, size)],
        );
        Self::with_layout(device, label, &layout)
    }

    /// A block bound through an existing `layout` (one uniform at binding 0).
    pub fn with_layout(device: &wgpu::Device, label: &str, layout: &wgpu::BindGroupLayout) -> Self {
        let buffer = bindings::uniform_buffer(device, label, size_of::<T>() as u64);
        let group = bindings::group(device, label, layout, [buffer.as_entire_binding()]);
        Self {
            buffer,
            layout: layout.clone(),
            group,
            _value: std::marker::PhantomData,
        }
    }

    /// Writes `value` into the block.
    pub fn write(&self, queue: &wgpu::Queue, value: &T) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(value));
    }
}

const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x4];
const VELOCITY: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x4];

/// The particle renderers' instances, read straight from the simulation's
/// buffers: location 0 = position (xyz, w = density), location 1 =
/// velocity (xyz, w = pressure).
pub const PARTICLE_INSTANCES: [Option<wgpu::VertexBufferLayout<'static>>; 2] = [
    Some(wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &POSITION,
    }),
    Some(wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &VELOCITY,
    }),
];

/// Whether shaders on `device` may load from a depth texture. Not on
/// OpenGL: its shading language cannot, and llvmpipe draws a multisampled
/// depth made sampleable all white.
pub fn depth_loads(device: &wgpu::Device) -> bool {
    device.adapter_info().backend != wgpu::Backend::Gl
}
