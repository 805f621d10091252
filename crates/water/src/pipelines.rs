//! The water's six pipelines and their bind group layouts, made once for a
//! target format, a scene depth format and sample count.

use onde_gpu::bindings;
use onde_gpu::render::{
    PARTICLE_INSTANCES, PipelineSpec, depth_loads, depth_state, render_pipeline,
};
use onde_gpu::shader::{Kernel as Shader, module as shader_module};

use crate::shaders;
use crate::{FluidView, NORMAL_FORMAT, PREPASSES, SURFACE_FORMAT, THICKNESS_FORMAT, WaterConfig};

/// `shader` composed for a scene of `samples` samples per pixel: the
/// prelude's `SceneDepth` becomes the multisampled depth texture where
/// there are several; where `depth_loads` is false (OpenGL, whose shading
/// language cannot load from a depth texture) `scene_depth_at` finds
/// nothing in front, and the composite's depth test alone hides water
/// behind the scene.
pub fn composed_for(shader: &Shader, samples: u32, depth_loads: bool) -> String {
    let mut source = shader.composed();
    if samples > 1 {
        source = source.replacen(
            "alias SceneDepth = texture_depth_2d;",
            "alias SceneDepth = texture_depth_multisampled_2d;",
            1,
        );
    }
    if !depth_loads {
        source = source.replacen(
            "    return textureLoad(t, p, 0);\n}",
            "    return 1.0;\n}",
            1,
        );
    }
    source
}

pub(crate) struct Layouts {
    pub view: wgpu::BindGroupLayout,
    pub texture: wgpu::BindGroupLayout,
    pub scene: wgpu::BindGroupLayout,
    pub composite: wgpu::BindGroupLayout,
}

impl Layouts {
    fn new(device: &wgpu::Device, multisampled: bool) -> Self {
        let view_size = size_of::<FluidView>() as u64;
        let view_entry =
            bindings::uniform(0, wgpu::ShaderStages::VERTEX_FRAGMENT, false, view_size);
        let ms = multisampled;
        Self {
            view: bindings::layout(device, "water view", &[view_entry]),
            texture: bindings::layout(device, "water source", &[bindings::texture(0)]),
            scene: bindings::layout(
                device,
                "water scene depth",
                &[bindings::depth_texture(0, ms)],
            ),
            composite: bindings::layout(
                device,
                "water::composite inputs",
                &[
                    bindings::texture(0),
                    bindings::texture(1),
                    bindings::texture(2),
                    bindings::texture(3),
                    bindings::depth_texture(4, ms),
                ],
            ),
        }
    }
}

pub(crate) struct Pipelines {
    pub splat_depth: wgpu::RenderPipeline,
    pub splat_thickness: wgpu::RenderPipeline,
    pub filter: wgpu::RenderPipeline,
    pub normals: wgpu::RenderPipeline,
    pub composite: wgpu::RenderPipeline,
    pub foam: wgpu::RenderPipeline,
    pub layouts: Layouts,
}

const PREMULTIPLIED: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent::OVER,
};

const ADDITIVE: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent::OVER,
};

impl Pipelines {
    pub fn new(device: &wgpu::Device, config: &WaterConfig) -> Self {
        let samples = config.scene_samples;
        let layouts = Layouts::new(device, samples > 1);
        let loads = depth_loads(device);
        let module = |s: &Shader| shader_module(device, s.label, composed_for(s, samples, loads));
        let splat = module(&shaders::SPLAT);
        let filter = module(&shaders::FILTER);
        let normals = module(&shaders::NORMALS);
        let composite = module(&shaders::COMPOSITE);
        let foam = module(&shaders::FOAM);
        // the water over the scene: tested against its depth, read-only
        let tested = || {
            Some(depth_state(
                config.depth_format,
                false,
                wgpu::CompareFunction::Less,
            ))
        };
        let spec = |label, module, vertex, groups, particles: bool| PipelineSpec {
            label,
            module,
            vertex,
            fragment: "fs_main",
            groups,
            buffers: if particles { &PARTICLE_INSTANCES } else { &[] },
            primitive: wgpu::PrimitiveState::default(),
            target: SURFACE_FORMAT.into(),
            depth: None,
            samples: 1,
        };
        let l = &layouts;
        let v = &l.view;
        let blended = |blend| wgpu::ColorTargetState {
            format: config.color_format,
            blend: Some(blend),
            write_mask: wgpu::ColorWrites::ALL,
        };
        Self {
            splat_depth: render_pipeline(
                device,
                PipelineSpec {
                    fragment: "fs_depth",
                    depth: Some(depth_state(
                        crate::SPLAT_DEPTH_FORMAT,
                        true,
                        wgpu::CompareFunction::Less,
                    )),
                    ..spec(PREPASSES[0], &splat, "vs_main", &[v, &l.scene], true)
                },
            ),
            splat_thickness: render_pipeline(
                device,
                PipelineSpec {
                    fragment: "fs_thickness",
                    target: wgpu::ColorTargetState {
                        format: THICKNESS_FORMAT,
                        blend: Some(ADDITIVE),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                    ..spec(PREPASSES[1], &splat, "vs_thickness", &[v, &l.scene], true)
                },
            ),
            filter: render_pipeline(
                device,
                spec(
                    shaders::FILTER.label,
                    &filter,
                    "vs_fullscreen",
                    &[v, &l.texture],
                    false,
                ),
            ),
            normals: render_pipeline(
                device,
                PipelineSpec {
                    target: NORMAL_FORMAT.into(),
                    ..spec(
                        shaders::NORMALS.label,
                        &normals,
                        "vs_fullscreen",
                        &[v, &l.texture],
                        false,
                    )
                },
            ),
            composite: render_pipeline(
                device,
                PipelineSpec {
                    target: config.color_format.into(),
                    depth: tested(),
                    samples,
                    ..spec(
                        shaders::COMPOSITE.label,
                        &composite,
                        "vs_fullscreen",
                        &[v, &l.composite],
                        false,
                    )
                },
            ),
            foam: render_pipeline(
                device,
                PipelineSpec {
                    target: blended(PREMULTIPLIED),
                    depth: tested(),
                    samples,
                    ..spec(shaders::FOAM.label, &foam, "vs_main", &[v], true)
                },
            ),
            layouts,
        }
    }
}
