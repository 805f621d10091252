// water::foam — the diffuse particles (sph::foam_spawn,
// sph::foam_advect) as soft white sprites over the water, in the
// see-through pass after water::composite: depth-tested against the
// opaque scene (the pass's read-only depth), fading over their last half
// second; bubbles, which are under the surface, fainter. Free slots
// (life <= 0) collapse to a point and draw nothing.


struct SpriteOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) alpha: f32,
}

@vertex
fn vs_main(
    @builtin(vertex_index) vi: u32,
    @location(0) position: vec4<f32>, // xyz, w = life left (s)
    @location(1) velocity: vec4<f32>, // xyz, w = kind (0 spray, 1 foam, 2 bubble)
) -> SpriteOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    var out: SpriteOut;
    out.uv = corners[vi];
    if position.w <= 0.0 {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        out.alpha = 0.0;
        return out;
    }
    let kind = u32(velocity.w);
    // foam rides the surface in patches: sprites wide enough to overlap
    // into a soft sheet; spray and bubbles stay small (at 0.2-0.3 of the
    // splat radius with near-opaque cores every one read as a hailstone)
    let size = fv.radius * select(select(0.35, 0.7, kind == 1u), 0.3, kind == 2u);
    let center = (fv.view * vec4<f32>(position.xyz, 1.0)).xyz;
    out.clip = fv.proj * vec4<f32>(center + vec3<f32>(out.uv * size, 0.0), 1.0);
    let strength = select(select(0.35, 0.4, kind == 1u), 0.18, kind == 2u);
    out.alpha = strength * clamp(position.w / 0.5, 0.0, 1.0);
    return out;
}

@fragment
fn fs_main(in: SpriteOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    // a Gaussian footprint, 5 % at the rim: no hard edge
    let a = in.alpha * exp(-3.0 * d2);
    let ambient = fv.sun_color.w;
    let lit = ambient + (1.0 - ambient) * 0.85;
    // premultiplied alpha
    return vec4<f32>(vec3<f32>(0.95, 0.97, 1.0) * lit * a, a);
}
