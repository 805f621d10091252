//! A frame's sub-steps as both backends plan and report them.

/// One frame's sub-steps, computed once ([`crate::Fluid::plan`]) and handed to
/// everything that must agree on them: the rigid bodies advance by
/// [`StepPlan::simulated`], then [`crate::Fluid::step_planned`] records exactly
/// these sub-steps, whatever read-back arrived in between.
///
/// ```
/// let plan = onde_sph::StepPlan { count: 4, dt: 0.004 };
/// assert!((plan.simulated() - 0.016).abs() < 1e-9);
/// ```
///
/// A frame with rigid bodies of the host's own, in this order:
///
/// ```no_run
/// # fn frame(fluid: &mut onde_sph::Fluid, device: &wgpu::Device, queue: &wgpu::Queue,
/// #          advance_bodies: impl FnOnce(f32, Option<onde_sph::BodyForces>) -> Vec<onde_sph::Collider>)
/// # -> Result<(), onde_sph::FluidError> {
/// let plan = fluid.plan(1.0 / 60.0);
/// // the fluid's force on each body, from the previous frame: waits for its
/// // read-back if the GPU is still on that frame
/// let forces = fluid.body_forces();
/// // the host's bodies advance by exactly the time the fluid will simulate
/// let colliders = advance_bodies(plan.simulated(), forces);
/// fluid.set_colliders(&colliders)?; // bodies first: `coupled` colliders lead
/// let mut encoder = device.create_command_encoder(&Default::default());
/// fluid.step_planned(&mut encoder, plan);
/// queue.submit([encoder.finish()]);
/// fluid.fetch_timings();
/// # Ok(()) }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepPlan {
    /// Sub-steps in the frame (0: nothing to simulate).
    pub count: u32,
    /// Each one's length (s).
    pub dt: f32,
}

impl StepPlan {
    /// A frame of `dt` seconds in equal sub-steps no longer than `bound`,
    /// at most `max_substeps` of them; with `budget`, at most that many
    /// sub-steps' worth is simulated (a slow machine runs the fluid slower
    /// than real time). Both backends plan with it.
    pub(crate) fn for_frame(dt: f32, bound: f32, max_substeps: u32, budget: Option<u32>) -> Self {
        let dt = budget.map_or(dt, |b| dt.min(b.max(1) as f32 * bound));
        let (count, dt) = crate::substeps(dt, bound, max_substeps);
        Self { count, dt }
    }

    /// Simulated seconds: `count * dt`.
    pub fn simulated(&self) -> f32 {
        self.count as f32 * self.dt
    }
}

/// What one [`crate::Fluid::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepReport {
    /// Sub-steps taken.
    pub substeps: u32,
    /// Each one's length (s).
    pub substep_dt: f32,
    /// Simulated seconds: `substeps * substep_dt`, less than the requested
    /// dt when the sub-step cap bites.
    pub simulated: f32,
}
