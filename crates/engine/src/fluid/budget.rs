//! How many sub-steps a frame may take where frames are slow: Onde's
//! window uses it, and so does `onde-bevy`. On a frame slower than
//! [`TARGET_FRAME_S`] the fluid gets [`SIM_SHARE`] of it, as many sub-steps
//! as fit at the last sub-step's cost; on a fast frame one more. The fluid
//! then runs slower than real time instead of dragging the frame rate down.

/// The longest frame the fluid takes as one: after a stall (a window drag,
/// a level load) it does not try to catch up.
pub const MAX_FRAME_DT: f32 = 0.1;
/// Frame time the sub-step budget aims under (18 frames per second, a
/// margin over the 15 a software adapter must hold).
pub const TARGET_FRAME_S: f32 = 1.0 / 18.0;
/// Share of a frame slower than [`TARGET_FRAME_S`] the simulation may take:
/// where the renderer alone is slow (a software adapter), the fluid still
/// gets this much of each frame rather than one sub-step, so it runs closer
/// to real time at a frame rate at most a quarter lower.
pub const SIM_SHARE: f32 = 0.25;

/// The sub-steps the next frame may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SubstepBudget(pub u32);

impl Default for SubstepBudget {
    fn default() -> Self {
        Self(2)
    }
}

impl SubstepBudget {
    /// After a frame of `frame_dt` wall seconds whose sub-steps cost
    /// `substep_ms` each (if known): the budget for the next (halved where
    /// the cost is not known).
    pub fn update(&mut self, frame_dt: f32, substep_ms: Option<f32>) -> u32 {
        if frame_dt > TARGET_FRAME_S {
            self.0 = match substep_ms {
                Some(ms) => (SIM_SHARE * frame_dt * 1e3 / ms).floor() as u32,
                None => self.0 / 2,
            }
            .clamp(1, onde_sph::MAX_SUBSTEPS);
        } else if frame_dt < 0.75 * TARGET_FRAME_S {
            self.0 = (self.0 + 1).min(onde_sph::MAX_SUBSTEPS);
        }
        self.0
    }
}

/// What one sub-step of a frame cost (ms): its stages' time (GPU
/// timestamps, or the CPU backend's wall clock), else, on the CPU backend,
/// the whole step's wall time `record_ms` over its `substeps`; `None` where
/// neither is known.
pub fn substep_ms(
    stages: Option<&[f32]>,
    on_cpu: bool,
    record_ms: f32,
    substeps: u32,
) -> Option<f32> {
    let stages = stages.map(|s| s.iter().sum::<f32>());
    let whole = (on_cpu && substeps > 0).then(|| record_ms / substeps as f32);
    stages.or(whole).filter(|ms| *ms > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_frame_gives_the_fluid_its_share_and_a_fast_one_a_step_more() {
        let mut b = SubstepBudget(8);
        // 100 ms frames, 5 ms sub-steps: a quarter of the frame is 5 of them
        assert_eq!(b.update(0.1, Some(5.0)), 5);
        assert_eq!(b.update(0.1, None), 2);
        assert_eq!(b.update(1.0 / 60.0, Some(5.0)), 3);
        assert_eq!(b.update(10.0, Some(0.001)), onde_sph::MAX_SUBSTEPS);
        assert_eq!(substep_ms(Some(&[1.0, 2.0]), true, 50.0, 5), Some(3.0));
        assert_eq!(substep_ms(None, true, 50.0, 5), Some(10.0));
        assert_eq!(substep_ms(None, false, 50.0, 5), None);
    }
}
