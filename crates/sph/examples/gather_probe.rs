//! What a neighbour loop's reads cost on this adapter: 8 232 particles with
//! 33 neighbours each (indices within ±300 slots, as after the cell sort),
//! summing the neighbours' positions read from a storage buffer, a uniform
//! buffer or a texture. DFSPH's gather textures (`crates/sph/src/fluid/gather.rs`)
//! were chosen from it; `BENCHMARKS.md` has the figures.
//!
//! `ONDE_BACKEND=vulkan cargo run --release -p onde-sph --example gather_probe`

use std::time::Instant;
use wgpu::util::DeviceExt;

const N: u32 = 8232;
const K: u32 = 33;
const WIDTH: u32 = 1024;
const REPEATS: u32 = 50;

const SOURCE: &str = r#"
@group(0) @binding(0) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> lists: array<u32>;
@group(0) @binding(2) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(3) var pos_tex: texture_2d<f32>;
@group(0) @binding(4) var<uniform> pos_ubo: array<vec4<f32>, 4096>;
@group(0) @binding(5) var list_tex: texture_2d<u32>;
const N: u32 = 8232u;

fn texel(e: u32) -> vec2<u32> { return vec2<u32>(e % 1024u, e / 1024u); }
fn list_buf(e: u32) -> u32 { return lists[e]; }
fn list_tex_at(e: u32) -> u32 { return textureLoad(list_tex, texel(e), 0).x; }

@compute @workgroup_size(64) fn indices_buffer(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = 0u;
    let c = list_buf(i);
    for (var k = 0u; k < c; k++) { s += list_buf(N * (1u + k) + i); }
    out[i] = vec4<f32>(f32(s));
}
@compute @workgroup_size(64) fn indices_texture(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = 0u;
    let c = list_tex_at(i);
    for (var k = 0u; k < c; k++) { s += list_tex_at(N * (1u + k) + i); }
    out[i] = vec4<f32>(f32(s));
}
@compute @workgroup_size(64) fn positions_buffer(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = vec3<f32>(0.0);
    let c = list_buf(i);
    for (var k = 0u; k < c; k++) { s += pos[list_buf(N * (1u + k) + i)].xyz; }
    out[i] = vec4<f32>(s, 0.0);
}
@compute @workgroup_size(64) fn positions_uniform(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = vec3<f32>(0.0);
    let c = list_buf(i);
    for (var k = 0u; k < c; k++) { s += pos_ubo[list_buf(N * (1u + k) + i) % 4096u].xyz; }
    out[i] = vec4<f32>(s, 0.0);
}
@compute @workgroup_size(64) fn positions_texture(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = vec3<f32>(0.0);
    let c = list_buf(i);
    for (var k = 0u; k < c; k++) {
        s += textureLoad(pos_tex, texel(list_buf(N * (1u + k) + i)), 0).xyz;
    }
    out[i] = vec4<f32>(s, 0.0);
}
@compute @workgroup_size(64) fn all_texture(@builtin(global_invocation_id) g: vec3<u32>) {
    let i = g.x; if i >= N { return; }
    var s = vec3<f32>(0.0);
    let c = list_tex_at(i);
    for (var k = 0u; k < c; k++) {
        s += textureLoad(pos_tex, texel(list_tex_at(N * (1u + k) + i)), 0).xyz;
    }
    out[i] = vec4<f32>(s, 0.0);
}
"#;

const VARIANTS: [(&str, &str); 6] = [
    ("indices_buffer", "indices only, from a storage buffer"),
    ("indices_texture", "indices only, from a texture"),
    ("positions_buffer", "positions from a storage buffer"),
    (
        "positions_uniform",
        "positions from a uniform buffer (4 096 only)",
    ),
    ("positions_texture", "positions from a texture"),
    ("all_texture", "indices and positions from textures"),
];

fn main() -> Result<(), onde_sph::FluidError> {
    let gpu = onde_sph::device::headless()?;
    println!("{}: {N} particles, {K} neighbours each", gpu.describe());
    let device = &gpu.device;
    let (positions, lists) = scene();
    let buffer = |data: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: data,
            usage,
        })
    };
    let storage = wgpu::BufferUsages::STORAGE;
    let pos_buf = buffer(bytemuck::cast_slice(&positions), storage);
    let list_buf = buffer(bytemuck::cast_slice(&lists), storage);
    let out_buf = buffer(&vec![0; 16 * N as usize], storage);
    let ubo = buffer(
        bytemuck::cast_slice(&positions[..4096 * 4]),
        wgpu::BufferUsages::UNIFORM,
    );
    let pos_tex = texture(
        &gpu,
        wgpu::TextureFormat::Rgba32Float,
        16,
        bytemuck::cast_slice(&positions),
    );
    let list_tex = texture(
        &gpu,
        wgpu::TextureFormat::R32Uint,
        4,
        bytemuck::cast_slice(&lists),
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("gather_probe"),
        source: wgpu::ShaderSource::Wgsl(SOURCE.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries: &[
            entry(0, storage_type(true)),
            entry(1, storage_type(true)),
            entry(2, storage_type(false)),
            entry(
                3,
                texture_type(wgpu::TextureSampleType::Float { filterable: false }),
            ),
            entry(
                4,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            ),
            entry(5, texture_type(wgpu::TextureSampleType::Uint)),
        ],
    });
    let pos_view = pos_tex.create_view(&Default::default());
    let list_view = list_tex.create_view(&Default::default());
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &layout,
        entries: &[
            resource(0, pos_buf.as_entire_binding()),
            resource(1, list_buf.as_entire_binding()),
            resource(2, out_buf.as_entire_binding()),
            resource(3, wgpu::BindingResource::TextureView(&pos_view)),
            resource(4, ubo.as_entire_binding()),
            resource(5, wgpu::BindingResource::TextureView(&list_view)),
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    for (entry_point, what) in VARIANTS {
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry_point),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry_point),
            compilation_options: Default::default(),
            cache: None,
        });
        let run = |repeats: u32| {
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &group, &[]);
                for _ in 0..repeats {
                    pass.dispatch_workgroups(N.div_ceil(64), 1, 1);
                }
            }
            gpu.queue.submit([encoder.finish()]);
            device.poll(wgpu::PollType::wait_indefinitely())
        };
        // the first run compiles the pipeline
        run(2).map_err(|e| onde_sph::FluidError::RequestDevice(e.to_string()))?;
        let start = Instant::now();
        run(REPEATS).map_err(|e| onde_sph::FluidError::RequestDevice(e.to_string()))?;
        let ms = start.elapsed().as_secs_f64() * 1e3 / REPEATS as f64;
        println!("{ms:7.3} ms a dispatch: {what}");
    }
    Ok(())
}

/// Positions (4 floats a particle, padded to whole texture rows) and the
/// lists (counts, then the k-th neighbours of every particle, also padded).
fn scene() -> (Vec<f32>, Vec<u32>) {
    let rows = |entries: u32| entries.div_ceil(WIDTH);
    let mut positions = vec![0.0f32; (WIDTH * rows(N) * 4) as usize];
    for (i, p) in positions.iter_mut().enumerate() {
        *p = (i as f32 * 0.37).sin();
    }
    let mut lists = vec![0u32; (WIDTH * rows((K + 1) * N)) as usize];
    let mut seed = 12345u32;
    for i in 0..N {
        lists[i as usize] = K;
        for k in 0..K {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let j = (i + (seed >> 8) % 600).saturating_sub(300).min(N - 1);
            lists[(N * (1 + k) + i) as usize] = j;
        }
    }
    (positions, lists)
}

fn texture(
    gpu: &onde_sph::device::Gpu,
    format: wgpu::TextureFormat,
    texel_bytes: u32,
    data: &[u8],
) -> wgpu::Texture {
    let rows = data.len() as u32 / (WIDTH * texel_bytes);
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: WIDTH,
            height: rows,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    gpu.queue.write_texture(
        texture.as_image_copy(),
        data,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(WIDTH * texel_bytes),
            rows_per_image: None,
        },
        texture.size(),
    );
    texture
}

fn storage_type(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn texture_type(sample_type: wgpu::TextureSampleType) -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type,
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    }
}

fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty,
        count: None,
    }
}

fn resource(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}
