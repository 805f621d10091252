//! The WCSPH fluid (the seed's solver, `solver: Wcsph`) against physics:
//! conservation, viscosity, settling, a long dam break. Its twin and
//! brute-force comparisons are in `sph_twin.rs`, DFSPH's suite in `dfsph.rs`.

mod common;

use common::wcsph::{dam_break, kinetic_energy, new_fluid, run, small_dam, wcsph_defaults};
use common::{Rng, assert_sane, fit_line, jitter};
use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, FluidParams, Particle, ParticleState};

#[test]
fn count_and_mass_are_conserved() {
    let (params, particles) = small_dam(2000, 17);
    let mut fluid = new_fluid(params, &particles);
    let mass = fluid.derived().mass;
    run(&mut fluid, 200);
    let ps = fluid.read_particles().unwrap();
    assert_eq!(ps.len(), particles.len());
    assert_sane(&params, &ps);
    assert_eq!(fluid.derived().mass, mass);
}

fn free_blob(seed: u64, vel: f32, stiffness: f32) -> (FluidParams, Vec<Particle>) {
    let params = FluidParams {
        gravity: Vec3::ZERO,
        stiffness,
        container: Aabb::new(Vec3::splat(-2.0), Vec3::splat(2.0)),
        ..wcsph_defaults()
    };
    let half = 0.2;
    let mut particles = fill_box(
        Aabb::new(Vec3::splat(-half), Vec3::splat(half)),
        params.particle_spacing,
    );
    jitter(
        &mut particles,
        &mut Rng(seed),
        0.3 * params.particle_spacing,
        vel,
    );
    (params, particles)
}

#[test]
fn momentum_is_conserved_without_gravity_or_walls() {
    let (params, particles) = free_blob(21, 1.0, 400.0);
    let mut fluid = new_fluid(params, &particles);
    let m = fluid.derived().mass;
    let p0: Vec3 = particles.iter().map(|p| p.velocity * m).sum();
    let scale: f32 = particles.iter().map(|p| p.velocity.length() * m).sum();
    run(&mut fluid, 100);
    let ps = fluid.read_particles().unwrap();
    let p1: Vec3 = ps.iter().map(|p| p.velocity * m).sum();
    assert!(
        (p1 - p0).length() < 1e-4 * scale,
        "momentum {p0} -> {p1} (scale {scale})"
    );
    // the blob really moved: pressure and viscosity did act
    let moved = ps
        .iter()
        .zip(&particles)
        .filter(|(a, b)| (a.velocity - b.velocity).length() > 1e-3)
        .count();
    assert!(moved > ps.len() / 2);
}

#[test]
fn viscosity_only_removes_kinetic_energy() {
    // Almost no pressure, so what changes the energy is viscosity: at
    // k = 4 Pa m³/kg a 1 % compression stores 0.05 J/m³ against the jitter's
    // 125 J/m³ of kinetic energy, and the speed cap √k = 2 m/s stays above
    // the fastest particle (0.87 m/s), so the cap removes nothing. The decay
    // against an analytic rate is `viscosity.rs`; this is the sign.
    let (params, particles) = free_blob(23, 1.0, 4.0);
    let params = FluidParams {
        viscosity: 2.0,
        ..params
    };
    let mut fluid = new_fluid(params, &particles);
    let m = fluid.derived().mass;
    let start = fluid.read_particles().unwrap();
    let vmax = start
        .iter()
        .map(|p| p.velocity.length())
        .fold(0.0, f32::max);
    assert!(vmax < 0.5 * fluid.derived().max_speed, "the cap binds");
    let mut last = kinetic_energy(m, &start);
    let first = last;
    for _ in 0..20 {
        run(&mut fluid, 5);
        let e = kinetic_energy(m, &fluid.read_particles().unwrap());
        assert!(
            e <= last * (1.0 + 1e-6),
            "kinetic energy rose: {last} -> {e}"
        );
        last = e;
    }
    assert!(
        last < 0.9 * first,
        "viscosity removed too little: {first} -> {last}"
    );
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn resting_column_settles_without_clumping() {
    let s = 0.02;
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.6, 0.2)),
        viscosity: 1.0,
        ..wcsph_defaults()
    };
    let block = Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.4, 0.2));
    let particles = fill_box(block, s);
    let mut fluid = new_fluid(params, &particles);
    let d = *fluid.derived();
    let steps = (1.5 / d.max_dt).ceil() as u32;
    run(&mut fluid, steps);
    let ps = fluid.read_particles().unwrap();
    assert_sane(&params, &ps);

    // settled: tiny speeds
    let vmax = ps.iter().map(|p| p.velocity.length()).fold(0.0, f32::max);
    assert!(
        vmax < 0.15,
        "still moving at {vmax} m/s (free fall over H gives 2.8)"
    );
    // no clumping: every particle's nearest neighbour stays near a spacing
    // away (the tensile instability pulls pairs to a small fraction of it)
    let nearest: Vec<f32> = ps
        .iter()
        .enumerate()
        .map(|(i, a)| {
            ps.iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, b)| (a.position - b.position).length())
                .fold(f32::MAX, f32::min)
        })
        .collect();
    let closest = nearest.iter().copied().fold(f32::MAX, f32::min);
    let close = nearest.iter().filter(|&&r| r < 0.7 * s).count();
    eprintln!(
        "column: closest pair {closest:.4} m, {close} of {} nearer than 0.7 s",
        ps.len()
    );
    assert!(closest > 0.4 * s, "particles clumped to {closest} m");
    assert!(
        close * 20 < ps.len(),
        "{close} particles have a neighbour nearer than 0.7 s"
    );
    // density error of the bulk (one kernel away from the free surface)
    let top = ps.iter().map(|p| p.position.y).fold(0.0, f32::max);
    let bulk: Vec<&ParticleState> = ps
        .iter()
        .filter(|p| p.position.y < top - 2.0 * d.h)
        .collect();
    let err = bulk
        .iter()
        .map(|p| (p.density - 1000.0).abs() as f64)
        .sum::<f64>()
        / bulk.len() as f64
        / 1000.0;
    eprintln!("column: mean |ρ-ρ0|/ρ0 = {err:.4}, closest {closest:.4} m, vmax {vmax:.4}");
    assert!(err < 0.02, "mean density error {err}");
    // hydrostatics: the pressure of the bulk (one kernel support away from
    // every wall), extrapolated to the floor, is ρ0 g H, with H the height
    // of the same mass at rest density: weight / (ρ0 g area)
    let area = 0.2 * 0.2;
    let height = ps.len() as f32 * d.mass / (1000.0 * area);
    let reach = 2.0 * d.h;
    // averaged over two periods of the column's acoustic mode (4H/c), whose
    // residual ringing would otherwise tilt a single snapshot
    let period = 4.0 * height / d.sound_speed;
    let snapshots = 100;
    let every = ((2.0 * period / d.max_dt) as u32 / snapshots).max(1);
    let mut mean_p = vec![0.0f32; ps.len()];
    for _ in 0..snapshots {
        run(&mut fluid, every);
        for (m, p) in mean_p.iter_mut().zip(fluid.read_particles().unwrap()) {
            *m += p.pressure / snapshots as f32;
        }
    }
    let lower: Vec<(f32, f32)> = ps
        .iter()
        .zip(&mean_p)
        .map(|(p, &mp)| ParticleState { pressure: mp, ..*p })
        .filter(|p| {
            let q = p.position;
            q.y > reach && q.y < 0.6 * height && q.x.min(q.z) > reach && q.x.max(q.z) < 0.2 - reach
        })
        .map(|p| (p.position.y, p.pressure))
        .collect();
    let (slope, bottom) = fit_line(&lower);
    let expected = 1000.0 * 9.81 * height;
    eprintln!(
        "column: bottom pressure {bottom:.1} Pa vs ρ0 g H = {expected:.1} Pa, slope {slope:.1}"
    );
    assert!(
        (bottom - expected).abs() < 0.05 * expected,
        "bottom pressure {bottom} vs {expected}"
    );
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn dam_break_runs_2000_steps() {
    let (params, particles) = dam_break(4000);
    let mut fluid = new_fluid(params, &particles);
    for _ in 0..4 {
        run(&mut fluid, 500);
        assert_sane(&params, &fluid.read_particles().unwrap());
    }
    let ps = fluid.read_particles().unwrap();
    // the front has run along the floor
    let front = ps.iter().map(|p| p.position.x).fold(0.0, f32::max);
    assert!(
        front > 1.2,
        "front only at {front} m after {} s",
        fluid.time()
    );
}

/// `assert_sane` itself: a fluid pinned against the walls (what the box's
/// clamp makes of an explosion) fails it, though nothing is NaN or outside.
#[test]
#[should_panic(expected = "pinned against the container")]
fn a_fluid_pinned_to_the_walls_is_not_sane() {
    let params = wcsph_defaults();
    let c = params.container;
    let ps: Vec<ParticleState> = (0..100)
        .map(|i| ParticleState {
            position: Vec3::new(if i % 2 == 0 { c.min.x } else { c.max.x }, 0.5, 0.4),
            velocity: Vec3::ZERO,
            density: 1000.0,
            pressure: 0.0,
        })
        .collect();
    assert_sane(&params, &ps);
}
