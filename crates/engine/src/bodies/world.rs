//! A frame of the coupled world: bodies advanced by the fluid's plan,
//! their poses handed back as colliders.

use onde_sph::{Fluid, FluidError, FluidParams, StepPlan};

use super::{Bodies, BodyState};
use crate::scene::Scene;

/// One frame of the coupled world: the bodies advance by exactly the time
/// `plan` simulates, under the fluid forces last read back (waiting for
/// them if the GPU is still on the previous frame); then their poses become
/// the fluid's colliders. Call before `fluid.step_planned(plan)`.
pub fn advance_bodies(
    fluid: &mut Fluid,
    bodies: &mut Bodies,
    scene: &mut Scene,
    plan: StepPlan,
) -> Result<(), FluidError> {
    bodies.follow(fluid.params());
    if let Some(forces) = fluid.body_forces() {
        bodies.receive(forces);
    }
    bodies.step(scene, plan.simulated());
    fluid.set_colliders(&scene.colliders())
}

/// A level's scene and its bodies, for runs without a window.
pub struct BodyWorld {
    pub scene: Scene,
    pub bodies: Bodies,
}

impl BodyWorld {
    /// The bodies of `scene`, in the fluid of `params` (gravity, density).
    pub fn new(scene: Scene, params: &FluidParams) -> Self {
        Self {
            bodies: Bodies::new(&scene, params),
            scene,
        }
    }

    /// Plans a frame of `dt` ([`Fluid::plan`]) and advances the bodies by
    /// it ([`advance_bodies`]); hand the plan to `fluid.step_planned`.
    pub fn advance(&mut self, fluid: &mut Fluid, dt: f32) -> Result<StepPlan, FluidError> {
        let plan = fluid.plan(dt);
        advance_bodies(fluid, &mut self.bodies, &mut self.scene, plan)?;
        Ok(plan)
    }

    pub fn states(&self) -> Vec<BodyState> {
        self.bodies.states(&self.scene)
    }
}
