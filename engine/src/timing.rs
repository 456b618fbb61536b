//! Wall time per stage of the step, for `swesph bench`. Timer systems sit between the
//! chained sets, so the stages themselves are untouched; a run that does not ask for
//! timings has none of them in its schedule.

use std::time::Instant;

use bevy_ecs::prelude::*;

use crate::schedule::{EvaluateForces, ForceStage, Step, StepStage, add_systems};

/// The timed stages, in schedule order.
pub const STAGES: [&str; 12] = [
    "kinematics",
    "neighbour grid",
    "density",
    "wall extrapolation",
    "bed sampling",
    "forces",
    "bed forces",
    "source terms",
    "time step and integration", // wall contact included
    "friction and exchange",     // open-boundary exchange included
    "refinement",
    "diagnostics",
];

/// Accumulated wall time per stage (s).
#[derive(Resource, Debug, Default, Clone)]
pub struct StageTimes {
    /// Seconds per stage, in [`STAGES`] order.
    pub seconds: [f64; STAGES.len()],
    last: Option<Instant>,
}

impl StageTimes {
    fn lap(&mut self, stage: usize) {
        let now = Instant::now();
        if let Some(last) = self.last {
            self.seconds[stage] += (now - last).as_secs_f64();
        }
        self.last = Some(now);
    }
}

fn start_timer(mut times: ResMut<StageTimes>) {
    times.last = Some(Instant::now());
}

fn lap<const STAGE: usize>(mut times: ResMut<StageTimes>) {
    times.lap(STAGE);
}

/// Adds the timer systems to both schedules and the [`StageTimes`] resource.
pub fn install_stage_timers(world: &mut World) {
    use ForceStage as F;
    world.init_resource::<StageTimes>();
    add_systems(
        world,
        EvaluateForces,
        (
            start_timer.before(F::Kinematics),
            lap::<0>.after(F::Kinematics).before(F::NeighbourGrid),
            lap::<1>.after(F::NeighbourGrid).before(F::Density),
            lap::<2>.after(F::Density).before(F::WallExtrapolation),
            lap::<3>.after(F::WallExtrapolation).before(F::BedSampling),
            lap::<4>.after(F::BedSampling).before(F::Forces),
            lap::<5>.after(F::Forces).before(F::BedForces),
            lap::<6>.after(F::BedForces).before(F::SourceTerms),
            lap::<7>.after(F::SourceTerms),
        ),
    );
    add_systems(
        world,
        Step,
        (
            start_timer
                .after(StepStage::EvaluateStart)
                .before(StepStage::TimeStep),
            lap::<8>
                .after(StepStage::ConstrainHalf)
                .before(StepStage::EvaluateHalf),
            start_timer
                .after(StepStage::EvaluateHalf)
                .before(StepStage::Correct),
            lap::<8>
                .after(StepStage::Constrain)
                .before(StepStage::Friction),
            lap::<9>
                .after(StepStage::Exchange)
                .before(StepStage::Refine),
            lap::<10>
                .after(StepStage::Refine)
                .before(StepStage::Diagnostics),
            lap::<11>.after(StepStage::Diagnostics),
        ),
    );
}
