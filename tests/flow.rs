//! Water that comes and goes: emitters, sinks and open faces on the GPU and
//! the CPU backend. The mass balance every frame, the two backends' counts
//! and positions against each other, the emitters' volume rate against
//! π r² v t, and no explosion where an emitter meets water.

mod common;

use common::{frame, gpu};
use glam::Vec3;
use onde_sph::{
    Aabb, Emitter, Face, Fluid, FluidError, FluidParams, OpenFaces, Particle, Population, Sim,
};

const DT: f32 = 1.0 / 60.0;

/// A 0.6 × 0.5 × 0.3 m tank with a pool on its floor, open at +x, a drain
/// box in its far corner, and a tap above the pool.
fn tank(spacing: f32) -> (FluidParams, Vec<Particle>, Vec<Emitter>, Vec<Aabb>) {
    let params = FluidParams {
        particle_spacing: spacing,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.3)),
        viscosity: 0.01,
        max_particles: 6_000,
        open: OpenFaces::new(&[Face::MaxX]),
        ..FluidParams::default()
    };
    let particles =
        onde_sph::setup::fill_box(Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.1, 0.3)), spacing);
    let tap = Emitter {
        position: Vec3::new(0.15, 0.4, 0.15),
        direction: Vec3::NEG_Y,
        radius: 0.04,
        speed: 1.0,
        start: 0.0,
        stop: None,
    };
    let drain = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.06, 0.04, 0.06));
    (params, particles, vec![tap], vec![drain])
}

fn build(sim: Sim, spacing: f32) -> (Fluid, usize) {
    let g = gpu();
    let (params, particles, emitters, sinks) = tank(spacing);
    let mut fluid = Fluid::with_sim(&g.device, &g.queue, params, &particles, sim).unwrap();
    fluid.set_emitters(&emitters).unwrap();
    fluid.set_sinks(&sinks).unwrap();
    (fluid, particles.len())
}

fn balanced(p: Population, initial: usize) -> bool {
    p.alive as i64 == initial as i64 + p.emitted as i64 - p.removed as i64
}

#[test]
fn the_mass_balances_every_frame_on_both_backends() {
    let _serial = common::serial();
    for sim in [Sim::Gpu, Sim::Cpu] {
        let (mut fluid, initial) = build(sim, 0.02);
        assert!(fluid.flows());
        let container = fluid.params().container;
        let mut last = Population::default();
        for f in 0..90 {
            frame(&mut fluid, DT);
            let pop = fluid.read_population().unwrap();
            assert!(
                balanced(pop, initial),
                "{sim:?} frame {f}: {pop:?} from {initial}"
            );
            let particles = fluid.read_particles().unwrap();
            assert_eq!(particles.len(), pop.alive as usize, "{sim:?} frame {f}");
            // what left is gone: none more than a sub-step's travel (a
            // spacing, the speed cap) past the open face
            let s = fluid.params().particle_spacing;
            let outside = particles.iter().filter(|p| {
                p.position.cmplt(container.min).any()
                    || p.position.cmpgt(container.max + Vec3::splat(s)).any()
                    || !p.position.is_finite()
            });
            assert_eq!(outside.count(), 0, "{sim:?} frame {f}");
            last = pop;
        }
        assert!(last.emitted > 500, "{sim:?}: {last:?}");
        assert!(
            last.removed > 50,
            "{sim:?}: the drain and the open face: {last:?}"
        );
        eprintln!("{sim:?}: {last:?} from {initial}");
    }
}

#[test]
fn the_gpu_emits_and_removes_what_the_cpu_does() {
    let _serial = common::serial();
    let (mut g, _) = build(Sim::Gpu, 0.02);
    let (mut c, _) = build(Sim::Cpu, 0.02);
    let mut worst = 0.0f32;
    // a quarter second: past it one particle at a sink's face, a rounding
    // error apart on the two backends, first goes one way on one and the
    // other way on the other (at frame 18 of this scene)
    for f in 0..15 {
        frame(&mut g, DT);
        frame(&mut c, DT);
        let (pg, pc) = (g.read_population().unwrap(), c.read_population().unwrap());
        assert_eq!(pg, pc, "frame {f}");
        // the last grid took the living and the just emitted, not the
        // capacity: the GPU's length (dfsph::sort_args) against the CPU's
        let dims = |fluid: &Fluid| fluid.read_debug().unwrap().sort_dims;
        let (dg, dc) = (dims(&g), dims(&c));
        assert_eq!(
            dg, dc,
            "frame {f}: the grid's slots and the sort's dispatch"
        );
        assert!(
            dg[0] >= pg.alive && dg[0] < g.capacity() as u32,
            "frame {f}: {dg:?}"
        );
        let (a, b) = (g.read_particles().unwrap(), c.read_particles().unwrap());
        // both keep the grid's order, but a particle on a cell's face (a
        // rounding error apart) sorts into a different slot: each GPU
        // particle against its nearest on the CPU
        for x in &a {
            let nearest = b
                .iter()
                .map(|y| (x.position - y.position).length_squared())
                .fold(f32::MAX, f32::min);
            worst = worst.max(nearest.sqrt());
        }
    }
    eprintln!("largest distance to the nearest twin particle: {worst:.2e} m");
    assert!(worst < 1e-3, "{worst}");
}

/// A box 2 m tall, an emitter near its top aimed down, a sink on its floor:
/// nothing blocks the nozzle. Emitted volume over 2 s against π r² v t.
fn emitted_volume(radius: f32, speed: f32) -> (f32, f32) {
    let g = gpu();
    let s = 0.02;
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.4, 1.5, 0.4)),
        viscosity: 0.01,
        max_particles: 8_000,
        ..FluidParams::default()
    };
    let particles = onde_sph::setup::fill_box(Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.04, 0.4)), s);
    let mut fluid = Fluid::with_sim(&g.device, &g.queue, params, &particles, Sim::Cpu).unwrap();
    let tap = Emitter {
        position: Vec3::new(0.2, 1.3, 0.2),
        direction: Vec3::NEG_Y,
        radius,
        speed,
        start: 0.0,
        stop: None,
    };
    fluid.set_emitters(&[tap]).unwrap();
    fluid
        .set_sinks(&[Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.3, 0.4))])
        .unwrap();
    let mut t = 0.0;
    while t < 2.0 {
        t += frame(&mut fluid, DT).simulated;
    }
    let pop = fluid.population();
    (pop.emitted as f32 * s * s * s, tap.volume_rate() * t)
}

#[test]
fn emitters_pour_their_volume_rate() {
    for radius in [0.04, 0.06] {
        for speed in [0.5, 1.5] {
            let (got, want) = emitted_volume(radius, speed);
            let off = got / want - 1.0;
            eprintln!(
                "r {radius} m, v {speed} m/s: {got:.3e} m³ against {want:.3e} ({:+.2} %)",
                100.0 * off
            );
            assert!(off.abs() < 0.05, "r {radius}, v {speed}: {off}");
        }
    }
}

#[test]
fn bad_emitters_sinks_and_capacities_are_refused_by_name() {
    let g = gpu();
    let (params, particles, emitters, sinks) = tank(0.02);
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let tap = emitters[0];
    let cases = [
        (
            "position",
            Emitter {
                position: Vec3::new(2.0, 0.3, 0.1),
                ..tap
            },
        ),
        ("radius", Emitter { radius: 0.0, ..tap }),
        (
            "direction",
            Emitter {
                direction: Vec3::ZERO,
                ..tap
            },
        ),
        ("speed", Emitter { speed: -1.0, ..tap }),
        (
            "stop",
            Emitter {
                stop: Some(-1.0),
                ..tap
            },
        ),
    ];
    for (field, bad) in cases {
        match fluid.set_emitters(&[bad]) {
            Err(FluidError::InvalidEmitter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
        assert!(fluid.emitters().is_empty(), "{field}: nothing changed");
    }
    let outside = Aabb::new(Vec3::splat(5.0), Vec3::splat(6.0));
    assert!(matches!(
        fluid.set_sinks(&[sinks[0], outside]),
        Err(FluidError::InvalidSink { index: 1, .. })
    ));
    assert!(fluid.sinks().is_empty());
    let small = FluidParams {
        max_particles: particles.len() as u32 - 1,
        ..params
    };
    match Fluid::new(&g.device, &g.queue, small, &particles) {
        Err(FluidError::InvalidParameter { name, .. }) => assert_eq!(name, "max_particles"),
        other => panic!("{:?}", other.err()),
    }
    let huge = FluidParams {
        max_particles: u32::MAX,
        ..params
    };
    assert!(matches!(
        Fluid::new(&g.device, &g.queue, huge, &particles).err(),
        Some(FluidError::TooManyParticles { .. })
    ));
}

/// A 0.4 × 0.5 × 0.3 m tank filled to `depth`, on `sim`, relaxed.
fn full_tank(sim: Sim, depth: f32) -> (Fluid, f32) {
    let g = gpu();
    let s = 0.03;
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.5, 0.3)),
        viscosity: 0.01,
        max_particles: 6_000,
        ..FluidParams::default()
    };
    let particles = onde_sph::setup::fill_box(Aabb::new(Vec3::ZERO, Vec3::new(0.4, depth, 0.3)), s);
    let mut fluid = Fluid::with_sim(&g.device, &g.queue, params, &particles, sim).unwrap();
    fluid.relax();
    (fluid, depth)
}

/// Runs a second, returning the fastest particle and the worst density
/// solve's stopping error seen.
fn run_second(fluid: &mut Fluid) -> (f32, f32) {
    let (mut fastest, mut error) = (0.0f32, 0.0f32);
    let mut t = 0.0;
    while t < 1.0 {
        t += frame(fluid, DT).simulated;
        let particles = fluid.read_particles().unwrap();
        assert!(particles.iter().all(|p| p.position.is_finite()));
        fastest = particles
            .iter()
            .map(|p| p.velocity.length())
            .fold(fastest, f32::max);
        if let Some(s) = fluid.solver_stats() {
            error = error.max(s.max_error[1]);
        }
    }
    (fastest, error)
}

#[test]
fn an_emitter_into_a_full_tank_and_a_pour_inside_the_water_do_not_explode() {
    let _serial = common::serial();
    for sim in [Sim::Gpu, Sim::Cpu] {
        // the same tank without an emitter: what the solver does anyway
        let (mut calm, depth) = full_tank(sim, 0.35);
        let (calm_fastest, calm_error) = run_second(&mut calm);
        // a nozzle 5 cm over the water aimed into it: the water rises to
        // its mouth, which it then blocks; and the engine's pour from a ray
        // that starts inside the water, aimed up, its mouth at the surface
        let speed = 1.0;
        let into = Emitter {
            position: Vec3::new(0.2, 0.4, 0.15),
            direction: Vec3::NEG_Y,
            radius: 0.05,
            speed,
            start: 0.0,
            stop: None,
        };
        let params = *calm.params();
        let ray = onde_engine::camera::Ray::new(Vec3::new(0.2, 0.25, 0.15), Vec3::Y);
        let pour = onde_engine::fluid::pour::pour_emitter(&params, &ray, 0.0).unwrap();
        for (name, emitter) in [("into", into), ("pour", pour)] {
            let (mut fluid, _) = full_tank(sim, depth);
            let before = fluid.read_population().unwrap();
            fluid.set_emitters(&[emitter]).unwrap();
            let (fastest, error) = run_second(&mut fluid);
            let bound = emitter.speed + (2.0 * 9.81 * 0.5f32).sqrt() + 1.0;
            let pop = fluid.read_population().unwrap();
            eprintln!(
                "{sim:?} {name}: fastest {fastest:.3} m/s (bound {bound:.2}; without it {calm_fastest:.3}), density solve stopped at {:.3} % at worst (tolerance {:.3} %, without it {:.3} %), emitted {} into {}",
                100.0 * error,
                100.0 * params.density_tolerance,
                100.0 * calm_error,
                pop.emitted,
                before.alive
            );
            assert!(fastest < bound, "{sim:?} {name}: {fastest}");
            assert!(pop.emitted > 100, "{sim:?} {name}: it poured: {pop:?}");
            // the solver's targets: its tolerance, or what it stops at in
            // the same tank with no emitter (its first frames hit the
            // iteration cap), with a tenth to spare
            let target = params.density_tolerance.max(calm_error) * 1.1;
            assert!(error <= target, "{sim:?} {name}: {error} against {target}");
        }
    }
}
