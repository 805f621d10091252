//! The WCSPH GPU passes against their CPU twin and brute force: stage by
//! stage, force term by force term, over a hundred steps; and a game frame
//! with moving colliders, the pointer and external forces for both solvers.

mod common;

use common::wcsph::{centre_of_mass, kinetic_energy, mean_density, new_fluid, run, small_dam};
use common::{Rng, assert_each_matches, assert_field_matches, assert_sane, gpu, jitter};
use glam::Vec3;
use onde_sph::FluidParams;
use onde_sph::cpu::{self, CpuFluid};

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
    assert_density_is_brute_force(&mut fluid, &params, &particles, 7);
}

/// After one step, every `every`-th particle's GPU density (in sorted
/// order) equals the brute-force sum over all particles plus the walls'
/// share, within f32 round-off (1e-4).
fn assert_density_is_brute_force(
    fluid: &mut onde_sph::Fluid,
    params: &FluidParams,
    particles: &[onde_sph::Particle],
    every: usize,
) {
    run(fluid, 1);
    let dbg = fluid.read_debug().unwrap();
    let d = *fluid.derived();
    let sp = onde_sph::gpu_types::SimParams::new(params, &d, particles.len() as u32, 0, 0, None);
    for (slot, &id) in dbg.order.iter().enumerate().step_by(every) {
        let p = particles[id as usize].position;
        let sum: f32 = particles
            .iter()
            .map(|q| onde_sph::kernel::w((p - q.position).length(), d.h))
            .sum();
        let expected = d.mass * sum + params.rest_density * cpu::wall_density_fraction(&sp, &[], p);
        let got = dbg.sorted_state[slot][0];
        assert!(
            (got - expected).abs() < 1e-4 * expected,
            "particle {id} at {p}: {got} vs {expected}"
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
    let sp = onde_sph::gpu_types::SimParams::new(&params, &d, particles.len() as u32, 0, 0, None);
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

/// The twin against the GPU in everything a game frame brings: a moving,
/// rotated box and a moving sphere, the pointer, external forces, bouncy
/// walls (restitution 0.5) and a frame of several sub-steps (so the
/// colliders move within it, `substep_alpha` < 1). Three sub-steps of a
/// jittered dam keep the two within float round-off of each other; no
/// particle ends inside a collider.
#[test]
fn a_game_frame_matches_the_twin_and_nothing_enters_a_collider() {
    game_frame(onde_sph::Solver::Wcsph);
}

/// The same frame with DFSPH: its solves run the same iterations on both
/// sides (the first frame records 16 and both stop at the same error).
#[test]
fn a_dfsph_game_frame_matches_the_twin_and_nothing_enters_a_collider() {
    let _guard = common::serial();
    game_frame(onde_sph::Solver::Dfsph);
}

fn game_frame(solver: onde_sph::Solver) {
    use glam::Quat;
    use onde_sph::{Collider, ColliderShape, Pointer};
    let (base, mut particles) = small_dam(3000, 19);
    let params = FluidParams {
        restitution: 0.5,
        friction: 0.3,
        solver,
        ..base
    };
    // a frame of three sub-steps: the middle of the frame lengths that take
    // three (the bound depends on the frame's length through gravity)
    let probe = CpuFluid::new(params, &particles).unwrap();
    let three: Vec<f32> = (1..4000)
        .map(|k| k as f32 * 1e-5)
        .filter(|&dt| probe.substeps_for(dt).0 == 3)
        .collect();
    let dt = 0.5 * (three[0] + three[three.len() - 1]);
    let moving = |shape, from: Vec3, to: Vec3, rotation| Collider {
        shape,
        center: to,
        rotation,
        prev_center: from,
        velocity: (to - from) / dt,
        // a spin, so the walls' velocity at a point enters the comparison
        angular_velocity: Vec3::new(0.3, 2.0, -0.5),
        coupled: false,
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
    assert_eq!(report.substeps, 3, "{solver:?}");
    assert_eq!(cpu_fluid.step(dt), 3, "{solver:?}");
    let gp = gpu_fluid.read_particles().unwrap();
    let cp = cpu_fluid.particles();
    let v_scale = cp.iter().map(|p| p.velocity.length()).fold(0.0, f32::max);
    for (i, (a, b)) in gp.iter().zip(&cp).enumerate() {
        assert!(
            (a.position - b.position).length() < 1e-5,
            "{solver:?} position {i}: GPU {} vs CPU {}",
            a.position,
            b.position
        );
        assert!(
            (a.velocity - b.velocity).length() <= 1e-3 * v_scale,
            "{solver:?} velocity {i}: GPU {} vs CPU {}",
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

/// The passes over cells dispatch `num_cells + 1` threads; past 65 535
/// workgroups of 64 the dispatch wraps into y. A container of 163³ cells
/// (4.3 M, over the 4 194 240 one row of workgroups holds) with the fluid in
/// its last cells: were the wrapped rows dropped or misindexed, those cells'
/// ranges would stay empty and the density would be the particle's alone.
#[test]
fn density_is_right_in_cells_past_65535_workgroups() {
    let base = FluidParams {
        gravity: Vec3::ZERO,
        ..common::wcsph::wcsph_defaults()
    };
    let h = base.particle_spacing * base.smoothing_ratio;
    let size = 163.0 * 2.0 * h / onde_sph::CELL_REACH as f32;
    let params = FluidParams {
        container: onde_sph::Aabb::new(Vec3::ZERO, Vec3::splat(size)),
        ..base
    };
    let corner = Vec3::splat(size);
    let mut particles = onde_sph::setup::fill_box(
        onde_sph::Aabb::new(corner - Vec3::splat(0.32), corner),
        params.particle_spacing,
    );
    jitter(
        &mut particles,
        &mut Rng(11),
        0.2 * params.particle_spacing,
        0.0,
    );
    for p in &mut particles {
        p.position = p.position.clamp(params.container.min, params.container.max);
    }
    let mut fluid = new_fluid(params, &particles);
    let d = *fluid.derived();
    let threads = d.num_cells() as u64 + 1;
    assert!(
        threads > 65_535 * 64,
        "{threads} cell threads fit one row of workgroups"
    );
    assert_density_is_brute_force(&mut fluid, &params, &particles, 1);
}
