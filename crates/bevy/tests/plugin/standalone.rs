//! The plugin's fluid is the standalone engine's: on the dam break, the
//! same particle count, the same relaxed start, and the same compression
//! over the first second, against `onde_engine::fluid::build_fluid` stepped
//! by hand on its own device.

use crate::common;

use bevy::prelude::*;
use common::{Args, frame, ready};
use onde_bevy::prelude::*;
use onde_engine::fluid::{FluidOptions, build_fluid};
use onde_engine::{Scene, load_level};
use onde_sph::export::Summary;

const FRAMES: usize = 60;

/// Mean compression per frame of the standalone engine, and its count and
/// starting centre of mass.
fn standalone() -> (usize, Vec3, Vec<f32>) {
    let level = load_level(onde_engine::level::builtin_path("dam_break")).unwrap();
    let scene = Scene::from_level(&level);
    let gpu = onde_sph::device::headless().expect("no adapter");
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut fluid = build_fluid(device, queue, &level, &scene, FluidOptions::default()).unwrap();
    let mass = fluid.derived().mass;
    let rest = fluid.params().rest_density;
    let com = |ps: &[onde_sph::ParticleState]| {
        let s: onde_glam::Vec3 = ps.iter().map(|p| p.position).sum();
        Vec3::from_array((s / ps.len() as f32).to_array())
    };
    let start = com(&fluid.read_particles().unwrap());
    let mut compression = Vec::new();
    for _ in 0..FRAMES {
        let mut encoder = device.create_command_encoder(&Default::default());
        fluid.step(&mut encoder, common::FRAME);
        queue.submit([encoder.finish()]);
        fluid.fetch_timings();
        let ps = fluid.read_particles().unwrap();
        compression.push(Summary::of(&ps, mass, rest).mean_density_error as f32);
    }
    (fluid.len(), start, compression)
}

#[test]
fn the_plugins_fluid_is_the_engines() {
    let (count, start, engine) = standalone();
    // no camera: the fluid alone
    let mut app = common::app(&Args {
        frames: Some(u32::MAX),
        ..Args::default()
    });
    app.add_systems(
        Startup,
        |mut commands: Commands, assets: Res<AssetServer>| {
            commands.spawn(LevelScene(assets.load("dam_break.ron")));
        },
    );
    let mut app = ready(app);
    let mut plugin = Vec::new();
    let mut first = None;
    let mut last_time = 0.0;
    for _ in 0..(FRAMES + 200) {
        frame(&mut app);
        let s = app.world().resource::<FluidStats>().clone();
        assert!(s.error.is_none(), "{:?}", s.error);
        if !s.running || s.center_of_mass == Vec3::ZERO || s.time == last_time {
            continue;
        }
        last_time = s.time;
        first.get_or_insert((s.particles, s.center_of_mass));
        plugin.push(s.mean_compression);
        if s.time >= 1.0 {
            break;
        }
    }
    let (n, com) = first.expect("the plugin's fluid never reported");
    assert_eq!(n, count, "particle counts differ");
    eprintln!("start: plugin {com:?}, engine {start:?}");
    // the first read-back is of the first frame, a sixtieth of a second on
    assert!(
        (com - start).length() < 2e-3,
        "the relaxed starts differ: {com:?} vs {start:?}"
    );
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let (a, b) = (mean(&plugin), mean(&engine));
    eprintln!(
        "mean compression over the first second: plugin {:.4} %, engine {:.4} % ({} and {} frames)",
        100.0 * a,
        100.0 * b,
        plugin.len(),
        engine.len()
    );
    assert!(
        plugin.len() >= FRAMES - 5,
        "{} frames reported",
        plugin.len()
    );
    // the engine's own tests hold the dam break's mean compression under
    // 1 %; the two runs must agree to a tenth of that
    assert!(a < 0.01 && b < 0.01, "compression {a} / {b}");
    assert!((a - b).abs() < 1e-3, "compression {a} vs {b}");
}
