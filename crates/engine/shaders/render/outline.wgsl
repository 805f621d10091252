// render::outline — the highlighted entity's silhouette: its mesh grown by a
// few pixels along each vertex's `expand` direction, back faces only.

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> object: Object;

// outline width in pixels
const WIDTH_PX: f32 = 3.0;

@vertex
fn vs_main(v: VertexIn) -> @builtin(position) vec4<f32> {
    let world = (object.model * vec4<f32>(v.position, 1.0)).xyz;
    // rotation only: the model's columns without their scale
    let rot = mat3x3<f32>(
        normalize(object.model[0].xyz),
        normalize(object.model[1].xyz),
        normalize(object.model[2].xyz),
    );
    let dist = length(camera.position.xyz - world);
    // world size of one pixel at this distance: 2 d tan(fov/2) / height
    let px = 2.0 * dist / (camera.proj[1][1] * camera.viewport.y);
    let grown = world + rot * v.expand * (WIDTH_PX * px);
    return camera.view_proj * vec4<f32>(grown, 1.0);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 0.62, 0.12, 1.0);
}
