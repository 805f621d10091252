// render/object.wgsl — the prelude of the entity shaders (render::mesh,
// render::outline), after render/common.wgsl: one entity's uniform
// (`ObjectUniform`) and the unit meshes' vertex (`geometry::Vertex`).

struct Object {
    model: mat4x4<f32>,
    // inverse transpose of the model matrix
    normal: mat4x4<f32>,
    // rgb: linear albedo, a: 1 when highlighted
    color: vec4<f32>,
    // x: specular strength, y: shininess, z: checker cell size (m, 0 = none)
    params: vec4<f32>,
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // outward direction the outline grows along
    @location(2) expand: vec3<f32>,
}
