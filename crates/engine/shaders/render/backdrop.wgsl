// render::backdrop — first draw of the see-through pass: the opaque scene,
// as the main pass resolved it, copied onto the pass's target, under
// whatever is drawn through it (the water).

@group(0) @binding(0) var backdrop: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(backdrop, vec2<i32>(frag.xy), 0);
}
