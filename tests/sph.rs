//! The WCSPH fluid (the seed's solver, `solver: Wcsph`) against its CPU
//! twin, brute force and physics. DFSPH has its own suite in `dfsph.rs`.

mod common;

use common::{Rng, assert_each_matches, assert_field_matches, assert_sane, gpu, jitter};
use glam::Vec3;
use onde_sph::cpu::{self, CpuFluid};
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Fluid, FluidParams, Particle, ParticleState, Solver};

/// The defaults, with the seed's weakly compressible solver.
fn wcsph_defaults() -> FluidParams {
    FluidParams {
        solver: Solver::Wcsph,
        ..FluidParams::default()
    }
}

fn dam_break(n: usize) -> (FluidParams, Vec<Particle>) {
    let (params, particles) = onde_sph::setup::dam_break(n);
    (
        FluidParams {
            solver: Solver::Wcsph,
            ..params
        },
        particles,
    )
}

fn new_fluid(params: FluidParams, particles: &[Particle]) -> Fluid {
    let g = gpu();
    Fluid::new(&g.device, &g.queue, params, particles).unwrap()
}

/// `steps` frames of one full-length sub-step each.
fn run(fluid: &mut Fluid, steps: u32) {
    let g = gpu();
    let dt = fluid.derived().max_dt;
    for chunk in 0..steps.div_ceil(32) {
        let mut enc = g.device.create_command_encoder(&Default::default());
        for _ in 0..32.min(steps - chunk * 32) {
            fluid.step(&mut enc, dt);
        }
        g.queue.submit([enc.finish()]);
    }
}

fn kinetic_energy(mass: f32, ps: &[ParticleState]) -> f64 {
    ps.iter()
        .map(|p| 0.5 * mass as f64 * p.velocity.length_squared() as f64)
        .sum()
}

fn mean_density(ps: &[ParticleState]) -> f64 {
    ps.iter().map(|p| p.density as f64).sum::<f64>() / ps.len() as f64
}

fn centre_of_mass(ps: &[ParticleState]) -> Vec3 {
    ps.iter().map(|p| p.position).sum::<Vec3>() / ps.len() as f32
}

fn small_dam(n: usize, seed: u64) -> (FluidParams, Vec<Particle>) {
    let (params, mut particles) = dam_break(n);
    jitter(
        &mut particles,
        &mut Rng(seed),
        0.2 * params.particle_spacing,
        0.5,
    );
    (params, particles)
}

#[test]
fn one_step_matches_cpu_twin_stage_by_stage() {
    let (params, particles) = small_dam(3000, 7);
    let mut gpu_fluid = new_fluid(params, &particles);
    let mut cpu_fluid = CpuFluid::new(params, &particles).unwrap();
    run(&mut gpu_fluid, 1);
    cpu_fluid.step(cpu_fluid.derived().max_dt);
    let g = gpu_fluid.read_debug().unwrap();
    let c = &cpu_fluid.stages;
    // hash, sort and ranges are exact
    assert_eq!(g.keys, c.keys, "sorted keys");
    assert_eq!(g.order, c.order, "sorted order");
    assert_eq!(g.cell_start, c.cell_start, "cell starts");
    // density: relative 1e-5; acceleration: 1e-4 of the largest
    for (i, (gs, cs)) in g.sorted_state.iter().zip(&c.sorted_state).enumerate() {
        assert!(
            (gs[0] - cs[0]).abs() <= 1e-5 * cs[0],
            "density {i}: {} vs {}",
            gs[0],
            cs[0]
        );
        assert!(
            (gs[1] - cs[1]).abs() <= 1e-5 * cs[0] * params.stiffness,
            "pressure {i}"
        );
    }
    assert_field_matches("accel", &g.sorted_accel, &c.sorted_accel, 1e-4);
    let gp = gpu_fluid.read_particles().unwrap();
    for (i, (a, b)) in gp.iter().zip(cpu_fluid.particles()).enumerate() {
        assert!((a.position - b.position).length() < 1e-6, "position {i}");
        assert!((a.velocity - b.velocity).length() < 1e-4, "velocity {i}");
    }
}

/// Each force term against the twin on its own scale: pressure alone (no
/// viscosity, no gravity), then viscosity alone (the least stiffness the
/// parameters allow, no gravity). Every particle's acceleration within
/// 0.1 % of the twin's (plus 1e-6 of the largest, for near-cancelling
/// sums): float sums in another order differ by ~1e-6 relative, so a 1 %
/// error in either term, in the WGSL alone, fails.
#[test]
fn each_force_term_matches_the_twin_on_its_own_scale() {
    let (base, particles) = small_dam(3000, 7);
    let configs = [
        (
            "pressure",
            FluidParams {
                viscosity: 0.0,
                gravity: Vec3::ZERO,
                ..base
            },
        ),
        (
            "viscosity",
            FluidParams {
                stiffness: 1e-3,
                viscosity: 2.0,
                gravity: Vec3::ZERO,
                ..base
            },
        ),
    ];
    for (what, params) in configs {
        let mut gpu_fluid = new_fluid(params, &particles);
        let mut cpu_fluid = CpuFluid::new(params, &particles).unwrap();
        run(&mut gpu_fluid, 1);
        cpu_fluid.step(cpu_fluid.derived().max_dt);
        let g = gpu_fluid.read_debug().unwrap();
        assert_each_matches(
            what,
            &g.sorted_accel,
            &cpu_fluid.stages.sorted_accel,
            1e-3,
            1e-6,
        );
    }
}

#[test]
fn hundred_steps_keep_cpu_and_gpu_aggregates_together() {
    let (params, particles) = small_dam(3000, 11);
    let mut gpu_fluid = new_fluid(params, &particles);
    let mut cpu_fluid = CpuFluid::new(params, &particles).unwrap();
    run(&mut gpu_fluid, 100);
    for _ in 0..100 {
        cpu_fluid.step(cpu_fluid.derived().max_dt);
    }
    let g = gpu_fluid.read_particles().unwrap();
    let c = cpu_fluid.particles();
    let m = gpu_fluid.derived().mass;
    let (rg, rc) = (mean_density(&g), mean_density(&c));
    assert!((rg - rc).abs() < 1e-3 * rc, "mean density {rg} vs {rc}");
    let (kg, kc) = (kinetic_energy(m, &g), kinetic_energy(m, &c));
    assert!((kg - kc).abs() < 0.02 * kc, "kinetic energy {kg} vs {kc}");
    let (cg, cc) = (centre_of_mass(&g), centre_of_mass(&c));
    assert!((cg - cc).length() < 1e-3, "centre of mass {cg} vs {cc}");
}

#[test]
fn gpu_density_equals_brute_force_sum() {
    let (params, mut particles) = small_dam(1500, 3);
    jitter(&mut particles, &mut Rng(5), params.particle_spacing, 0.0);
    for p in &mut particles {
        p.position = p.position.clamp(params.container.min, params.container.max);
    }
    let mut fluid = new_fluid(params, &particles);
    run(&mut fluid, 1);
    let dbg = fluid.read_debug().unwrap();
    let d = *fluid.derived();
    let sp = onde_sph::gpu_types::SimParams::new(&params, &d, particles.len() as u32, 0, None);
    for (slot, &id) in dbg.order.iter().enumerate().step_by(7) {
        let p = particles[id as usize].position;
        let sum: f32 = particles
            .iter()
            .map(|q| onde_sph::kernel::w((p - q.position).length(), d.h))
            .sum();
        let expected = d.mass * sum + params.rest_density * cpu::wall_density_fraction(&sp, &[], p);
        let got = dbg.sorted_state[slot][0];
        assert!(
            (got - expected).abs() < 1e-4 * expected,
            "particle {id}: {got} vs {expected}"
        );
    }
}

#[test]
fn neighbour_sets_equal_brute_force() {
    let (params, mut particles) = small_dam(2000, 9);
    jitter(
        &mut particles,
        &mut Rng(13),
        3.0 * params.particle_spacing,
        0.0,
    );
    for p in &mut particles {
        p.position = p.position.clamp(params.container.min, params.container.max);
    }
    let d = params.derive().unwrap();
    let sp = onde_sph::gpu_types::SimParams::new(&params, &d, particles.len() as u32, 0, None);
    let pos: Vec<glam::Vec4> = particles.iter().map(|p| p.position.extend(0.0)).collect();
    let (keys, order) = cpu::sort_pairs(&cpu::hash(&sp, &pos));
    let start = cpu::ranges(&keys, d.num_cells());
    let sorted: Vec<glam::Vec4> = order.iter().map(|&i| pos[i as usize]).collect();
    let grid = cpu::Grid {
        sp: &sp,
        start: &start,
        pos: &sorted,
    };
    // and the GPU builds exactly these ranges
    let mut fluid = new_fluid(params, &particles);
    run(&mut fluid, 1);
    let dbg = fluid.read_debug().unwrap();
    assert_eq!(dbg.cell_start, start);
    for i in (0..sorted.len()).step_by(5) {
        let p = sorted[i].truncate();
        let mut found = Vec::new();
        grid.for_neighbours(p, |j| {
            if (p - sorted[j].truncate()).length() < 2.0 * d.h {
                found.push(order[j]);
            }
        });
        found.sort();
        let mut brute: Vec<u32> = (0..pos.len() as u32)
            .filter(|&j| (p - pos[j as usize].truncate()).length() < 2.0 * d.h)
            .collect();
        brute.sort();
        assert_eq!(found, brute, "neighbours of sorted slot {i}");
    }
}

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
    // almost no pressure: what changes the energy is viscosity
    let (params, particles) = free_blob(23, 1.0, 1e-3);
    let params = FluidParams {
        viscosity: 2.0,
        ..params
    };
    let mut fluid = new_fluid(params, &particles);
    let m = fluid.derived().mass;
    let mut last = kinetic_energy(m, &fluid.read_particles().unwrap());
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
    let n = lower.len() as f32;
    let (my, mp) = lower
        .iter()
        .fold((0.0, 0.0), |(a, b), (y, p)| (a + y / n, b + p / n));
    let slope = lower.iter().map(|(y, p)| (y - my) * (p - mp)).sum::<f32>()
        / lower.iter().map(|(y, _)| (y - my) * (y - my)).sum::<f32>();
    let bottom = mp - slope * my;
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

/// The twin against the GPU in everything a game frame brings: a moving,
/// rotated box and a moving sphere, the pointer, external forces, bouncy
/// walls (restitution 0.5) and a frame of several sub-steps (so the
/// colliders move within it, `substep_alpha` < 1). Three sub-steps of a
/// jittered dam keep the two within float round-off of each other; no
/// particle ends inside a collider.
#[test]
fn a_game_frame_matches_the_twin_and_nothing_enters_a_collider() {
    use glam::Quat;
    use onde_sph::{Collider, ColliderShape, Pointer};
    let (base, mut particles) = small_dam(3000, 19);
    let params = FluidParams {
        restitution: 0.5,
        friction: 0.3,
        ..base
    };
    let d = params.derive().unwrap();
    let dt = 2.5 * d.max_dt; // three sub-steps
    let moving = |shape, from: Vec3, to: Vec3, rotation| Collider {
        shape,
        center: to,
        rotation,
        prev_center: from,
        velocity: (to - from) / dt,
    };
    let colliders = [
        moving(
            ColliderShape::Box {
                half_extents: Vec3::new(0.08, 0.2, 0.3),
            },
            Vec3::new(0.55, 0.2, 0.4),
            Vec3::new(0.6, 0.2, 0.4),
            Quat::from_rotation_y(0.4),
        ),
        moving(
            ColliderShape::Sphere { radius: 0.12 },
            Vec3::new(0.3, 0.5, 0.3),
            Vec3::new(0.3, 0.45, 0.35),
            Quat::IDENTITY,
        ),
    ];
    // as a level starts: nobody inside a collider where it begins (a
    // particle deep inside has two nearest faces, and round-off picks one)
    let at_start: Vec<Collider> = colliders
        .iter()
        .map(|c| Collider::fixed(c.shape, c.prev_center, c.rotation))
        .collect();
    onde_sph::setup::remove_inside(&mut particles, &at_start, 0.5 * params.particle_spacing);
    let pointer = Some(Pointer {
        origin: Vec3::new(0.2, 1.5, 0.4),
        direction: -Vec3::Y,
        radius: 0.15,
        strength: 60.0,
    });
    let forces: Vec<Vec3> = (0..particles.len())
        .map(|i| Vec3::new(((i % 7) as f32 - 3.0) * 1e-4, 0.0, 0.0))
        .collect();
    let mut gpu_fluid = new_fluid(params, &particles);
    let mut cpu_fluid = CpuFluid::new(params, &particles).unwrap();
    gpu_fluid.set_colliders(&colliders).unwrap();
    cpu_fluid.set_colliders(&colliders).unwrap();
    gpu_fluid.set_pointer(pointer).unwrap();
    cpu_fluid.set_pointer(pointer).unwrap();
    gpu_fluid.set_external_forces(&forces).unwrap();
    cpu_fluid.set_external_forces(&forces).unwrap();
    let g = gpu();
    let mut enc = g.device.create_command_encoder(&Default::default());
    let report = gpu_fluid.step(&mut enc, dt);
    g.queue.submit([enc.finish()]);
    assert_eq!(report.substeps, 3);
    assert_eq!(cpu_fluid.step(dt), 3);
    let gp = gpu_fluid.read_particles().unwrap();
    let cp = cpu_fluid.particles();
    let v_scale = cp.iter().map(|p| p.velocity.length()).fold(0.0, f32::max);
    for (i, (a, b)) in gp.iter().zip(&cp).enumerate() {
        assert!(
            (a.position - b.position).length() < 1e-5,
            "position {i}: GPU {} vs CPU {}",
            a.position,
            b.position
        );
        assert!(
            (a.velocity - b.velocity).length() <= 1e-3 * v_scale,
            "velocity {i}: GPU {} vs CPU {}",
            a.velocity,
            b.velocity
        );
    }
    // no penetration: every particle outside both colliders, as they
    // stand at the frame's end
    let sp = onde_sph::gpu_types::SimParams {
        substep_alpha: 1.0,
        ..bytemuck::Zeroable::zeroed()
    };
    for c in &colliders {
        let gc = onde_sph::gpu_types::GpuCollider::from(c);
        for (i, p) in gp.iter().enumerate() {
            let depth = cpu::collider_surface(&sp, &gc, p.position).0;
            assert!(depth > -1e-4, "particle {i} is {depth} m inside a collider");
        }
    }
    assert_sane(&params, &gp);
}
