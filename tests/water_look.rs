//! The water's look, measured on offscreen images at a known size on the
//! software adapter: the floor shows through shallow water and less through
//! deep water, a resting pool's surface is flat, a ball's silhouette is a
//! circle. Each compares with an image without water or with geometry.

mod common;

use std::path::Path;

use common::gpu;
use glam::{Vec3, Vec4Swizzles};
use onde_engine::fluid::controls::Controls;
use onde_engine::fluid::hook::SphHook;
use onde_engine::level::parse_level;
use onde_engine::offscreen::{OFFSCREEN_FORMAT, render_game};
use onde_engine::{Game, Level, NoFluid, Renderer};
use onde_sph::{Fluid, FluidParams, Particle};
use onde_water::SurfaceDebug;

/// Saves `img` under `$ONDE_TEST_IMAGES/name.png` when that is set, to
/// look at what a test measured.
fn keep(img: &onde_engine::image::RgbaImage, name: &str) {
    if let Some(dir) = std::env::var_os("ONDE_TEST_IMAGES") {
        let _ = img.save(Path::new(&dir).join(format!("{name}.png")));
    }
}

fn level(text: &str) -> Level {
    parse_level(text, Path::new("water_look.ron")).unwrap()
}

/// `level` with `hook`, attached to a fresh renderer that outlines nothing.
fn game(level: Level, hook: Box<dyn onde_engine::FluidHook>) -> (Game, Renderer) {
    let g = gpu();
    let mut game = Game::new(level, "water_look.ron".into(), hook);
    let mut renderer = Renderer::new(&g.device, &g.queue, OFFSCREEN_FORMAT);
    renderer.show_container = false;
    renderer.show_fluid_blocks = false;
    game.attach(&g.device, &g.queue, &mut renderer);
    (game, renderer)
}

fn paused() -> Box<SphHook> {
    Box::new(SphHook::new(Controls {
        paused: true,
        ..Controls::default()
    }))
}

fn sph(game: &mut Game) -> &mut SphHook {
    game.hook
        .as_any_mut()
        .and_then(|a| a.downcast_mut::<SphHook>())
        .expect("an SphHook")
}

/// Linear luminance of an sRGB pixel.
fn luminance(c: [u8; 4]) -> f32 {
    0.2126 * linear(c[0]) + 0.7152 * linear(c[1]) + 0.0722 * linear(c[2])
}

/// The spread between the lightest and the darkest tenth: the checker's
/// two levels, blind to the few glints of the water's surface (a standard
/// deviation counts them as contrast).
fn spread(values: &[f32]) -> f32 {
    let mut v = values.to_vec();
    v.sort_by(f32::total_cmp);
    let at = |q: f32| v[((v.len() - 1) as f32 * q) as usize];
    at(0.9) - at(0.1)
}

/// A 2 × 2 m pool of still water `depth` deep over a checkered floor (cells
/// of 0.5 m), seen from above at 45°.
fn clear_pool(depth: f32) -> Level {
    level(&format!(
        r#"(
    name: "clear pool",
    container: (min: (-1.0, 0.0, -1.0), max: (1.0, 1.0, 1.0)),
    fluid: (particle_spacing: 0.05),
    fluid_blocks: [(min: (-1.0, 0.0, -1.0), max: (1.0, {depth}, 1.0))],
    camera: (position: (0.0, 1.7, 1.7), yaw_deg: 0.0, pitch_deg: -45.0),
    entities: [
        (name: "floor", mesh: Plane(half_size: (8.0, 8.0)), position: (0.0, -0.001, 0.0), color: (0.8, 0.8, 0.8)),
    ],
)"#
    ))
}

fn linear(v: u8) -> f32 {
    let v = v as f32 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The water's thickness (m) along the ray to the pool's centre, as the
/// composite's thickness view shows it.
fn thickness_at_centre(depth: f32) -> f32 {
    let g = gpu();
    let size = (480, 320);
    let (mut game, mut renderer) = game(clear_pool(depth), paused());
    sph(&mut game).surface_mut().unwrap().debug = SurfaceDebug::Thickness;
    let img = render_game(&g.device, &g.queue, &mut renderer, &mut game, 1, size).unwrap();
    let s = game
        .camera
        .world_to_screen(Vec3::ZERO, size.0, size.1)
        .unwrap();
    linear(img.get_pixel(s.x as u32, s.y as u32).0[1])
}

/// The thickness the splats add up to is the length of water the view
/// ray crosses: depth / cos 45° to the pool's centre, within 10 %.
#[test]
fn the_thickness_is_the_water_crossed() {
    let _serial = common::serial();
    for depth in [0.15, 0.6] {
        let t = thickness_at_centre(depth);
        let expected = depth * std::f32::consts::SQRT_2;
        eprintln!("pool {depth} m deep: thickness {t:.3} m, path {expected:.3} m");
        // each splat integrates to its particle's volume, so only the
        // surface's half spacing of partial cover is off: 0.02 m of 0.2
        assert!(
            (t - expected).abs() < 0.1 * expected,
            "pool {depth} m deep: thickness {t:.3} m along a path of {expected:.3} m"
        );
    }
}

/// The checker's contrast (the spread of luminance, see [`spread`]) over the
/// pixels that show the floor's central 1.2 × 1.2 m, with the pool `depth`
/// deep, and without water.
fn floor_contrast(depth: f32) -> (f32, f32) {
    let g = gpu();
    let size = (480, 320);
    let mut out = [0.0; 2];
    for (i, with_water) in [true, false].into_iter().enumerate() {
        let hook: Box<dyn onde_engine::FluidHook> = if with_water {
            paused()
        } else {
            Box::new(NoFluid)
        };
        let (mut game, mut renderer) = game(clear_pool(depth), hook);
        let img = render_game(&g.device, &g.queue, &mut renderer, &mut game, 2, size).unwrap();
        keep(&img, &format!("pool_{depth}_{with_water}"));
        let mut lum = Vec::new();
        for zi in 0..=60 {
            for xi in 0..=60 {
                let p = Vec3::new(-0.6 + 0.02 * xi as f32, 0.0, -0.6 + 0.02 * zi as f32);
                let s = game.camera.world_to_screen(p, size.0, size.1).unwrap();
                lum.push(luminance(img.get_pixel(s.x as u32, s.y as u32).0));
            }
        }
        out[i] = spread(&lum);
        eprintln!(
            "depth {depth}, water {with_water}: mean luminance {:.4}, spread {:.4}",
            lum.iter().sum::<f32>() / lum.len() as f32,
            out[i]
        );
    }
    (out[0], out[1])
}

/// Shallow water shows the floor (the issue asks ≥ 25 % of its contrast
/// through 0.15 m seen at 45°, a path of 0.21 m), deep water less: by
/// Beer-Lambert the ratio is about the transmittance, which falls with the
/// path.
#[test]
fn the_floor_shows_through_shallow_water_and_less_through_deep() {
    let _serial = common::serial();
    let (shallow, bare) = floor_contrast(0.15);
    let (deep, bare_deep) = floor_contrast(0.6);
    let (r_shallow, r_deep) = (shallow / bare, deep / bare_deep);
    eprintln!(
        "checker contrast: bare {bare:.4}, through 0.15 m {shallow:.4} ({:.0} %), through 0.6 m {deep:.4} ({:.0} %)",
        100.0 * r_shallow,
        100.0 * r_deep
    );
    assert!(bare > 0.02, "the floor's checker has no contrast: {bare}");
    assert!(
        r_shallow >= 0.25,
        "through 0.15 m of water the floor keeps {:.0} % of its contrast, under 25 %",
        100.0 * r_shallow
    );
    assert!(
        r_deep < 0.8 * r_shallow,
        "deeper water hides the floor no more: {r_deep:.3} at 0.6 m against {r_shallow:.3} at 0.15 m"
    );
}

/// `frames` frames of 1/60 s of the game's fluid, not drawn.
fn settle(game: &mut Game, renderer: &Renderer, frames: u32) {
    let g = gpu();
    for _ in 0..frames {
        let mut encoder = g.device.create_command_encoder(&Default::default());
        game.update(
            &g.device,
            &g.queue,
            &mut encoder,
            renderer,
            (480, 320),
            1.0 / 60.0,
        );
        g.queue.submit([encoder.finish()]);
        game.end_frame();
        g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    }
}

/// A resting pool, walled, settles for 2.5 s (its viscosity raised so the
/// sloshing of its start dies out); at least 90 % of the water's pixels
/// face up within 5°, read from the surface's normal buffer (world space),
/// as the issue asks. The water's pixels are those the frame shows as
/// water: where it differs from the same view without water (on OpenGL
/// the surface keeps the water behind the walls, which the frame hides).
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn a_resting_pool_is_flat() {
    let _serial = common::serial();
    let g = gpu();
    let level = level(
        r#"(
    name: "resting pool",
    container: (min: (-0.4, 0.0, -0.4), max: (0.4, 0.5, 0.4)),
    fluid: (particle_spacing: 0.04, viscosity: 3.0),
    fluid_blocks: [(min: (-0.4, 0.0, -0.4), max: (0.4, 0.16, 0.4))],
    camera: (position: (0.0, 0.95, 0.85), yaw_deg: 0.0, pitch_deg: -45.0),
    entities: [
        (name: "floor", mesh: Plane(half_size: (4.0, 4.0)), position: (0.0, -0.001, 0.0), color: (0.8, 0.8, 0.8)),
        (name: "rim front", mesh: Box(half_extents: (0.5, 0.15, 0.05)), position: (0.0, 0.15, 0.45), color: (0.6, 0.6, 0.55)),
        (name: "rim back", mesh: Box(half_extents: (0.5, 0.15, 0.05)), position: (0.0, 0.15, -0.45), color: (0.6, 0.6, 0.55)),
        (name: "rim left", mesh: Box(half_extents: (0.05, 0.15, 0.4)), position: (-0.45, 0.15, 0.0), color: (0.6, 0.6, 0.55)),
        (name: "rim right", mesh: Box(half_extents: (0.05, 0.15, 0.4)), position: (0.45, 0.15, 0.0), color: (0.6, 0.6, 0.55)),
    ],
)"#,
    );
    let size = (480, 320);
    let (mut bare_game, mut bare_renderer) = game(level.clone(), Box::new(NoFluid));
    let bare = render_game(
        &g.device,
        &g.queue,
        &mut bare_renderer,
        &mut bare_game,
        1,
        size,
    )
    .unwrap();
    let (mut game, mut renderer) = game(level, Box::new(SphHook::default()));
    settle(&mut game, &renderer, 150);
    let img = render_game(&g.device, &g.queue, &mut renderer, &mut game, 1, size).unwrap();
    keep(&img, "resting_pool");
    let to_world = game.camera.view().inverse();
    let surface = sph(&mut game).surface().unwrap();
    let normals = surface.read_normals(&g.device, &g.queue).unwrap();
    let (w, _) = surface.size().unwrap();
    let scale = size.0 as f32 / w as f32;
    let shown = |i: usize| {
        let (x, y) = ((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
        let (px, py) = ((x * scale) as u32, (y * scale) as u32);
        let (a, b) = (img.get_pixel(px, py).0, bare.get_pixel(px, py).0);
        (0..3)
            .map(|c| (a[c] as i32 - b[c] as i32).abs())
            .sum::<i32>()
            > 6
    };
    let (mut water, mut flat) = (0usize, 0usize);
    for (i, n) in normals.iter().enumerate() {
        if n[3] < 0.5 || !shown(i) {
            continue;
        }
        water += 1;
        let world = (to_world * glam::Vec4::new(n[0], n[1], n[2], 0.0)).xyz();
        if world.normalize().y >= 5f32.to_radians().cos() {
            flat += 1;
        }
    }
    let fraction = flat as f32 / water.max(1) as f32;
    if let Some((w, h)) = surface.size() {
        let mut angles: Vec<f32> = normals
            .iter()
            .enumerate()
            .filter(|(i, n)| n[3] >= 0.5 && shown(*i))
            .map(|(_, n)| n)
            .map(|n| {
                let world = (to_world * glam::Vec4::new(n[0], n[1], n[2], 0.0)).xyz();
                world.normalize().y.clamp(-1.0, 1.0).acos().to_degrees()
            })
            .collect();
        angles.sort_by(f32::total_cmp);
        let at = |q: f32| angles[((angles.len() - 1) as f32 * q) as usize];
        eprintln!(
            "normal angles from vertical: median {:.1}°, 90th percentile {:.1}°",
            at(0.5),
            at(0.9)
        );
        let img = onde_engine::image::RgbaImage::from_fn(w, h, |x, y| {
            let n = normals[(y * w + x) as usize];
            let world = (to_world * glam::Vec4::new(n[0], n[1], n[2], 0.0)).xyz();
            let c = |v: f32| ((v * 0.5 + 0.5) * 255.0) as u8;
            onde_engine::image::Rgba([c(world.x), c(world.y), c(world.z), 255])
        });
        keep(&img, "resting_pool_normals");
    }
    eprintln!(
        "{water} water texels at {:?}, {:.1} % within 5° of vertical",
        surface.size(),
        100.0 * fraction
    );
    assert!(water > 1000, "only {water} water texels");
    assert!(
        fraction >= 0.9,
        "{:.1} % of the water's normals are within 5° of vertical, under 90 %",
        100.0 * fraction
    );
}

/// Points on spherical shells (Fibonacci spirals) `spacing` apart filling a
/// ball of radius `radius` around `centre`.
fn ball(centre: Vec3, radius: f32, spacing: f32) -> Vec<Particle> {
    let mut out = Vec::new();
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut r = radius;
    while r > 0.25 * spacing {
        let n = ((4.0 * std::f32::consts::PI * r * r) / (spacing * spacing)).round() as usize;
        for i in 0..n.max(1) {
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / n.max(1) as f32;
            let ring = (1.0 - y * y).sqrt();
            let a = golden * i as f32;
            out.push(Particle {
                position: centre + r * Vec3::new(ring * a.cos(), y, ring * a.sin()),
                velocity: Vec3::ZERO,
            });
        }
        r -= spacing;
    }
    out
}

/// A frozen ball of fluid seen from the front: its silhouette (the
/// composite's coverage, at the frame's resolution) lies within 2 px of the
/// circle that the particles' spheres project to, all round. The surface is
/// drawn at the adapter's resolution (half on a software adapter) and
/// upsampled; stair steps or streaks would show as misses.
#[test]
fn a_ball_of_fluid_has_a_round_silhouette() {
    let _serial = common::serial();
    let g = gpu();
    let (centre, radius, spacing) = (Vec3::new(0.0, 0.5, 0.0), 0.1, 0.01);
    let distance = 0.5;
    let level = level(&format!(
        r#"(
    name: "ball",
    container: (min: (-0.5, 0.0, -0.5), max: (0.5, 1.0, 0.5)),
    fluid: (particle_spacing: {spacing}),
    fluid_blocks: [(min: (-0.05, 0.0, -0.05), max: (0.05, 0.05, 0.05))],
    camera: (position: (0.0, 0.5, {distance}), yaw_deg: 0.0, pitch_deg: 0.0),
    entities: [],
)"#
    ));
    let (mut game, mut renderer) = game(level, paused());
    let hook = sph(&mut game);
    // the level's capacity was for its own block
    let params = FluidParams {
        max_particles: 0,
        ..*hook.fluid().unwrap().params()
    };
    let particles = ball(centre, radius, spacing);
    hook.set_fluid(Fluid::new(&g.device, &g.queue, params, &particles).unwrap());
    hook.surface_mut().unwrap().debug = SurfaceDebug::Coverage;
    let size = (640u32, 360u32);
    let img = render_game(&g.device, &g.queue, &mut renderer, &mut game, 1, size).unwrap();
    keep(&img, "ball");

    // the spheres' envelope: the outer shell plus the splat radius
    let splat = 0.8 * spacing;
    let angular = ((radius + splat) / distance).asin();
    let focal = 0.5 * size.1 as f32 / (0.5 * game.camera.fov_y).tan();
    let expected = angular.tan() * focal;
    let c = game.camera.world_to_screen(centre, size.0, size.1).unwrap();
    let white = |x: f32, y: f32| {
        let (x, y) = (x.floor() as i64, y.floor() as i64);
        x >= 0
            && y >= 0
            && (x as u32) < size.0
            && (y as u32) < size.1
            && img.get_pixel(x as u32, y as u32).0[0] > 127
    };
    let mut worst: f32 = 0.0;
    let mut sum = 0.0;
    for k in 0..360 {
        let a = (k as f32).to_radians();
        let dir = glam::Vec2::new(a.cos(), a.sin());
        let mut r = 0.0;
        while r < 2.0 * expected && white(c.x + r * dir.x, c.y + r * dir.y) {
            r += 0.25;
        }
        worst = worst.max((r - expected).abs());
        sum += r;
    }
    eprintln!(
        "silhouette: expected radius {expected:.1} px, mean {:.1} px, worst miss {worst:.2} px",
        sum / 360.0
    );
    assert!(
        worst <= 2.0,
        "the silhouette strays {worst:.2} px from the {expected:.1} px circle"
    );
}
