// render::fluid_composite — last pass of the screen-space fluid, inside the
// engine's main pass: a surface from the blurred distances, its normal from
// neighbouring pixels, shaded as water (Fresnel reflection of the sky, sun
// glint, colour absorbed with thickness) and written with its depth, so
// entities and fluid occlude each other.

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> fv: FluidView;
@group(1) @binding(1) var surface: texture_2d<f32>;    // blurred distance (two halves), attribute
@group(1) @binding(2) var thickness: texture_2d<f32>;

// view-space point at texel p with view distance d
fn view_point(p: vec2<i32>, d: f32, size: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>((f32(p.x) + 0.5) / size.x * 2.0 - 1.0, 1.0 - (f32(p.y) + 0.5) / size.y * 2.0);
    let h = fv.inv_proj * vec4<f32>(ndc, 1.0, 1.0);
    let ray = h.xyz / h.w;
    return ray * (d / -ray.z);
}

fn sample_point(p: vec2<i32>, size: vec2<i32>, fallback: vec3<f32>) -> vec3<f32> {
    let q = clamp(p, vec2<i32>(0), size - 1);
    let d = decode_surface(textureLoad(surface, q, 0)).x;
    if d <= 0.0 {
        return fallback;
    }
    return view_point(q, d, vec2<f32>(size));
}

struct Out {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

fn speed_tint(s: f32) -> vec3<f32> {
    let x = clamp(s / 3.0, 0.0, 1.0);
    return mix(vec3<f32>(0.01, 0.12, 0.30), vec3<f32>(0.55, 0.80, 0.92), x * x);
}

fn density_tint(e: f32) -> vec3<f32> {
    let x = clamp(e / 0.03, -1.0, 1.0);
    if x < 0.0 {
        return mix(vec3<f32>(0.85), vec3<f32>(0.05, 0.2, 0.9), -x);
    }
    return mix(vec3<f32>(0.85), vec3<f32>(0.9, 0.1, 0.05), x);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> Out {
    let tex_size = vec2<i32>(textureDimensions(surface));
    // the fluid textures may lag a resize by a frame: sample by uv
    let uv = frag.xy * camera.viewport.zw;
    let p = vec2<i32>(uv * vec2<f32>(tex_size));
    let s = decode_surface(textureLoad(surface, p, 0)); // distance, attribute
    if s.x <= 0.0 {
        discard;
    }
    let size = vec2<f32>(tex_size);
    let pos = view_point(p, s.x, size);
    // normal from the neighbour on the closer side, so silhouettes stay sharp
    let px = sample_point(p + vec2<i32>(1, 0), tex_size, pos);
    let nx = sample_point(p - vec2<i32>(1, 0), tex_size, pos);
    let py = sample_point(p + vec2<i32>(0, 1), tex_size, pos);
    let ny = sample_point(p - vec2<i32>(0, 1), tex_size, pos);
    var ddx = px - pos;
    if abs((pos - nx).z) < abs(ddx.z) {
        ddx = pos - nx;
    }
    var ddy = py - pos;
    if abs((pos - ny).z) < abs(ddy.z) {
        ddy = pos - ny;
    }
    var n = normalize(cross(ddy, ddx));
    if dot(n, -pos) < 0.0 {
        n = -n;
    }
    let v = normalize(-pos);
    let l = normalize((camera.view * vec4<f32>(camera.sun_dir.xyz, 0.0)).xyz);
    let h = normalize(l + v);

    let t = textureLoad(thickness, vec2<i32>(uv * vec2<f32>(textureDimensions(thickness))), 0).x;
    var body: vec3<f32>;
    if fv.mode == 0u {
        body = speed_tint(s.y);
    } else if fv.mode == 1u {
        body = density_tint(s.y);
    } else if fv.mode == 3u {
        body = density_tint(0.06 * clamp(s.y, 0.0, 1.0) - 0.03);
    } else {
        body = vec3<f32>(0.01, 0.14, 0.32);
    }
    // Beer-Lambert: thin water is pale, thick water takes the body colour
    let absorbed = 1.0 - exp(-6.0 * t);
    let shallow = vec3<f32>(0.35, 0.62, 0.75);
    let ambient = camera.sun_color.w;
    let lit = ambient + (1.0 - ambient) * (0.5 + 0.5 * max(dot(n, l), 0.0));
    var color = mix(shallow, body, clamp(absorbed, 0.3, 1.0)) * lit;
    // reflection of a sky gradient, weighted by Schlick's Fresnel (water F0 = 0.02)
    let r = reflect(-v, n);
    let r_world = (transpose(camera.view) * vec4<f32>(r, 0.0)).xyz;
    let sky = mix(vec3<f32>(0.75, 0.82, 0.9), vec3<f32>(0.35, 0.55, 0.85), clamp(r_world.y, 0.0, 1.0));
    let fresnel = 0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
    color = mix(color, sky, fresnel);
    color += pow(max(dot(n, h), 0.0), 200.0) * 1.5 * camera.sun_color.rgb;

    let clip = camera.proj * vec4<f32>(pos, 1.0);
    var out: Out;
    out.color = vec4<f32>(color, 1.0);
    out.depth = clip.z / clip.w;
    return out;
}
