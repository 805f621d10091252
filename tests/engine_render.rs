//! Offscreen rendering of a shipped level on whatever adapter
//! `onde_sph::device::headless()` finds (lavapipe here): entities appear
//! where the camera projects them, the sky elsewhere; the highlight shows;
//! switching level replaces the scene. No adapter is a failure, not a skip.

use glam::Vec3;
use onde_engine::offscreen::{OFFSCREEN_FORMAT, render_game};
use onde_engine::{Game, NoFluid, Renderer, Scene, load_level, resolve_level};

const SIZE: (u32, u32) = (320, 192);

fn gpu() -> onde_sph::device::Gpu {
    onde_sph::device::headless()
        .expect("no adapter: the render tests need one (lavapipe or llvmpipe)")
}

fn game(name: &str) -> Game {
    let path = resolve_level(name).unwrap();
    Game::new(load_level(&path).unwrap(), path, Box::new(NoFluid))
}

fn pixel(img: &onde_engine::image::RgbaImage, p: glam::Vec2) -> [f32; 3] {
    let c = img.get_pixel(p.x as u32, p.y as u32).0;
    [
        c[0] as f32 / 255.0,
        c[1] as f32 / 255.0,
        c[2] as f32 / 255.0,
    ]
}

fn screen_of(game: &Game, name: &str) -> glam::Vec2 {
    let e = &game.scene.entities[game.scene.find(name).unwrap().0];
    game.camera
        .world_to_screen(e.position, SIZE.0, SIZE.1)
        .expect("in front of the camera")
}

#[test]
fn dam_break_shows_its_entities_where_projected_and_sky_above() {
    let gpu = gpu();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT);
    assert!(renderer.sample_count() == 4 || renderer.sample_count() == 1);
    let mut g = game("dam_break");
    g.level_loaded(&gpu.device, &gpu.queue);
    let img = render_game(&gpu.device, &gpu.queue, &mut renderer, &mut g, 2, SIZE).unwrap();
    assert_eq!(img.dimensions(), SIZE);

    // the yellow ball: red and green high, blue low
    let ball = screen_of(&g, "ball");
    let [r, gr, b] = pixel(&img, ball);
    assert!(
        r > 0.5 && gr > 0.45 && r > b + 0.3,
        "ball at {ball}: {r} {gr} {b}"
    );
    // the orange obstacle: red over green over blue
    let obstacle = screen_of(&g, "obstacle");
    let [r, gr, b] = pixel(&img, obstacle);
    assert!(
        r > gr + 0.15 && gr > b && r > 0.45,
        "obstacle at {obstacle}: {r} {gr} {b}"
    );
    // picking through that pixel finds the same entity
    let ray = g.camera.ray_from_screen(ball.x, ball.y, SIZE.0, SIZE.1);
    let (id, _) = onde_engine::pick(&g.scene, &ray).unwrap();
    assert_eq!(g.scene.entities[id.0].name, "ball");

    // the sky at the top: blue above red, brighter than the floor's grey
    for x in [10.0, 160.0, 310.0] {
        let [r, gr, b] = pixel(&img, glam::Vec2::new(x, 2.0));
        assert!(
            b > r + 0.1 && b > gr && b > 0.6,
            "sky at x = {x}: {r} {gr} {b}"
        );
    }
    // the floor at the bottom left is grey, not sky
    let [r, gr, b] = pixel(&img, glam::Vec2::new(10.0, 185.0));
    assert!(
        (r - b).abs() < 0.1 && (r - gr).abs() < 0.1 && b < 0.6,
        "floor: {r} {gr} {b}"
    );

    // highlighting the ball makes it brighter
    g.scene.highlighted = g.scene.find("ball");
    let lit = render_game(&gpu.device, &gpu.queue, &mut renderer, &mut g, 1, SIZE).unwrap();
    let before: f32 = pixel(&img, ball).iter().sum();
    let after: f32 = pixel(&lit, ball).iter().sum();
    assert!(after > before + 0.1, "highlight {before} -> {after}");

    // moving the ball moves its pixels
    let id = g.scene.find("ball").unwrap();
    g.scene.highlighted = None;
    g.scene.set_position(id, Vec3::new(1.38, 3.0, 0.18));
    let moved = render_game(&gpu.device, &gpu.queue, &mut renderer, &mut g, 1, SIZE).unwrap();
    let [r, gr, b] = pixel(&moved, ball);
    assert!(
        !(r > 0.5 && gr > 0.45 && r > b + 0.3),
        "ball gone from {ball}: {r} {gr} {b}"
    );
}

#[test]
fn a_non_multiple_of_64_width_and_hundreds_of_entities_render() {
    let gpu = gpu();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT);
    let mut g = game("pool");
    // 400 extra entities, each its own draw call and uniform slot: small
    // red balls in a 20 × 20 grid across the view, 1.5 m in front of the
    // camera and clear of each other, so each one must show at its own place
    const SIZE: (u32, u32) = (250, 200);
    let template = g.scene.entities[g.scene.find("buoy").unwrap().0].clone();
    // nothing else red in the view
    g.scene
        .entities
        .retain(|e| e.color.x < e.color.y + 0.3 || e.color.x < e.color.z + 0.3);
    let mut spots = Vec::new();
    for i in 0..400 {
        let (col, row) = ((i % 20) as f32, (i / 20) as f32);
        let px = glam::Vec2::new(8.5 + col * 12.0, 6.5 + row * 9.5);
        let ray = g.camera.ray_from_screen(px.x, px.y, SIZE.0, SIZE.1);
        let mut e = template.clone();
        e.name = format!("ball {i}");
        e.mesh = onde_engine::MeshKind::Sphere { radius: 0.012 };
        e.color = Vec3::new(1.0, 0.0, 0.0);
        e.position = ray.origin + ray.dir * 1.5;
        e.prev_position = e.position;
        g.scene.entities.push(e);
        spots.push(px);
    }
    let img = render_game(&gpu.device, &gpu.queue, &mut renderer, &mut g, 1, SIZE).unwrap();
    assert_eq!(img.dimensions(), SIZE);
    for (i, p) in spots.iter().enumerate() {
        let at = g
            .camera
            .world_to_screen(
                g.scene.entities[g.scene.entities.len() - 400 + i].position,
                SIZE.0,
                SIZE.1,
            )
            .unwrap();
        assert!(
            (at - *p).length() < 0.5,
            "ball {i} projects to {at}, not {p}"
        );
        // red at its spot (a pixel of the 3 × 3 around it: the sun's
        // highlight whitens a sphere's centre where it faces the light)
        let red = (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| glam::Vec2::new(dx as f32, dy as f32)))
            .map(|d| pixel(&img, *p + d))
            .any(|[r, gr, b]| r > gr + 0.3 && r > b + 0.3);
        assert!(red, "ball {i} not drawn at {p}: {:?}", pixel(&img, *p));
        // and a few pixels beside it is not the ball: the balls are apart
        let [r2, g2, b2] = pixel(&img, *p + glam::Vec2::new(5.0, 0.0));
        assert!(
            !(r2 > g2 + 0.3 && r2 > b2 + 0.3),
            "ball {i} is wider than its spot"
        );
    }
}

#[test]
fn switching_level_replaces_the_scene_and_a_bad_file_keeps_it() {
    let gpu = gpu();
    let mut g = game("dam_break");
    g.level_loaded(&gpu.device, &gpu.queue);
    let before: Vec<String> = g.scene.entities.iter().map(|e| e.name.clone()).collect();
    assert!(before.iter().any(|n| n == "obstacle"));

    let pool = resolve_level("pool").unwrap();
    g.switch_to(&pool, &gpu.device, &gpu.queue).unwrap();
    let expected = Scene::from_level(&load_level(&pool).unwrap());
    assert_eq!(g.scene, expected);
    assert_eq!(g.level.name, "Pool");
    assert_eq!(g.level_path, pool);
    assert!(
        !g.scene.entities.iter().any(|e| e.name == "obstacle"),
        "old entities gone"
    );
    assert_eq!(
        g.camera.position, g.level.camera.position,
        "camera at the new start"
    );

    let dir = std::env::temp_dir().join(format!("onde-engine-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("broken.ron");
    std::fs::write(&bad, "(\n    name: \"Broken\",\n    container: oops,\n)\n").unwrap();
    let err = g.switch_to(&bad, &gpu.device, &gpu.queue).unwrap_err();
    assert!(err.to_string().contains("broken.ron:3:"), "{err}");
    assert_eq!(g.scene, expected, "the running level is untouched");
    assert_eq!(g.level.name, "Pool");
}
