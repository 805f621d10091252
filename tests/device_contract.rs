//! The device contract: a host that opens its own device with
//! `required_limits` runs the fluid without a validation error, and one
//! opened with wgpu's defaults gets a named error from `Fluid::new`, never
//! a panic or a validation error.

mod common;

use common::gpu;
use onde_sph::setup::dam_break;
use onde_sph::{Fluid, FluidError, Solver};

fn device_with(limits: wgpu::Limits) -> (wgpu::Device, wgpu::Queue) {
    let g = gpu();
    pollster::block_on(g.adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("host"),
        required_features: onde_sph::required_features(),
        required_limits: limits,
        ..Default::default()
    }))
    .expect("the adapter gives wgpu's defaults and the fluid's minimum")
}

#[test]
fn default_limits_get_a_named_error_and_no_validation_error() {
    let (device, queue) = device_with(wgpu::Limits::default());
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    for solver in [Solver::Dfsph, Solver::Wcsph] {
        let (params, particles) = dam_break(2000);
        let params = onde_sph::FluidParams { solver, ..params };
        let err = Fluid::new(&device, &queue, params, &particles).err();
        assert_eq!(
            err,
            Some(FluidError::DeviceLimit {
                limit: "max_storage_buffers_per_shader_stage",
                needed: 15,
                available: wgpu::Limits::default().max_storage_buffers_per_shader_stage as u64,
            }),
            "{solver:?}"
        );
        let text = err.unwrap().to_string();
        assert!(
            text.contains("max_storage_buffers_per_shader_stage"),
            "{text}"
        );
        assert!(text.contains("needs 15, has 8"), "{text}");
    }
    assert!(pollster::block_on(scope.pop()).is_none());
}

#[test]
fn the_minimum_limits_run_both_solvers_without_a_validation_error() {
    let g = gpu();
    let min = onde_sph::minimum_limits();
    assert!(min.check_limits(&onde_sph::required_limits(&g.adapter)));
    let (device, queue) = device_with(min);
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    for solver in [Solver::Dfsph, Solver::Wcsph] {
        let (params, particles) = dam_break(2000);
        let params = onde_sph::FluidParams { solver, ..params };
        let mut fluid = Fluid::new(&device, &queue, params, &particles).expect("fits the minimum");
        fluid.set_foam(Some(Default::default())).unwrap();
        for _ in 0..3 {
            let mut encoder = device.create_command_encoder(&Default::default());
            let report = fluid.step(&mut encoder, 1.0 / 60.0);
            assert!(report.substeps > 0);
            queue.submit([encoder.finish()]);
            fluid.fetch_timings();
        }
        let state = fluid.read_particles().unwrap();
        assert_eq!(state.len(), particles.len());
        assert!(state.iter().all(|p| p.position.is_finite()));
        assert!(fluid.time() > 0.0);
    }
    assert!(pollster::block_on(scope.pop()).is_none());
}
