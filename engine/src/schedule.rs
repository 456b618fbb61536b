//! The ordered schedule of a time step.
//!
//! A step is the symplectic predictor-corrector of E9, which evaluates the forces twice:
//! at the start of the step and at its half step. The force evaluation is its own
//! schedule, [`EvaluateForces`], run by an exclusive system in each of the two
//! evaluation sets of [`Step`]. Both schedules run single-threaded with their sets
//! chained, so the order is explicit and results repeat; the parallelism is inside the
//! systems, over contiguous component slices.
//!
//! New physics is a new system in one of these sets (a source term in
//! [`ForceStage::SourceTerms`], a moving wall in [`ForceStage::Kinematics`]), never a branch
//! inside an existing system. A scene adds only the plugins it needs.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor};

/// One time step (E9).
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Step;

/// One evaluation of the accelerations at the current positions and velocities.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct EvaluateForces;

/// The stages of [`EvaluateForces`], in order:
/// 1. `Kinematics`: prescribed motion of walls and gates, before the grid sees them.
/// 2. `NeighbourGrid`: the cell-linked lists for variable h.
/// 3. `Density`: rho, h and alpha by Newton-Raphson (E2-E4).
/// 4. `WallExtrapolation`: depth, velocity and mass of wall particles (E8).
/// 5. `BedSampling`: b, grad b, curvature and Manning n at each column (E6); empty on a
///    flat bed.
/// 6. `Forces`: the momentum equation, dv/dt = -t_i (E5); sets the acceleration.
/// 7. `BedForces`: the bed-slope term of E5 (classical or bed-following), which reads t_i
///    from the acceleration that `Forces` set; empty on a flat bed.
/// 8. `SourceTerms`: body forces and sources; systems here only add to the acceleration.
/// 9. `Halo`: on one of several ranks, the accelerations of the columns other ranks own,
///    from their owners (E15); empty on one process.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum ForceStage {
    /// 1. Prescribed motion of walls, gates and buffers.
    Kinematics,
    /// 2. Neighbour lists.
    NeighbourGrid,
    /// 3. Density, h and alpha (E2-E4).
    Density,
    /// 4. Wall particles' depth and velocity (E8), buffers' imposed state.
    WallExtrapolation,
    /// 5. The bed at each column (E6).
    BedSampling,
    /// 6. The momentum equation (E5).
    Forces,
    /// 7. The bed-slope term (E5).
    BedForces,
    /// 8. Source terms: only add to the acceleration.
    SourceTerms,
    /// 9. Halo copies from their owners (E15).
    Halo,
}

/// The stages of [`Step`], in order:
/// 1. `EvaluateStart`: the accelerations a^n.
/// 2. `TimeStep`: dt = min(C min h/(c + |v|), min sqrt(h/|a|)), shortened to land on the next
///    output time (E9).
/// 3. `Predict`: v^{n+1/2} = v^n + dt/2 a^n, x^{n+1/2} = x^n + dt/2 v^n.
/// 4. `ConstrainHalf`: kinematic constraints on the half-step state (fluid kept out of
///    walls); empty without walls.
/// 5. `EvaluateHalf`: the accelerations a^{n+1/2}.
/// 6. `Correct`: v^{n+1} = v^n + dt a^{n+1/2}, x^{n+1} = x^n + dt (v^{n+1} + v^n)/2.
/// 7. `Constrain`: the same constraints on the new state.
/// 8. `Friction`: point-implicit sinks on v^{n+1} (E7); empty without friction.
/// 9. `Exchange`: particles created and removed where open boundaries let water in and
///    out; empty without open boundaries.
/// 10. `Refine`: columns split to meet their target spacing (E14); empty without a
///     scene's `resolution`.
/// 11. `Diagnostics`: the stability check.
///
/// Output writers run after the step, in the run driver, on their own time schedules.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum StepStage {
    /// 1. The accelerations a^n.
    EvaluateStart,
    /// 2. The time step (E9).
    TimeStep,
    /// 3. The predictor.
    Predict,
    /// 4. Constraints on the half-step state.
    ConstrainHalf,
    /// 5. The accelerations a^{n+1/2}.
    EvaluateHalf,
    /// 6. The corrector.
    Correct,
    /// 7. Constraints on the new state.
    Constrain,
    /// 8. Point-implicit sinks (E7).
    Friction,
    /// 9. Particles in and out at open boundaries.
    Exchange,
    /// 10. Columns split to their target spacing (E14).
    Refine,
    /// 11. The stability check.
    Diagnostics,
}

/// A physical concern that adds its systems and resources to the world's schedules.
/// A closure `|world: &mut World| ...` is a plugin (one without state of its own).
pub trait Plugin: Send + Sync {
    /// Adds the plugin's resources and systems to `world`.
    fn build(&self, world: &mut World);

    /// The plugin's name, which a run's log records for the plugins a program added, so
    /// that the run is resumed with the same ones; by default the name of its type.
    fn name(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }

    /// The plugin's own state between steps, kept in every keyframe so that a resumed
    /// run continues bit for bit; none (the default) for a plugin whose systems keep no
    /// state beyond the particles and the clock.
    fn state(&self) -> Option<&dyn PluginState> {
        None
    }
}

/// What a plugin keeps between steps, as its section of a keyframe: the keyframe is the
/// particles, the clock and one section per plugin with state, under the plugin's name.
pub trait PluginState {
    /// The section's name, unique among the plugins of a run.
    fn name(&self) -> &'static str;

    /// The state as it is now.
    fn save(&self, world: &mut World) -> serde_json::Value;

    /// Puts a freshly built simulation into a saved state, before the particles' own
    /// state is set from the keyframe: a plugin whose particles come and go rebuilds
    /// the particle tables here, in the keyframe's order.
    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String>;
}

impl<F: Fn(&mut World) + Send + Sync> Plugin for F {
    fn build(&self, world: &mut World) {
        self(world)
    }
}

/// Runs the force evaluation schedule; placed in both evaluation sets of [`Step`].
pub fn evaluate_forces(world: &mut World) {
    world.run_schedule(EvaluateForces);
}

/// What a schedule refuses to build: systems that touch the same data with no order
/// between them (in one set, since the sets are chained). The order is then explicit,
/// never left to how the schedule happened to be built.
fn strict() -> ScheduleBuildSettings {
    ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..ScheduleBuildSettings::default()
    }
}

/// Installs the two schedules with their chained sets and the two evaluation points.
pub fn install_schedules(world: &mut World) {
    let mut evaluate = Schedule::new(EvaluateForces);
    evaluate.set_executor(SingleThreadedExecutor::new());
    evaluate.set_build_settings(strict());
    evaluate.configure_sets(
        (
            ForceStage::Kinematics,
            ForceStage::NeighbourGrid,
            ForceStage::Density,
            ForceStage::WallExtrapolation,
            ForceStage::BedSampling,
            ForceStage::Forces,
            ForceStage::BedForces,
            ForceStage::SourceTerms,
            ForceStage::Halo,
        )
            .chain(),
    );
    let mut step = Schedule::new(Step);
    step.set_executor(SingleThreadedExecutor::new());
    step.set_build_settings(strict());
    step.configure_sets(
        (
            StepStage::EvaluateStart,
            StepStage::TimeStep,
            StepStage::Predict,
            StepStage::ConstrainHalf,
            StepStage::EvaluateHalf,
            StepStage::Correct,
            StepStage::Constrain,
            StepStage::Friction,
            StepStage::Exchange,
            StepStage::Refine,
            StepStage::Diagnostics,
        )
            .chain(),
    );
    step.add_systems((
        evaluate_forces.in_set(StepStage::EvaluateStart),
        evaluate_forces.in_set(StepStage::EvaluateHalf),
    ));
    world.add_schedule(evaluate);
    world.add_schedule(step);
}

/// Builds both schedules: the error names the systems whose order is left open
/// ([`install_schedules`] refuses such schedules).
pub fn initialize_schedules(world: &mut World) -> Result<(), String> {
    world.resource_scope(|world, mut schedules: Mut<Schedules>| {
        for label in [Step.intern(), EvaluateForces.intern()] {
            let schedule = schedules.get_mut(label).expect("schedule installed");
            if let Err(e) = schedule.initialize(world) {
                return Err(format!(
                    "{label:?}: {}",
                    e.to_string(schedule.graph(), world)
                ));
            }
        }
        Ok(())
    })
}

/// Adds systems to a schedule of the world.
pub fn add_systems<M>(
    world: &mut World,
    label: impl ScheduleLabel,
    systems: impl IntoScheduleConfigs<bevy_ecs::system::ScheduleSystem, M>,
) {
    world
        .resource_mut::<Schedules>()
        .add_systems(label, systems);
}

/// The names of the systems in a schedule, in the order they run: what a scene scheduled.
pub fn system_names(world: &mut World, label: impl ScheduleLabel + Clone) -> Vec<String> {
    world.resource_scope(|world, mut schedules: Mut<Schedules>| {
        let schedule = schedules.get_mut(label).expect("schedule installed");
        schedule.initialize(world).expect("schedule builds");
        schedule
            .systems()
            .map(|systems| systems.map(|(_, s)| s.name().to_string()).collect())
            .unwrap_or_default()
    })
}
