//! The plugins, one per physical concern, and the choice of those a scene needs: a scene
//! without walls runs no wall system.

use std::sync::Arc;

use bevy_ecs::prelude::*;
use bevy_ecs::system::RunSystemOnce;

use crate::{
    bed, density, friction, gates, integrate, momentum, neighbours, open_boundaries, refinement,
    source_terms, stability, wall_motion, walls,
};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use swesph_engine::components::FluidColumn;
use swesph_engine::grid::{ListsBuiltFrom, NeighbourGrid};
use swesph_engine::resources::{StepStats, WallGeometry};
use swesph_engine::scene::{BedModel, Elevation, Roughness, Scene, reset_fluid_columns};
use swesph_engine::schedule::{
    EvaluateForces, ForceStage, Plugin, PluginState, Step, StepStage, add_systems,
    initialize_schedules, install_schedules,
};

/// Neighbour lists (stage 2), the density solve (stage 3, E2-E4) and its warm start,
/// carried across each half-step by the continuity equation. Its keyframe section is
/// what the lists in use were built from, since the sums' rounding follows the lists'
/// layout, and the count of rebuilds the solve forced.
pub struct DensityPlugin;

/// [`DensityPlugin`]'s keyframe section.
#[derive(Serialize, Deserialize)]
struct ListsState {
    forced_rebuilds: u64,
    /// None where the next refresh rebuilds the lists anyway.
    built_from: Option<ListsBuiltFrom>,
}

impl PluginState for DensityPlugin {
    fn name(&self) -> &'static str {
        "neighbour_lists"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        section(&ListsState {
            forced_rebuilds: world.resource::<StepStats>().forced_rebuilds,
            built_from: world.resource::<NeighbourGrid>().built_from(),
        })
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        let saved: ListsState = from_section(self, saved)?;
        world.resource_mut::<StepStats>().forced_rebuilds = saved.forced_rebuilds;
        let mut grid = world.resource_mut::<NeighbourGrid>();
        match &saved.built_from {
            Some(lists) => grid.restore(lists),
            None => {
                grid.invalidate();
                Ok(())
            }
        }
    }
}

/// A plugin's state as its keyframe section.
fn section(state: &impl Serialize) -> serde_json::Value {
    serde_json::to_value(state).expect("plugin state is plain data")
}

/// A keyframe section read back as the plugin's state.
fn from_section<T: DeserializeOwned>(
    plugin: &dyn PluginState,
    saved: &serde_json::Value,
) -> Result<T, String> {
    T::deserialize(saved).map_err(|e| format!("keyframe section {}: {e}", plugin.name()))
}

impl Plugin for DensityPlugin {
    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }

    fn build(&self, world: &mut World) {
        world.init_resource::<density::DensitySolve>();
        add_systems(
            world,
            EvaluateForces,
            (
                neighbours::refresh_neighbour_lists.in_set(ForceStage::NeighbourGrid),
                density::solve_density.in_set(ForceStage::Density),
            ),
        );
        add_systems(
            world,
            Step,
            // The warm start follows each half-step's move, which advances the clock.
            (
                integrate::extrapolate_density
                    .after(integrate::predict_half_step)
                    .in_set(StepStage::Predict),
                integrate::extrapolate_density
                    .after(integrate::correct_full_step)
                    .in_set(StepStage::Correct),
            ),
        );
    }
}

/// Wall boundary particles (E8), and the contact that keeps fluid out of the walls after
/// both half-steps.
pub struct WallPlugin;

impl Plugin for WallPlugin {
    fn build(&self, world: &mut World) {
        add_systems(
            world,
            EvaluateForces,
            walls::extrapolate_wall_particles.in_set(ForceStage::WallExtrapolation),
        );
        add_systems(
            world,
            Step,
            (
                walls::keep_fluid_out_of_walls.in_set(StepStage::ConstrainHalf),
                walls::keep_fluid_out_of_walls.in_set(StepStage::Constrain),
            ),
        );
    }
}

/// The flat-bed momentum equation (E5).
pub struct MomentumPlugin;

impl Plugin for MomentumPlugin {
    fn build(&self, world: &mut World) {
        add_systems(
            world,
            EvaluateForces,
            momentum::compute_momentum.in_set(ForceStage::Forces),
        );
    }
}

/// A bed that is not flat: its sampling (E6) and the slope term of the scene's model (E5).
pub struct BedPlugin(pub BedModel);

impl Plugin for BedPlugin {
    fn build(&self, world: &mut World) {
        add_systems(
            world,
            EvaluateForces,
            bed::sample_bed.in_set(ForceStage::BedSampling),
        );
        match self.0 {
            BedModel::Classical => add_systems(
                world,
                EvaluateForces,
                bed::add_classical_bed_slope.in_set(ForceStage::BedForces),
            ),
            BedModel::FollowingBed => add_systems(
                world,
                EvaluateForces,
                bed::add_bed_following_slope.in_set(ForceStage::BedForces),
            ),
        }
    }
}

/// Manning friction (E7), with n sampled from the bed particles when it is a map.
pub struct FrictionPlugin {
    /// Manning's n comes from a raster, sampled at each column (E6).
    pub roughness_map: bool,
}

impl Plugin for FrictionPlugin {
    fn build(&self, world: &mut World) {
        add_systems(
            world,
            Step,
            friction::apply_manning_friction.in_set(StepStage::Friction),
        );
        if self.roughness_map {
            add_systems(
                world,
                EvaluateForces,
                friction::sample_manning.in_set(ForceStage::BedSampling),
            );
        }
    }
}

/// Gates removed at their time (stage 1). Its keyframe section is the wall pieces
/// removed, batch by batch in the order they went.
pub struct GatePlugin(pub gates::RemovableGates);

impl PluginState for GatePlugin {
    fn name(&self) -> &'static str {
        "gates"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        section(&world.resource::<WallGeometry>().removals())
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        let removed: Vec<Vec<u32>> = from_section(self, saved)?;
        // The set-up has removed the gates due at t = 0 already.
        let done = world.resource::<WallGeometry>().removals().len();
        for batch in removed.iter().skip(done) {
            gates::remove_pieces(world, batch);
        }
        Ok(())
    }
}

impl Plugin for GatePlugin {
    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }

    fn build(&self, world: &mut World) {
        world.insert_resource(self.0.clone());
        add_systems(
            world,
            EvaluateForces,
            gates::remove_opened_gates.in_set(ForceStage::Kinematics),
        );
    }
}

/// Walls that move along a path, sliding gates among them (stages 1 and 4).
pub struct WallMotionPlugin(pub wall_motion::WallMotions);

impl Plugin for WallMotionPlugin {
    fn build(&self, world: &mut World) {
        world.insert_resource(self.0.clone());
        add_systems(
            world,
            EvaluateForces,
            (
                wall_motion::move_walls
                    .after(gates::remove_opened_gates)
                    .in_set(ForceStage::Kinematics),
                wall_motion::mirror_about_wall_motion
                    .after(walls::extrapolate_wall_particles)
                    .in_set(ForceStage::WallExtrapolation),
            ),
        );
    }
}

/// Open boundaries: their buffers filled for the water as spawned, moved (stage 1) and
/// given the imposed state (stage 4), and the particles exchanged after each step. Its
/// keyframe section is [`open_boundaries::OpenKeyframe`].
pub struct OpenBoundaryPlugin(pub Scene);

impl PluginState for OpenBoundaryPlugin {
    fn name(&self) -> &'static str {
        "open_boundaries"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        section(&open_boundaries::keyframe::save(world))
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        open_boundaries::keyframe::restore(world, &from_section(self, saved)?)
    }
}

impl Plugin for OpenBoundaryPlugin {
    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }

    fn build(&self, world: &mut World) {
        let boundaries = open_boundaries::OpenBoundaries::of(
            &self.0,
            world.resource::<swesph_engine::scene::Discretisation>(),
            world.get_resource::<swesph_engine::bed::BedFit>(),
        );
        world.insert_resource(boundaries);
        world.init_resource::<swesph_engine::resources::MassBudget>();
        open_boundaries::fill_buffers(world);
        add_systems(
            world,
            EvaluateForces,
            (
                open_boundaries::advance_buffers
                    .after(gates::remove_opened_gates)
                    .after(wall_motion::move_walls)
                    .in_set(ForceStage::Kinematics),
                open_boundaries::impose_buffer_state
                    .after(walls::extrapolate_wall_particles)
                    .after(wall_motion::mirror_about_wall_motion)
                    .in_set(ForceStage::WallExtrapolation),
            ),
        );
        add_systems(
            world,
            Step,
            open_boundaries::exchange_particles.in_set(StepStage::Exchange),
        );
    }
}

/// Adaptive resolution (E14): columns split (and, where the scene asks, merge) to their
/// target spacing after each step.
/// Its keyframe section is the number of columns (the fluid table is rebuilt at that
/// size) and the splits so far.
pub struct RefinementPlugin(pub refinement::TargetSpacing);

/// [`RefinementPlugin`]'s keyframe section.
#[derive(Serialize, Deserialize)]
struct RefinementState {
    fluid_columns: usize,
    counts: refinement::Refinements,
}

impl PluginState for RefinementPlugin {
    fn name(&self) -> &'static str {
        "refinement"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        let mut q = world.query_filtered::<(), With<FluidColumn>>();
        section(&RefinementState {
            fluid_columns: q.iter(world).len(),
            counts: *world.resource::<refinement::Refinements>(),
        })
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        let saved: RefinementState = from_section(self, saved)?;
        reset_fluid_columns(world, saved.fluid_columns);
        world.insert_resource(saved.counts);
        Ok(())
    }
}

impl Plugin for RefinementPlugin {
    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }

    fn build(&self, world: &mut World) {
        world.insert_resource(self.0.clone());
        world.init_resource::<refinement::Refinements>();
        add_systems(
            world,
            Step,
            refinement::split_columns.in_set(StepStage::Refine),
        );
        if self.0.merging() {
            add_systems(
                world,
                Step,
                (refinement::merge_columns)
                    .before(refinement::split_columns)
                    .in_set(StepStage::Refine),
            );
        }
        add_systems(
            world,
            EvaluateForces,
            (refinement::grade_smoothing_laws)
                .before(density::solve_density)
                .in_set(ForceStage::Density),
        );
    }
}

/// The predictor-corrector, its time step (E9) and the stability check.
pub struct IntegratorPlugin;

impl Plugin for IntegratorPlugin {
    fn build(&self, world: &mut World) {
        add_systems(
            world,
            Step,
            (
                integrate::choose_time_step.in_set(StepStage::TimeStep),
                integrate::predict_half_step.in_set(StepStage::Predict),
                integrate::correct_full_step.in_set(StepStage::Correct),
                stability::check_stability.in_set(StepStage::Diagnostics),
            ),
        );
    }
}

/// The plugins a scene needs.
pub fn plugins_for(scene: &Scene) -> Vec<Arc<dyn Plugin>> {
    let mut plugins: Vec<Arc<dyn Plugin>> = vec![Arc::new(DensityPlugin)];
    if !scene.wall_pieces().is_empty() {
        plugins.push(Arc::new(WallPlugin));
    }
    let removable = gates::RemovableGates::of(scene);
    if !removable.0.is_empty() {
        plugins.push(Arc::new(GatePlugin(removable)));
    }
    let motions = wall_motion::WallMotions::of(scene);
    if !motions.0.is_empty() {
        plugins.push(Arc::new(WallMotionPlugin(motions)));
    }
    if !scene.open_boundaries.is_empty() {
        plugins.push(Arc::new(OpenBoundaryPlugin(scene.clone())));
    }
    plugins.push(Arc::new(MomentumPlugin));
    if scene.bed.elevation != Elevation::Flat {
        plugins.push(Arc::new(BedPlugin(scene.bed.model)));
    }
    if let Some(roughness) = &scene.bed.manning {
        plugins.push(Arc::new(FrictionPlugin {
            roughness_map: matches!(roughness, Roughness::Raster { .. }),
        }));
    }
    if !scene.source_terms.is_empty() {
        let terms = scene.source_terms.clone();
        plugins.push(Arc::new(source_terms::SourceTermsPlugin(terms)));
    }
    if let Some(resolution) = &scene.resolution {
        let target = refinement::TargetSpacing::of(scene, resolution);
        plugins.push(Arc::new(RefinementPlugin(target)));
    }
    plugins.push(Arc::new(IntegratorPlugin));
    plugins
}

/// Installs the schedules and `plugins` (the scene's, then any a program adds) into a
/// world already spawned from `scene`, then settles the initial state. The density solve and the wall extrapolation
/// depend on each other, so the walls first take the depth of the fluid as spawned (the
/// scene's depth), and the force evaluation then runs a few times before the first step.
pub fn prepare(world: &mut World, plugins: &[Arc<dyn Plugin>]) {
    install_schedules(world);
    for plugin in plugins {
        plugin.build(world);
    }
    if let Err(e) = initialize_schedules(world) {
        panic!("the plugins leave the order of systems open; order them (.before, .after): {e}");
    }
    world
        .run_system_once(neighbours::refresh_neighbour_lists)
        .expect("the grid system runs");
    world
        .run_system_once(walls::extrapolate_wall_particles)
        .expect("the wall system runs");
    for _ in 0..3 {
        world.run_schedule(EvaluateForces);
    }
}
