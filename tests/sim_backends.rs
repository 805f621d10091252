//! The CPU backend against the GPU's passes through the one `Fluid` API:
//! `auto` picks by adapter, the two follow each other frame by frame, and
//! what a GPU run gives (bodies' forces, foam, the renderers' buffers,
//! stage timings) comes from the CPU backend too.

mod common;

use common::bodies::{frame as coupled_frame, level, start_on};
use common::{frame, gpu, serial};
use glam::Vec3;
use onde_sph::{Fluid, FoamSettings, ParticleState, Sim, is_software, read_buffer, setup};

fn adapter(name: &str, device_type: wgpu::DeviceType) -> wgpu::AdapterInfo {
    wgpu::AdapterInfo {
        name: name.into(),
        device_type,
        driver: String::new(),
        driver_info: String::new(),
        ..gpu().adapter.get_info()
    }
}

/// `auto` is the CPU on software rasterizers (by type, or by name where a
/// driver reports another type) and the GPU on hardware; `gpu` and `cpu`
/// are taken as asked; the harness's own adapter resolves the same way.
#[test]
fn auto_picks_the_cpu_on_software_rasterizers_only() {
    use wgpu::DeviceType::*;
    let cases = [
        ("llvmpipe (LLVM 19.1.7, 256 bits)", Cpu, Sim::Cpu),
        ("SwiftShader Device (Subzero)", Other, Sim::Cpu),
        ("Microsoft Basic Render Driver", IntegratedGpu, Sim::Cpu),
        ("NVIDIA H100 80GB HBM3", DiscreteGpu, Sim::Gpu),
        ("AMD Radeon 780M", IntegratedGpu, Sim::Gpu),
    ];
    for (name, kind, want) in cases {
        let info = adapter(name, kind);
        assert_eq!(Sim::Auto.resolve(&info), want, "{name}");
        assert_eq!(Sim::Gpu.resolve(&info), Sim::Gpu, "{name}");
        assert_eq!(Sim::Cpu.resolve(&info), Sim::Cpu, "{name}");
    }
    let g = gpu();
    let (params, particles) = setup::dam_break(500);
    let fluid = Fluid::with_sim(&g.device, &g.queue, params, &particles, Sim::Auto).unwrap();
    let want = if is_software(&g.device.adapter_info()) {
        Sim::Cpu
    } else {
        Sim::Gpu
    };
    assert_eq!(fluid.sim(), want);
    let err = "fast".parse::<Sim>().unwrap_err();
    assert!(err.contains("auto, gpu or cpu"), "{err}");
}

fn centre(ps: &[ParticleState]) -> Vec3 {
    ps.iter().map(|p| p.position).sum::<Vec3>() / ps.len() as f32
}

fn kinetic(ps: &[ParticleState]) -> f32 {
    ps.iter()
        .map(|p| 0.5 * p.velocity.length_squared())
        .sum::<f32>()
        / ps.len() as f32
}

/// A dam break of 3 000 particles, 30 frames of 1/60 s on each backend,
/// from the same relaxed start. The twin matches the GPU pass by pass to
/// f32 rounding, but a solve whose error lands at the tolerance stops one
/// iteration apart on the two (measured: frame 0's density solve, 9 and 8
/// iterations), and a breaking dam is chaotic: particles part by 4 cm on
/// average in half a second, the fastest splash by 10 %. What must agree
/// is the flow: the centre of mass within 1 mm (measured 0.2 mm), the
/// kinetic energy within 5 %, the simulated time, and the compression
/// within the solver's targets on both.
#[test]
fn the_cpu_backend_follows_the_gpu_frame_by_frame() {
    let _serial = serial();
    let g = gpu();
    let (params, particles) = setup::dam_break(3000);
    let mut on = [Sim::Gpu, Sim::Cpu].map(|sim| {
        let mut f = Fluid::with_sim(&g.device, &g.queue, params, &particles, sim).unwrap();
        f.relax();
        f
    });
    assert_eq!(on[0].sim(), Sim::Gpu);
    assert_eq!(on[1].sim(), Sim::Cpu);
    for k in 0..30 {
        for f in &mut on {
            frame(f, 1.0 / 60.0);
        }
        let ps = on.each_ref().map(|f| f.read_particles().unwrap());
        let apart = (centre(&ps[0]) - centre(&ps[1])).length();
        assert!(apart < 1e-3, "frame {k}: centres of mass {apart} m apart");
        let e = ps.each_ref().map(|p| kinetic(p));
        assert!(
            (e[0] - e[1]).abs() <= 0.05 * e[0],
            "frame {k}: kinetic energy {e:?} J/kg"
        );
        for f in &on {
            let s = f.solver_stats().unwrap();
            assert!(s.max_error[1] < 0.03, "{}: frame {k}: {s:?}", f.sim());
        }
    }
    assert!((on[0].time() - on[1].time()).abs() < 1e-6);
}

/// What the renderers read is what the CPU backend computed: its
/// positions, velocities and foam ring are in the GPU buffers after each
/// frame; the foam comes alive; stage timings cover every stage.
#[test]
fn the_cpu_backend_fills_the_renderers_buffers() {
    let _serial = serial();
    let g = gpu();
    let (params, particles) = setup::dam_break(3000);
    let mut fluid = Fluid::with_sim(&g.device, &g.queue, params, &particles, Sim::Cpu).unwrap();
    fluid.set_foam(Some(FoamSettings::default())).unwrap();
    for _ in 0..40 {
        frame(&mut fluid, 1.0 / 60.0);
    }
    let ps = fluid.read_particles().unwrap();
    let pos: Vec<[f32; 4]> = read_buffer(&g.device, &g.queue, fluid.positions_buffer()).unwrap();
    let vel: Vec<[f32; 4]> = read_buffer(&g.device, &g.queue, fluid.velocities_buffer()).unwrap();
    for (i, p) in ps.iter().enumerate() {
        assert_eq!(Vec3::from_slice(&pos[i][..3]), p.position, "position {i}");
        assert_eq!(pos[i][3], p.density, "density {i}");
        assert_eq!(Vec3::from_slice(&vel[i][..3]), p.velocity, "velocity {i}");
        assert_eq!(vel[i][3], p.pressure, "pressure {i}");
    }
    let (slots, born) = fluid.read_foam().unwrap().unwrap();
    let alive = slots.iter().filter(|d| d.alive()).count();
    assert!(born > 0 && alive > 0, "no foam: {born} born, {alive} alive");
    let (fp, _, capacity) = fluid.foam_buffers().unwrap();
    let drawn: Vec<[f32; 4]> = read_buffer(&g.device, &g.queue, fp).unwrap();
    assert_eq!(drawn.len(), capacity as usize);
    for (i, d) in slots.iter().enumerate() {
        assert_eq!(
            Vec3::from_slice(&drawn[i][..3]),
            d.position,
            "foam slot {i}"
        );
    }
    let ms = fluid.stage_timings().unwrap();
    assert_eq!(ms.len(), fluid.stages().len());
    assert!(
        ms.iter().all(|t| *t >= 0.0) && ms.iter().sum::<f32>() > 0.0,
        "{ms:?}"
    );
}

/// A floating crate and a sinking stone in a tank, 90 coupled frames on
/// each backend: the fluid pushes them on the CPU as on the GPU (heights
/// within 3 mm, measured 0.4 mm for the crate; sideways within 2 cm).
#[test]
fn bodies_move_alike_on_both_backends() {
    let _serial = serial();
    let tank = level(
        "(name: \"backends\", container: (min: (-0.3, 0.0, -0.15), max: (0.3, 0.5, 0.15)),
          fluid: (particle_spacing: 0.03, viscosity: 1.0),
          fluid_blocks: [(min: (-0.3, 0.0, -0.15), max: (0.3, 0.2, 0.15))],
          camera: (position: (0.0, 0.5, 1.2)),
          entities: [
            (name: \"crate\", mesh: Box(half_extents: (0.08, 0.05, 0.08)), position: (-0.12, 0.24, 0.0),
             body: Dynamic(density: 500.0)),
            (name: \"stone\", mesh: Sphere(radius: 0.05), position: (0.14, 0.3, 0.0),
             body: Dynamic(density: 2500.0)),
          ])",
    );
    let runs = [Sim::Gpu, Sim::Cpu].map(|sim| {
        let (mut fluid, mut world) = start_on(&tank, sim);
        assert_eq!(fluid.sim(), sim);
        for _ in 0..90 {
            coupled_frame(&mut fluid, &mut world, 1.0 / 60.0);
        }
        let forces = fluid.body_forces().expect("the bodies feel the water");
        assert!(
            forces.bodies.iter().all(|b| b.impulse.y > 0.0),
            "{sim}: {forces:?}"
        );
        world.states()
    });
    for (g, c) in runs[0].iter().zip(&runs[1]) {
        let (dy, dxz) = height_and_drift(g.position - c.position);
        // heights follow the physics; sideways drift is the flow's
        // symmetry breaking, chaotic on both
        assert!(
            dy < 3e-3 && dxz < 0.02,
            "{}: GPU at {}, CPU at {} ({dy} m apart in height, {dxz} m across)",
            g.name,
            g.position,
            c.position
        );
    }
}

fn height_and_drift(d: Vec3) -> (f32, f32) {
    (d.y.abs(), Vec3::new(d.x, 0.0, d.z).length())
}
