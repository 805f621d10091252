//! The dam break example, headless: the water is drawn inside the tank
//! (against the same view with the water hidden) and nowhere else, with
//! and without HDR and MSAA, and the column falls.

use crate::common;

use bevy::prelude::*;
use common::{Args, FlyCamera, frame, ready, screenshot};
use onde_bevy::prelude::*;

fn app(args: &Args) -> App {
    let mut app = common::app(args);
    app.add_systems(Startup, common::dam_break_scene);
    ready(app)
}

/// The container's corners on the screen: the rectangle around them.
fn tank_on_screen(app: &mut App) -> (Vec2, Vec2) {
    let (lo, hi) = {
        let mut q = app.world_mut().query::<&FluidVolume>();
        q.single(app.world()).expect("one volume").container()
    };
    let mut q = app
        .world_mut()
        .query_filtered::<(&Camera, &GlobalTransform), With<FlyCamera>>();
    let (camera, transform) = q.single(app.world()).unwrap();
    let (mut min, mut max) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
    for i in 0..8 {
        let p = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let s = camera.world_to_viewport(transform, p).unwrap();
        min = min.min(s);
        max = max.max(s);
    }
    (min, max)
}

/// Per pixel, whether the two images differ by more than 10/255 in a
/// channel.
fn differs(a: &Image, b: &Image) -> Vec<bool> {
    let (a, b) = (a.data.as_ref().unwrap(), b.data.as_ref().unwrap());
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .map(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 10))
        .collect()
}

fn check(args: Args, frames: u32) {
    let mut app = app(&args);
    let mut first_com = None;
    for _ in 0..frames {
        frame(&mut app);
        let stats = app.world().resource::<FluidStats>();
        assert!(stats.error.is_none(), "{:?}", stats.error);
        if stats.center_of_mass != Vec3::ZERO {
            first_com.get_or_insert(stats.center_of_mass);
        }
    }
    let water = screenshot(&mut app);
    app.world_mut().resource_mut::<WaterSettings>().look = WaterLook::Hidden;
    let empty = screenshot(&mut app);
    let stats = app.world().resource::<FluidStats>().clone();
    let (lo, hi) = tank_on_screen(&mut app);
    let d = differs(&water, &empty);
    let (w, h) = (args.width as usize, args.height as usize);
    let (mut inside, mut inside_n, mut outside) = (0usize, 0usize, 0usize);
    for y in 0..h {
        for x in 0..w {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let within = p.cmpge(lo - 12.0).all() && p.cmple(hi + 12.0).all();
            if within {
                inside_n += 1;
                inside += d[y * w + x] as usize;
            } else {
                outside += d[y * w + x] as usize;
            }
        }
    }
    let share = inside as f32 / inside_n.max(1) as f32;
    eprintln!(
        "hdr {} msaa {}: water on {:.1} % of the tank's rectangle, {outside} pixels outside; \
         centre of mass {:?} -> {:?}",
        args.hdr,
        args.msaa,
        100.0 * share,
        first_com,
        stats.center_of_mass
    );
    assert!(
        share > 0.15,
        "the water covers {share} of the tank's rectangle"
    );
    assert_eq!(outside, 0, "pixels changed outside the tank");
    let start = first_com.expect("no density read-back arrived");
    assert!(
        stats.center_of_mass.y < start.y - 0.05,
        "the column did not fall: {start:?} -> {:?}",
        stats.center_of_mass
    );
    assert!(stats.particles > 3000 && stats.running);
}

/// One test: two Bevy apps in one process run one after the other.
#[test]
fn the_water_is_drawn_in_the_tank_and_the_column_falls() {
    check(
        Args {
            frames: Some(u32::MAX),
            width: 480,
            height: 270,
            ..Args::default()
        },
        90,
    );
    // HDR and MSAA: another target format, a multisampled depth
    check(
        Args {
            frames: Some(u32::MAX),
            width: 480,
            height: 270,
            hdr: true,
            msaa: 4,
            ..Args::default()
        },
        45,
    );
}
