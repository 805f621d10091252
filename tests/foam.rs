//! Foam, spray and bubbles (diffuse particles): the GPU passes against
//! their CPU twin, a dam break that makes them where its front hits the
//! wall, a resting pool that keeps none, and the cap on their number.

mod common;

use common::{frame, gpu, serial};
use glam::{Vec3, Vec4};
use onde_sph::cpu::foam::{FoamFluid, advect, spawn};
use onde_sph::gpu_types::SimParams;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, DiffuseKind, DiffuseParticle, Fluid, FluidParams, FoamSettings};

/// A column of water 0.3 m wide and 0.7 m tall released against the far
/// wall of a 1.2 m tank: its front reaches √(2 g 0.7) ≈ 3.7 m/s, inside
/// the range where diffuse particles are born (1.4–3.5 m/s).
fn dam_break() -> (FluidParams, Fluid) {
    let s = 0.025;
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(1.2, 0.9, 0.2)),
        ..FluidParams::default()
    };
    let particles = fill_box(Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.7, 0.2)), s);
    let g = gpu();
    let fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    (params, fluid)
}

fn live(slots: &[DiffuseParticle]) -> Vec<DiffuseParticle> {
    slots.iter().copied().filter(|d| d.alive()).collect()
}

fn v4(p: Vec3, w: f32) -> Vec4 {
    p.extend(w)
}

/// One foam frame on the GPU against the fluid its last sub-step left,
/// and the same on the twin from the same state: the living advected slot
/// by slot, the newborn (whose slots the GPU hands out in any order)
/// compared as a set, and the ring's head the same.
#[test]
fn foam_passes_match_the_cpu_twin() {
    let _serial = serial();
    let g = gpu();
    let (params, mut fluid) = dam_break();
    fluid.set_foam(Some(FoamSettings::default())).unwrap();
    // until the front has hit the far wall and diffuse particles live
    while fluid.time() < 0.5 {
        frame(&mut fluid, 1.0 / 60.0);
    }
    let (before, head) = fluid.read_foam().unwrap().unwrap();
    assert!(
        live(&before).len() > 50,
        "too few diffuse particles to compare"
    );
    let debug = fluid.read_debug().unwrap();
    let mut enc = g.device.create_command_encoder(&Default::default());
    let fp = fluid.encode_foam(&mut enc, 1.0 / 60.0).unwrap();
    g.queue.submit([enc.finish()]);
    let (after, head_after) = fluid.read_foam().unwrap().unwrap();

    let sp = SimParams::new(&params, fluid.derived(), fluid.len() as u32, 0, 0, None);
    let sorted_pos: Vec<Vec4> = debug.sorted_pos.iter().map(|p| Vec4::from(*p)).collect();
    let sorted_vel: Vec<Vec4> = debug.sorted_vel.iter().map(|v| Vec4::from(*v)).collect();
    let f = FoamFluid {
        sp: &sp,
        cell_start: &debug.cell_start,
        sorted_pos: &sorted_pos,
        sorted_vel: &sorted_vel,
    };
    let born: Vec<(Vec4, Vec4)> = (0..fluid.len()).flat_map(|i| spawn(&f, &fp, i)).collect();
    assert_eq!(
        head_after.wrapping_sub(head) as usize,
        born.len(),
        "the GPU and the twin give birth to different numbers"
    );
    let capacity = fp.capacity;
    let newborn_slot = |s: u32| (s.wrapping_sub(head) % capacity) < born.len() as u32;
    let scale = 1e-4 * (1.0 + f.sorted_vel.iter().map(|v| v.length()).fold(0.0, f32::max));
    let mut compared = 0;
    for (s, (b, a)) in before.iter().zip(&after).enumerate() {
        if newborn_slot(s as u32) || !b.alive() {
            continue;
        }
        let kind = match b.kind {
            DiffuseKind::Spray => 0.0,
            DiffuseKind::Foam => 1.0,
            DiffuseKind::Bubble => 2.0,
        };
        let (p, v) = advect(&f, &fp, v4(b.position, b.life), v4(b.velocity, kind));
        assert!(
            (p.truncate() - a.position).length() < scale && (p.w - a.life).abs() < 1e-5,
            "slot {s}: GPU {a:?}, twin {p:?}"
        );
        assert!(
            (v.truncate() - a.velocity).length() < 10.0 * scale,
            "slot {s}: GPU velocity {:?}, twin {:?}",
            a.velocity,
            v.truncate()
        );
        compared += 1;
    }
    // the newborn as sets: sorted by position
    let key = |p: Vec3| (p.x * 1e4).round() as i64 * 1_000_000_000 + (p.y * 1e4).round() as i64;
    let mut gpu_born: Vec<DiffuseParticle> = (0..born.len() as u32)
        .map(|k| after[(head.wrapping_add(k) % capacity) as usize])
        .collect();
    let mut twin_born = born.clone();
    gpu_born.sort_by_key(|d| key(d.position));
    twin_born.sort_by_key(|(p, _)| key(p.truncate()));
    for (a, (p, v)) in gpu_born.iter().zip(&twin_born) {
        assert!(
            (a.position - p.truncate()).length() < scale
                && (a.life - p.w).abs() < 1e-5
                && (a.velocity - v.truncate()).length() < scale,
            "newborn differ: GPU {a:?}, twin {p:?} {v:?}"
        );
    }
    eprintln!(
        "{compared} advected and {} newborn diffuse particles agree with the twin",
        born.len()
    );
    // the comparison above holds for every live slot; this only makes sure
    // there were enough of them (the same floor as before the frame) that a
    // kind's path was not skipped
    assert!(compared > 50, "only {compared} diffuse particles compared");
}

/// The dam break's front makes spray and foam where it hits the far wall
/// (the right half of the tank) and not in the column still standing; a
/// resting pool, settled, makes none, and whatever was born in its first
/// moments dies within the lifetime.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn a_dam_break_foams_where_it_hits_and_a_resting_pool_does_not() {
    let _serial = serial();
    let (_, mut fluid) = dam_break();
    fluid.set_foam(Some(FoamSettings::default())).unwrap();
    let mut right = 0;
    let mut left = 0;
    let mut most = 0;
    while fluid.time() < 0.9 {
        frame(&mut fluid, 1.0 / 60.0);
        let (slots, _) = fluid.read_foam().unwrap().unwrap();
        let alive = live(&slots);
        most = most.max(alive.len());
        for d in &alive {
            assert!(d.position.is_finite() && d.velocity.is_finite());
            if d.position.x > 0.6 {
                right += 1;
            } else {
                left += 1;
            }
        }
    }
    eprintln!(
        "dam break: at most {most} diffuse particles alive; {right} particle-frames right, {left} left"
    );
    // at 40 births per second per unit of potential, each of the surge's
    // several hundred particles over the kinetic threshold gives one or more
    // a frame: a hundred alive is a small fraction of what a working spawn
    // makes, and a spawn whose potentials never pass the threshold makes 0
    assert!(
        most > 100,
        "the dam break made only {most} diffuse particles"
    );
    assert!(
        right > left,
        "more foam away from the impact ({left}) than at it ({right})"
    );

    // a resting pool
    let g = gpu();
    let s = 0.025;
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.5, 0.4, 0.2)),
        ..FluidParams::default()
    };
    let particles = fill_box(Aabb::new(Vec3::ZERO, Vec3::new(0.5, 0.15, 0.2)), s);
    let mut pool = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let settings = FoamSettings::default();
    pool.set_foam(Some(settings)).unwrap();
    let mut born_late = 0;
    let mut last_head = 0;
    while pool.time() < 1.0 + settings.lifetime as f64 {
        frame(&mut pool, 1.0 / 60.0);
        let (slots, head) = pool.read_foam().unwrap().unwrap();
        if pool.time() > 1.0 {
            born_late += head - last_head;
        }
        last_head = head;
        if pool.time() > 1.0 + settings.lifetime as f64 - 0.02 {
            let alive = live(&slots).len();
            assert_eq!(
                alive, 0,
                "{alive} diffuse particles outlive the lifetime in a resting pool"
            );
        }
    }
    assert_eq!(
        born_late, 0,
        "a settled pool gave birth to {born_late} diffuse particles"
    );
}

/// The ring holds at most `capacity`: a dam break with a tiny ring keeps
/// the newest and never more.
#[test]
fn diffuse_particles_are_capped() {
    let _serial = serial();
    let (_, mut fluid) = dam_break();
    let settings = FoamSettings {
        capacity: 64,
        ..FoamSettings::default()
    };
    fluid.set_foam(Some(settings)).unwrap();
    let mut ever = 0;
    // until the ring has wrapped twice (or the surge is over)
    while fluid.time() < 0.6 && ever <= 2 * 64 {
        frame(&mut fluid, 1.0 / 60.0);
        let (slots, head) = fluid.read_foam().unwrap().unwrap();
        assert_eq!(slots.len(), 64);
        ever = head;
    }
    assert!(ever > 64, "only {ever} born: the cap was never tested");
    let bad = FoamSettings {
        capacity: 0,
        ..FoamSettings::default()
    };
    let e = fluid.set_foam(Some(bad)).unwrap_err().to_string();
    assert!(e.contains("foam.capacity"), "{e}");
}
