//! The fluid inside the game, without a window: every shipped level runs,
//! colliders and the pointer move the fluid, headless runs export and
//! report what they simulated, the offscreen render shows the water, hot
//! reload keeps a running fluid. The panel's extremes are `fluid_panel.rs`.

mod common;

use std::path::Path;

use common::{assert_level_sane as assert_sane, gpu};
use glam::Vec3;
use onde_engine::bodies::BodyWorld;
use onde_engine::fluid::{Controls, FluidOptions, SphHook, build_fluid};
use onde_engine::headless::{FrameStats, HeadlessOptions, RunSummary, run_headless};
use onde_engine::level::parse_level;
use onde_engine::{FluidHook, InteractionState, Level, Scene, available_levels, load_level};
use onde_sph::export::{Summary, read_ply};
use onde_sph::{Fluid, ParticleState, Pointer};

/// The level's bodies beside `fluid`.
fn world(fluid: &Fluid, scene: &Scene) -> BodyWorld {
    BodyWorld::new(scene.clone(), fluid.params())
}

fn frames(fluid: &mut Fluid, n: u32) {
    let g = gpu();
    for _ in 0..n {
        let mut enc = g.device.create_command_encoder(&Default::default());
        fluid.step(&mut enc, 1.0 / 60.0);
        g.queue.submit([enc.finish()]);
    }
}

const FRAMES: u32 = 60;

/// `level` at 1 500 particles for a simulated second (the dam break's surge
/// has hit the far wall; the 100 000-sub-step soak is `onde --headless
/// --soak`), headless with its bodies, `each` after every frame.
fn one_second(level: &Level, each: impl FnMut(&FrameStats)) -> (RunSummary, Fluid) {
    let g = gpu();
    let scene = Scene::from_level(level);
    let size = FluidOptions {
        particles: Some(1500),
        ..Default::default()
    };
    let mut fluid = build_fluid(&g.device, &g.queue, level, &scene, size).unwrap();
    let opts = HeadlessOptions {
        frames: FRAMES,
        frame_dt: 1.0 / 60.0,
        ..Default::default()
    };
    let mut bodies = world(&fluid, &scene);
    let summary = run_headless(&g.device, &g.queue, &mut fluid, &mut bodies, &opts, each).unwrap();
    (summary, fluid)
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn every_shipped_level_runs_headless() {
    let levels = available_levels();
    assert!(levels.len() >= 3, "levels: {levels:?}");
    for (name, path) in levels {
        let level = load_level(&path).unwrap();
        let (summary, fluid) = one_second(&level, |_| {});
        assert_eq!(summary.frames, FRAMES);
        // every frame simulates its 1/60 s, capped sub-steps or not
        assert!(
            (summary.simulated - FRAMES as f64 / 60.0).abs() < 1e-3,
            "{name}: {} s simulated in {FRAMES} frames",
            summary.simulated
        );
        let ps = fluid.read_particles().unwrap();
        // the size asked for is honoured within 10 % (lattice rows and
        // colliders included) at the start; where water comes and goes,
        // the end's count is the start's plus the emitted less the removed
        assert!(
            summary.particles.abs_diff(1500) * 10 <= 1500,
            "{name}: {} particles for 1 500 asked",
            summary.particles
        );
        let pop = fluid.read_population().unwrap();
        assert_eq!(ps.len(), pop.alive as usize, "{name}");
        assert_eq!(
            pop.alive as usize + pop.removed as usize,
            summary.particles + pop.emitted as usize,
            "{name}: {pop:?}"
        );
        assert_sane(&level, &ps);
        // the max includes lone splash droplets (ρ far below ρ0), so judge the mean
        assert!(
            summary.mean_density_error < 0.05,
            "{name}: mean density error {}",
            summary.mean_density_error
        );
        eprintln!("{name}: {summary}");
    }
}

const TANK: &str = r#"(
    name: "test tank",
    container: (min: (0.0, 0.0, 0.0), max: (1.2, 0.6, 0.4)),
    fluid: (particle_spacing: 0.04, viscosity: 0.5, stiffness: 400.0),
    fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (1.2, 0.2, 0.4))],
    camera: (position: (0.6, 1.0, 1.5), yaw_deg: 0.0, pitch_deg: -30.0),
    entities: [
        (name: "paddle", mesh: Box(half_extents: (0.03, 0.15, 0.15)), position: (0.3, 0.15, 0.2),
         color: (0.8, 0.3, 0.2), collider: true, movable: true),
    ],
)"#;

fn tank() -> Level {
    parse_level(TANK, Path::new("test_tank.ron")).unwrap()
}

/// Mean x velocity of particles in a slab ahead of the paddle, after the
/// paddle moved (or not) at `speed` for 30 frames.
fn flow_ahead_of_paddle(speed: f32) -> f32 {
    let g = gpu();
    let level = tank();
    let mut scene = Scene::from_level(&level);
    let mut hook = SphHook::new(Controls::default());
    hook.on_level_loaded(&g.device, &g.queue, &level, &scene)
        .unwrap();
    let id = scene.find("paddle").unwrap();
    let dt = 1.0 / 60.0;
    let interaction = InteractionState::default();
    let step = |scene: &mut Scene, hook: &mut SphHook| {
        scene.update_motion(dt);
        let mut enc = g.device.create_command_encoder(&Default::default());
        hook.step(&mut enc, scene, dt, &interaction);
        g.queue.submit([enc.finish()]);
        scene.commit_motion();
    };
    for _ in 0..30 {
        step(&mut scene, &mut hook); // settle
    }
    for _ in 0..30 {
        let p = scene.get(id).unwrap().position + Vec3::X * speed * dt;
        scene.set_position(id, p);
        step(&mut scene, &mut hook);
    }
    let x = scene.get(id).unwrap().position.x;
    let ps = hook.fluid().unwrap().read_particles().unwrap();
    assert_sane(&level, &ps);
    let ahead: Vec<&ParticleState> = ps
        .iter()
        .filter(|p| p.position.x > x + 0.03 && p.position.x < x + 0.2)
        .collect();
    assert!(ahead.len() > 20);
    ahead.iter().map(|p| p.velocity.x).sum::<f32>() / ahead.len() as f32
}

#[test]
fn dragging_a_collider_through_still_fluid_moves_it() {
    let still = flow_ahead_of_paddle(0.0);
    let dragged = flow_ahead_of_paddle(0.6);
    eprintln!("flow ahead of the paddle: still {still:.3} m/s, dragged {dragged:.3} m/s");
    // settled for half a second, the tank still sways at a few cm/s; 5 cm/s
    // is under a tenth of the paddle's speed, and 0.1 m/s (a sixth of it)
    // is what the water it shoves must reach
    assert!(still.abs() < 0.05, "still paddle, fluid moving at {still}");
    assert!(
        dragged > 0.1,
        "dragged paddle moved the fluid at only {dragged} m/s"
    );
}

/// Mean distance from the vertical axis through the block's centre of the
/// particles that started within `radius` of it, after 20 frames.
fn radial_spread(strength: f32) -> (f32, f32) {
    let g = gpu();
    let level = tank();
    let scene = Scene::from_level(&Level {
        entities: vec![],
        ..level.clone()
    });
    // followed by index: the fluid keeps its count and slots
    let options = FluidOptions {
        fixed_count: true,
        ..Default::default()
    };
    let mut fluid = build_fluid(&g.device, &g.queue, &level, &scene, options).unwrap();
    frames(&mut fluid, 20);
    let axis = Vec3::new(0.8, 0.0, 0.2);
    let radial = |p: Vec3| ((p - axis) * Vec3::new(1.0, 0.0, 1.0)).length();
    let radius = 0.12;
    let before = fluid.read_particles().unwrap();
    let tracked: Vec<usize> = (0..before.len())
        .filter(|&i| radial(before[i].position) < radius)
        .collect();
    let mean = |ps: &[ParticleState]| {
        tracked.iter().map(|&i| radial(ps[i].position)).sum::<f32>() / tracked.len() as f32
    };
    fluid
        .set_pointer(Some(Pointer {
            origin: axis + Vec3::Y,
            direction: -Vec3::Y,
            radius,
            strength,
        }))
        .unwrap();
    frames(&mut fluid, 20);
    let after = fluid.read_particles().unwrap();
    assert_sane(&level, &after);
    (mean(&before), mean(&after))
}

#[test]
fn push_moves_fluid_away_from_the_ray_and_pull_towards_it() {
    // push spreads the tube's water outward freely; pull can only gather
    // it as far as incompressibility lets (the water drawn in must rise),
    // so the same strength moves the mean distance about half as much
    let (b, a) = radial_spread(60.0);
    assert!(a > b + 0.01, "push: mean distance {b} -> {a}");
    let (b, a) = radial_spread(-60.0);
    assert!(a < b - 0.005, "pull: mean distance {b} -> {a}");
}

#[test]
fn headless_stats_and_exports_agree_with_the_particles() {
    let g = gpu();
    let level = tank();
    let scene = Scene::from_level(&level);
    let mut fluid =
        build_fluid(&g.device, &g.queue, &level, &scene, FluidOptions::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("onde-headless-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stats = dir.join("stats.jsonl");
    std::fs::create_dir_all(&dir).unwrap();
    let opts = HeadlessOptions {
        frames: 20,
        frame_dt: 1.0 / 60.0,
        export_dir: Some(dir.join("ply")),
        export_every: 10,
        stats: Some(stats.clone()),
        fluid: FluidOptions::default(),
    };
    let mut bodies = world(&fluid, &scene);
    let summary =
        run_headless(&g.device, &g.queue, &mut fluid, &mut bodies, &opts, |_| {}).unwrap();
    assert_eq!(summary.exported, 2);
    let text = std::fs::read_to_string(&stats).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 20);
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["frame"].as_u64().unwrap(), i as u64 + 1);
        assert_eq!(l["particles"].as_u64().unwrap() as usize, fluid.len());
        for key in [
            "time",
            "mean_density_error",
            "max_density_error",
            "max_speed",
            "kinetic_energy",
            "ms_per_step",
        ] {
            assert!(l[key].as_f64().unwrap().is_finite(), "{key}");
        }
    }
    let last = &lines[19];
    let ps = fluid.read_particles().unwrap();
    let s = Summary::of(&ps, fluid.derived().mass, 1000.0);
    assert!((last["time"].as_f64().unwrap() - fluid.time()).abs() < 1e-5);
    assert!((last["max_speed"].as_f64().unwrap() - s.max_speed).abs() < 1e-4);
    assert!(
        (last["kinetic_energy"].as_f64().unwrap() - s.kinetic_energy).abs()
            < 1e-4 * s.kinetic_energy.max(1e-9)
    );
    let (exported, time) = read_ply(std::io::BufReader::new(
        std::fs::File::open(dir.join("ply/frame_000020.ply")).unwrap(),
    ))
    .unwrap();
    assert_eq!(exported.len(), ps.len());
    assert!((time - fluid.time()).abs() < 1e-6);
    assert_eq!(exported[7].position, ps[7].position);
    assert!(dir.join("ply/frame_000010.ply").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unwritable_export_folder_fails_before_anything_is_written() {
    let g = gpu();
    let level = tank();
    let scene = Scene::from_level(&level);
    let mut fluid =
        build_fluid(&g.device, &g.queue, &level, &scene, FluidOptions::default()).unwrap();
    let stats = std::env::temp_dir().join(format!("onde-stats-{}.jsonl", std::process::id()));
    let opts = HeadlessOptions {
        frames: 5,
        frame_dt: 1.0 / 60.0,
        export_dir: Some("/proc/onde-cannot-write-here".into()),
        export_every: 1,
        stats: Some(stats.clone()),
        fluid: FluidOptions::default(),
    };
    let mut bodies = world(&fluid, &scene);
    let err =
        run_headless(&g.device, &g.queue, &mut fluid, &mut bodies, &opts, |_| {}).unwrap_err();
    assert!(err.to_string().contains("--export-dir"), "{err}");
    assert!(!stats.exists() && !stats.with_extension("jsonl.part").exists());
    assert_eq!(fluid.time(), 0.0, "the fluid ran anyway");
}

/// The fluid drawn offscreen: water-blue where the fluid block projects,
/// as a smooth surface and as spheres; the sky stays above it.
#[test]
fn offscreen_render_shows_the_fluid_where_it_is() {
    use onde_engine::offscreen::{OFFSCREEN_FORMAT, render_game};
    use onde_engine::{Game, Renderer, resolve_level};
    let g = gpu();
    let size = (320, 192);
    for surface in [true, false] {
        let path = resolve_level("dam_break").unwrap();
        let level = load_level(&path).unwrap();
        let centre = (level.fluid_blocks[0].min + level.fluid_blocks[0].max) * 0.5;
        let controls = Controls {
            surface,
            ..Controls::default()
        };
        let mut game = Game::new(level, path, Box::new(SphHook::new(controls)));
        let mut renderer = Renderer::new(&g.device, &g.queue, OFFSCREEN_FORMAT);
        game.attach(&g.device, &g.queue, &mut renderer);
        // one frame: the hook is told the target size before it prepares
        // the surface (it used to follow the size a frame late)
        let img = render_game(&g.device, &g.queue, &mut renderer, &mut game, 1, size).unwrap();
        let p = game.camera.world_to_screen(centre, size.0, size.1).unwrap();
        let c = img.get_pixel(p.x as u32, p.y as u32).0;
        let (r, gr, b) = (c[0] as f32, c[1] as f32, c[2] as f32);
        assert!(
            b > r + 40.0 && b > gr,
            "surface {surface}: fluid at {p} is {c:?}, not water-blue"
        );
        let sky = img.get_pixel(size.0 / 2, 2).0;
        assert!(sky[2] > 150, "sky {sky:?}");
    }
}

#[test]
fn render_pass_time_exists_exactly_with_timestamp_queries() {
    use onde_engine::offscreen::{OFFSCREEN_FORMAT, render_game};
    use onde_engine::{Game, Renderer, resolve_level};
    let g = gpu();
    let path = resolve_level("pool").unwrap();
    let mut game = Game::new(
        load_level(&path).unwrap(),
        path,
        Box::new(SphHook::default()),
    );
    let mut renderer = Renderer::new(&g.device, &g.queue, OFFSCREEN_FORMAT);
    game.attach(&g.device, &g.queue, &mut renderer);
    for _ in 0..3 {
        render_game(&g.device, &g.queue, &mut renderer, &mut game, 1, (128, 64)).unwrap();
        g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    }
    let has = g
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let ms = renderer.gpu_ms();
    assert_eq!(ms.is_some(), has, "render time {ms:?}, timestamps {has}");
    if let Some(ms) = ms {
        assert!(ms.is_finite() && ms > 0.0, "{ms} ms");
    }
}

/// The game of the level in `file` with Onde's fluid, attached to the test
/// device, and its renderer.
fn game_of(file: &Path) -> (onde_engine::Game, onde_engine::Renderer) {
    let g = gpu();
    let mut game = onde_engine::Game::new(
        load_level(file).unwrap(),
        file.to_path_buf(),
        Box::new(SphHook::default()),
    );
    let mut renderer = onde_engine::Renderer::new(
        &g.device,
        &g.queue,
        onde_engine::offscreen::OFFSCREEN_FORMAT,
    );
    game.attach(&g.device, &g.queue, &mut renderer);
    (game, renderer)
}

/// `n` frames of `game`, rendered small.
fn game_frames(game: &mut onde_engine::Game, renderer: &mut onde_engine::Renderer, n: u32) {
    let g = gpu();
    onde_engine::offscreen::render_game(&g.device, &g.queue, renderer, game, n, (64, 48)).unwrap();
}

/// Hot reload as the R key does it, through the real hook: an edited file
/// is picked up (a new spacing, a new particle count); a broken one is
/// refused and the same fluid runs on, same time, same particles.
#[test]
fn hot_reload_picks_up_an_edit_and_a_broken_file_keeps_the_fluid() {
    use onde_engine::Game;
    let g = gpu();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tank.ron");
    std::fs::write(&file, TANK).unwrap();
    let (mut game, mut renderer) = game_of(&file);
    game_frames(&mut game, &mut renderer, 3);
    // "N particles · ... · t = T s"
    let status = |game: &Game| game.hook.status().expect("the hook has a fluid");
    let count = |s: &str| s.split(' ').next().unwrap().parse::<usize>().unwrap();
    let before = status(&game);
    // an edit: finer spacing, more particles
    std::fs::write(
        &file,
        TANK.replace("particle_spacing: 0.04", "particle_spacing: 0.03"),
    )
    .unwrap();
    game.switch_to(&file, &g.device, &g.queue).unwrap();
    assert!(game.hook_error.is_none(), "{:?}", game.hook_error);
    let edited = status(&game);
    assert!(count(&edited) > count(&before), "{before} -> {edited}");
    assert!(
        edited.ends_with("t = 0.00 s"),
        "a reload restarts: {edited}"
    );
    game_frames(&mut game, &mut renderer, 2);
    let running = status(&game);
    // a broken file: refused with its position, nothing changes
    std::fs::write(&file, TANK.replace("container:", "container")).unwrap();
    let err = game.switch_to(&file, &g.device, &g.queue).unwrap_err();
    assert!(err.to_string().contains("tank.ron:"), "{err}");
    assert_eq!(status(&game), running, "the running fluid changed");
    game_frames(&mut game, &mut renderer, 1);
    let later = status(&game);
    assert_eq!(count(&later), count(&running));
    assert_ne!(later, running, "the fluid stopped");
}

/// The pour key through the real hook: in interaction mode, F held with the
/// cursor's ray over the tank pours (the status line counts the emitted),
/// in movement mode it does nothing; and a reload with a bad emitter is
/// refused with the file, the emitter and its field named, the same fluid
/// running on.
#[test]
fn the_pour_key_pours_and_a_bad_emitter_on_reload_keeps_the_fluid() {
    use onde_engine::Game;
    use onde_engine::camera::Ray;
    use onde_engine::hook::Mode;
    let g = gpu();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tank.ron");
    std::fs::write(&file, TANK).unwrap();
    let (mut game, mut renderer) = game_of(&file);
    let hook = |game: &Game| {
        game.hook
            .as_any()
            .and_then(|a| a.downcast_ref::<SphHook>())
            .unwrap()
            .fluid()
            .unwrap()
            .read_population()
            .unwrap()
    };
    let start = hook(&game);
    // looking down into the tank from above its middle
    game.interaction.pointer_ray = Some(Ray::new(Vec3::new(0.6, 1.2, 0.2), Vec3::NEG_Y));
    game.interaction.pouring = true;
    game_frames(&mut game, &mut renderer, 20);
    assert_eq!(hook(&game).emitted, 0, "movement mode pours nothing");
    game.interaction.mode = Mode::Interaction;
    game_frames(&mut game, &mut renderer, 30);
    let poured = hook(&game);
    assert!(game.hook_error.is_none(), "{:?}", game.hook_error);
    assert!(poured.emitted > 100, "{start:?} -> {poured:?}");
    assert_eq!(poured.alive, start.alive + poured.emitted - poured.removed);
    let status = game.hook.status().unwrap();
    // the status line's count is a read-back, perhaps a frame behind
    assert!(
        status.contains(" emitted, ") && status.contains(" removed)"),
        "{status}"
    );
    game.interaction.pouring = false;
    game_frames(&mut game, &mut renderer, 5);
    let stopped = hook(&game).emitted;
    game_frames(&mut game, &mut renderer, 10);
    assert_eq!(hook(&game).emitted, stopped, "letting go stops the pour");
    // a reload with an emitter of radius 0: refused, named, nothing changes
    let bad = TANK.replace(
        "    camera:",
        "    emitters: [(position: (0.6, 0.4, 0.2), direction: (0.0, -1.0, 0.0), radius: 0.0, speed: 1.0)],\n    camera:",
    );
    std::fs::write(&file, bad).unwrap();
    let before = hook(&game);
    let err = game
        .switch_to(&file, &g.device, &g.queue)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("tank.ron") && err.contains("emitters[0]") && err.contains("radius"),
        "{err}"
    );
    assert_eq!(hook(&game), before, "the running fluid changed");
    game_frames(&mut game, &mut renderer, 2);
}

/// Surface tension on every shipped level, at water's σ = 0.0728 N/m and
/// ten times that (the drops level: its own 2 N/m), against the same level
/// with none: a simulated second each, sane, with the fastest particle of
/// the run at most 10 % over what the runs without surface tension reach,
/// and the most kinetic energy at most 10 % over theirs plus the surface
/// energy σA of the level's blocks (which rounding them releases). Those are five, σ = 0 to 4e-6 N/m (no
/// force to speak of), whose fastest particles differ by up to 14 % (the
/// canal: 4.60 and 5.24 m/s) from the chaos of the splashes alone.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn surface_tension_explodes_no_shipped_level() {
    for (name, path) in available_levels() {
        let level = load_level(&path).unwrap();
        let own = level.fluid.surface_tension;
        let strong = if own > 0.0 { own } else { 0.728 };
        // (σ, fastest, most kinetic energy)
        let mut runs = Vec::new();
        for sigma in [0.0, 1e-6, 2e-6, 3e-6, 4e-6, 0.0728, strong] {
            let mut level = level.clone();
            level.fluid.surface_tension = sigma;
            if sigma < 0.01 {
                level.fluid.adhesion = 0.0;
            }
            let (mut vmax, mut energy) = (0.0f64, 0.0f64);
            let (summary, fluid) = one_second(&level, |f| {
                vmax = vmax.max(f.summary.max_speed);
                energy = energy.max(f.summary.kinetic_energy);
            });
            assert_sane(&level, &fluid.read_particles().unwrap());
            eprintln!(
                "{name}, σ {sigma} N/m: fastest {vmax:.3} m/s, most kinetic energy {energy:.2} J; {summary}"
            );
            runs.push((sigma, vmax, energy));
        }
        let (controls, tense) = runs.split_at(5);
        let fastest = controls.iter().map(|r| r.1).fold(0.0, f64::max);
        let energy = controls.iter().map(|r| r.2).fold(0.0, f64::max);
        // the blocks' faces: a block's surface energy σA is what rounding
        // it may turn into motion
        let area: f64 = level
            .fluid_blocks
            .iter()
            .map(|b| {
                let d = (b.max - b.min).as_dvec3();
                2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
            })
            .sum();
        for (sigma, v, e) in tense {
            let budget = 1.1 * energy + *sigma as f64 * area;
            assert!(
                *v <= 1.1 * fastest && *e <= budget,
                "{name}, σ {sigma}: {v:.3} m/s and {e:.4} J against {fastest:.3} m/s and {energy:.4} J without (budget {budget:.4} J)"
            );
        }
    }
}
