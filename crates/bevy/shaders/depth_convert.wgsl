// onde_bevy::depth convert: Bevy's view depth (reverse Z, infinite far
// plane, maybe multisampled) rewritten as the standard 0 (near) .. 1 (far)
// depth of the projection the water is drawn with, one sample per pixel.
// The water's passes test and read depth that way; a full-screen pass is
// cheaper than teaching every one of them a second convention.

struct Convert {
    bevy_inv_proj: mat4x4<f32>, // Bevy's clip_from_view, inverted
    water_proj: mat4x4<f32>,    // the water's view to clip
    size: vec4<f32>,            // xy: the view's size (px)
};

@group(0) @binding(0) var<uniform> c: Convert;
@group(0) @binding(1) var bevy_depth: BevyDepth;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @builtin(frag_depth) f32 {
    // sample 0 of a multisampled depth: the edge pixels are a sample off
    let d = textureLoad(bevy_depth, vec2<i32>(frag.xy), 0);
    if d <= 0.0 {
        return 1.0; // nothing drawn: the far plane
    }
    let ndc = vec2<f32>(frag.x / c.size.x * 2.0 - 1.0, 1.0 - frag.y / c.size.y * 2.0);
    let h = c.bevy_inv_proj * vec4<f32>(ndc, d, 1.0);
    let clip = c.water_proj * vec4<f32>(h.xyz / h.w, 1.0);
    return clamp(clip.z / clip.w, 0.0, 1.0);
}
