//! Bad input gives the documented error, names what was wrong, and changes
//! nothing.

mod common;

use common::gpu;
use glam::{Quat, Vec3};
use onde_sph::setup::dam_break;
use onde_sph::{
    Collider, ColliderShape, Fluid, FluidError, FluidParams, Particle, Pointer, Solver,
};

fn new(params: FluidParams, particles: &[Particle]) -> Result<Fluid, FluidError> {
    let g = gpu();
    Fluid::new(&g.device, &g.queue, params, particles)
}

fn invalid(params: FluidParams) -> &'static str {
    let (_, particles) = dam_break(100);
    match new(params, &particles) {
        Err(FluidError::InvalidParameter { name, .. }) => name,
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted bad parameters {params:?}"),
    }
}

#[test]
fn each_bad_parameter_is_named() {
    let base = dam_break(100).0;
    let cases: Vec<(&str, FluidParams)> = vec![
        (
            "particle_spacing",
            FluidParams {
                particle_spacing: 0.0,
                ..base
            },
        ),
        (
            "particle_spacing",
            FluidParams {
                particle_spacing: -1.0,
                ..base
            },
        ),
        (
            "particle_spacing",
            FluidParams {
                particle_spacing: f32::NAN,
                ..base
            },
        ),
        (
            "smoothing_ratio",
            FluidParams {
                smoothing_ratio: 0.5,
                ..base
            },
        ),
        (
            "rest_density",
            FluidParams {
                rest_density: 0.0,
                ..base
            },
        ),
        (
            "stiffness",
            FluidParams {
                stiffness: 0.0,
                ..base
            },
        ),
        (
            "stiffness",
            FluidParams {
                stiffness: -5.0,
                ..base
            },
        ),
        (
            "stiffness",
            FluidParams {
                stiffness: f32::INFINITY,
                ..base
            },
        ),
        (
            "viscosity",
            FluidParams {
                viscosity: -1.0,
                ..base
            },
        ),
        (
            "surface_tension",
            FluidParams {
                surface_tension: -0.01,
                ..base
            },
        ),
        (
            "surface_tension",
            FluidParams {
                surface_tension: f32::NAN,
                ..base
            },
        ),
        (
            // over the capillary bound at this spacing (17 cm) and 16
            // sub-steps, about 7.5e5 N/m: sub-steps short enough for its
            // capillary waves would not fit a 60 Hz frame
            "surface_tension",
            FluidParams {
                surface_tension: 1e7,
                ..base
            },
        ),
        (
            "surface_tension",
            FluidParams {
                surface_tension: 0.0728,
                solver: Solver::Wcsph,
                ..base
            },
        ),
        (
            "adhesion",
            FluidParams {
                surface_tension: 0.0728,
                adhesion: 1.5,
                ..base
            },
        ),
        (
            "adhesion",
            FluidParams {
                adhesion: 0.5,
                ..base
            },
        ),
        (
            "gravity",
            FluidParams {
                gravity: Vec3::new(0.0, f32::NAN, 0.0),
                ..base
            },
        ),
        (
            "restitution",
            FluidParams {
                restitution: 1.5,
                ..base
            },
        ),
        (
            "friction",
            FluidParams {
                friction: -0.1,
                ..base
            },
        ),
        ("cfl", FluidParams { cfl: 0.0, ..base }),
        (
            "max_substeps",
            FluidParams {
                max_substeps: 0,
                ..base
            },
        ),
        (
            "max_substeps",
            FluidParams {
                max_substeps: 65,
                ..base
            },
        ),
        (
            "density_tolerance",
            FluidParams {
                density_tolerance: 0.0,
                ..base
            },
        ),
        (
            "divergence_tolerance",
            FluidParams {
                divergence_tolerance: f32::NAN,
                ..base
            },
        ),
        (
            "max_iterations",
            FluidParams {
                max_iterations: 0,
                ..base
            },
        ),
        (
            "min_iterations",
            FluidParams {
                min_iterations: 101,
                max_iterations: 100,
                ..base
            },
        ),
    ];
    for (name, params) in cases {
        assert_eq!(invalid(params), name);
    }
    let mut flat = base;
    flat.container.max.y = flat.container.min.y;
    assert_eq!(invalid(flat), "container");
}

#[test]
fn messages_say_the_allowed_range() {
    let base = dam_break(100).0;
    let err = FluidParams {
        stiffness: -5.0,
        ..base
    }
    .validate()
    .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("stiffness") && text.contains("-5") && text.contains("allowed"),
        "{text}"
    );
}

#[test]
fn bad_particles_are_rejected() {
    let (params, mut particles) = dam_break(100);
    assert_eq!(new(params, &[]).err(), Some(FluidError::NoParticles));
    particles[3].position.x = f32::NAN;
    assert!(matches!(
        new(params, &particles),
        Err(FluidError::InvalidParticle { index: 3, .. })
    ));
    particles[3].position = Vec3::splat(100.0);
    assert!(matches!(
        new(params, &particles),
        Err(FluidError::InvalidParticle { index: 3, .. })
    ));
}

#[test]
fn grid_too_large_is_rejected() {
    let (mut params, particles) = dam_break(100);
    params.particle_spacing = 0.001;
    params.container.max = Vec3::splat(10.0);
    assert!(matches!(
        new(params, &particles),
        Err(FluidError::GridTooLarge { .. })
    ));
}

#[test]
fn too_many_particles_for_the_device() {
    // a device whose buffers hold at most 4096 particles
    let g = gpu();
    let mut limits = g.adapter.limits();
    limits.max_storage_buffer_binding_size = 4096 * 16;
    let (device, queue) = pollster::block_on(g.adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("small"),
        required_limits: limits,
        ..Default::default()
    }))
    .unwrap();
    let (params, particles) = dam_break(5000);
    assert!(particles.len() > 4096);
    let wcsph = FluidParams {
        solver: onde_sph::Solver::Wcsph,
        ..params
    };
    let err = Fluid::new(&device, &queue, wcsph, &particles).err();
    assert_eq!(
        err,
        Some(FluidError::TooManyParticles {
            count: particles.len(),
            max: 4096
        })
    );
    // DFSPH's neighbour lists are a texture: the same 16 bytes a particle
    // bound its buffers
    let err = Fluid::new(&device, &queue, params, &particles).err();
    assert_eq!(
        err,
        Some(FluidError::TooManyParticles {
            count: particles.len(),
            max: 4096
        })
    );
    // and it needs textures 8 192 texels wide for them (a device with
    // smaller ones is named, WCSPH still runs on it)
    let mut limits = g.adapter.limits();
    limits.max_texture_dimension_2d = 4096;
    let (device, queue) = pollster::block_on(g.adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("narrow"),
        required_limits: limits,
        ..Default::default()
    }))
    .unwrap();
    let (params, particles) = dam_break(500);
    let err = Fluid::new(&device, &queue, params, &particles).err();
    assert_eq!(
        err,
        Some(FluidError::DeviceLimit {
            limit: "max_texture_dimension_2d",
            needed: 8192,
            available: 4096
        })
    );
    assert!(Fluid::new(&device, &queue, wcsph, &particles).is_ok());
}

#[test]
fn bad_colliders_pointer_and_forces_change_nothing() {
    let (params, particles) = dam_break(500);
    let mut fluid = new(params, &particles).unwrap();
    let good = Collider::fixed(
        ColliderShape::Sphere { radius: 0.1 },
        Vec3::splat(0.5),
        Quat::IDENTITY,
    );
    fluid.set_colliders(&[good]).unwrap();
    let bad = Collider::fixed(
        ColliderShape::Sphere { radius: -1.0 },
        Vec3::splat(0.5),
        Quat::IDENTITY,
    );
    assert!(matches!(
        fluid.set_colliders(&[good, bad]),
        Err(FluidError::InvalidCollider { index: 1, .. })
    ));
    let many = vec![good; 65];
    assert!(matches!(
        fluid.set_colliders(&many),
        Err(FluidError::TooManyColliders { count: 65, max: 64 })
    ));
    let pointer = Pointer {
        origin: Vec3::ZERO,
        direction: Vec3::ZERO,
        radius: 0.1,
        strength: 1.0,
    };
    assert!(matches!(
        fluid.set_pointer(Some(pointer)),
        Err(FluidError::InvalidParameter {
            name: "pointer",
            ..
        })
    ));
    assert!(matches!(
        fluid.set_external_forces(&[Vec3::ONE; 3]),
        Err(FluidError::ForceCountMismatch { count: 3, .. })
    ));
    let rebuild = FluidParams {
        particle_spacing: 0.05,
        ..params
    };
    assert_eq!(
        fluid.set_params(rebuild),
        Err(FluidError::NeedsRebuild {
            name: "particle_spacing"
        })
    );
    let bad = FluidParams {
        stiffness: -1.0,
        ..params
    };
    assert!(fluid.set_params(bad).is_err());
    assert_eq!(
        *fluid.params(),
        params,
        "a refused change must leave the parameters"
    );
    // a live change within range is taken
    let stiffer = FluidParams {
        stiffness: 800.0,
        ..params
    };
    fluid.set_params(stiffer).unwrap();
    assert_eq!(fluid.params().stiffness, 800.0);
}

#[test]
fn unknown_backend_is_named() {
    let err = onde_sph::device::parse_backends("directx9").unwrap_err();
    assert!(err.to_string().contains("ONDE_BACKEND"));
    assert_eq!(
        onde_sph::device::parse_backends("gl").unwrap(),
        wgpu::Backends::GL
    );
}

#[test]
fn no_adapter_names_the_package() {
    let text = FluidError::NoAdapter {
        tried: "Vulkan".into(),
    }
    .to_string();
    assert!(text.contains("mesa-vulkan-drivers"), "{text}");
}
