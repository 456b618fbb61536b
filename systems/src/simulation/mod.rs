//! The run driver: a world built from a scene, stepped to the end time with steps that
//! land on output times, with frames, gauge samples and diagnostics written on their
//! schedules and a stop with a clear message when the run goes unstable.

use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::components::{BedSample, Density, FluidColumn, Mass, Position, Velocity};
use swesph_engine::record::Diagnostics;
use swesph_engine::resources::{Instability, Physics, SimClock, StepStats};
use swesph_engine::scene::{Discretisation, Scene, SpawnReport, spawn_scene};
use swesph_engine::schedule::{Plugin, Step};

use crate::source_terms::CustomTerms;

mod foxglove;
pub(crate) mod keyframe;
mod samples;

/// A scene's world, ready to step.
pub struct Simulation {
    /// The ECS world: particles, resources, the schedules.
    pub world: World,
    /// The scene as run.
    pub scene: Scene,
    /// What was spawned.
    pub spawned: SpawnReport,
    /// The scene's plugins, then the program's, in the order they were installed.
    plugins: Vec<Arc<dyn Plugin>>,
    /// How many of them are the scene's.
    scene_plugins: usize,
    next_frame: f64,
    next_gauge: f64,
    next_keyframe: f64,
}

/// A scene and the plugins to run it with: those the scene needs
/// ([`crate::plugins::plugins_for`]) and any a program adds, each placing its systems in
/// the named sets of the schedule (a source term in
/// [`ForceStage::SourceTerms`](swesph_engine::schedule::ForceStage::SourceTerms)).
pub struct SimulationBuilder {
    scene: Scene,
    custom: CustomTerms,
    extra: Vec<Arc<dyn Plugin>>,
}

impl SimulationBuilder {
    /// Adds a plugin after the scene's own; a closure `|world: &mut World| ...` is one.
    pub fn plugin(mut self, plugin: impl Plugin + 'static) -> Self {
        self.extra.push(Arc::new(plugin));
        self
    }

    /// Adds plugins shared with other runs (a run and its resumption).
    pub fn plugins(mut self, plugins: impl IntoIterator<Item = Arc<dyn Plugin>>) -> Self {
        self.extra.extend(plugins);
        self
    }

    /// The program's own source terms, for the scene's `Custom` entries to name.
    pub fn custom_terms(mut self, terms: CustomTerms) -> Self {
        self.custom = terms;
        self
    }

    /// The scene, for changes before the build (a finer spacing, a later end).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }

    /// Spawns the scene, installs its plugins (its custom terms' among them) and then
    /// the extra ones, and settles the initial state ([`crate::plugins::prepare`]).
    /// Panics where [`Self::try_build`] fails.
    pub fn build(self) -> Simulation {
        self.try_build().unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Self::build`], or `field: what` where the scene names a custom term the
    /// program has not registered or gives it parameters it cannot read. Panics where
    /// two plugins keep their state under one name: their keyframe sections would clash.
    pub fn try_build(self) -> Result<Simulation, String> {
        let mut plugins = crate::plugins::plugins_for(&self.scene);
        plugins.extend(self.custom.plugins_for(&self.scene)?);
        let scene_plugins = plugins.len();
        plugins.extend(self.extra);
        let mut names: Vec<&str> = plugins
            .iter()
            .filter_map(|p| Some(p.state()?.name()))
            .collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            panic!("two plugins keep their state under the name \"{}\"", w[0]);
        }
        let mut world = World::new();
        let spawned = spawn_scene(&mut world, &self.scene);
        crate::plugins::prepare(&mut world, &plugins);
        Ok(Simulation {
            world,
            scene: self.scene,
            spawned,
            plugins,
            scene_plugins,
            next_frame: 0.0,
            next_gauge: 0.0,
            next_keyframe: 0.0,
        })
    }
}

/// What a step produced for the writers.
#[derive(Clone, Copy, Debug, Default)]
pub struct Due {
    /// A particle frame and diagnostics.
    pub frame: bool,
    /// The point and line gauges.
    pub gauges: bool,
    /// A keyframe.
    pub keyframe: bool,
}

impl Simulation {
    /// Spawns the scene and installs the plugins it needs.
    pub fn new(scene: Scene) -> Self {
        Self::builder(scene).build()
    }

    /// A simulation of `scene` with plugins of the program's own beside the scene's.
    pub fn builder(scene: Scene) -> SimulationBuilder {
        SimulationBuilder {
            scene,
            custom: CustomTerms::default(),
            extra: Vec::new(),
        }
    }

    /// Adds a system to a set of a schedule, for user physics such as a source term.
    pub fn add_systems<M>(
        &mut self,
        label: impl bevy_ecs::schedule::ScheduleLabel,
        systems: impl IntoScheduleConfigs<bevy_ecs::system::ScheduleSystem, M>,
    ) {
        swesph_engine::schedule::add_systems(&mut self.world, label, systems);
    }

    /// The names of the plugins the program added to the scene's ([`Plugin::name`]).
    pub fn program_plugins(&self) -> Vec<String> {
        self.plugins[self.scene_plugins..]
            .iter()
            .map(|p| p.name())
            .collect()
    }

    /// The clock: time, step, dt.
    pub fn clock(&self) -> SimClock {
        *self.world.resource::<SimClock>()
    }

    /// The scene's end time (s).
    pub fn end_time(&self) -> f64 {
        self.scene.end_time
    }

    /// True once the end time is reached.
    pub fn finished(&self) -> bool {
        self.clock().time >= self.scene.end_time
    }

    fn frame_interval(&self) -> f64 {
        self.scene.outputs.frame_interval
    }

    fn gauge_interval(&self) -> f64 {
        self.scene
            .outputs
            .gauge_interval
            .unwrap_or(self.frame_interval())
    }

    /// The outputs due at the current time, advancing their schedules. At t = 0 and at
    /// the end time everything is due.
    pub fn due_outputs(&mut self) -> Due {
        let t = self.clock().time;
        let end = self.finished();
        let mut due = Due::default();
        if t >= self.next_frame || end {
            due.frame = true;
            self.next_frame = next_after(t, self.frame_interval(), self.scene.end_time);
        }
        if self.scene.outputs.has_gauges() && (t >= self.next_gauge || end) {
            due.gauges = true;
            self.next_gauge = next_after(t, self.gauge_interval(), self.scene.end_time);
        }
        // Keyframes are taken at the first step boundary past their time, which the
        // steps do not aim at: a run with keyframes steps as one without.
        let keyframes = self.scene.outputs.keyframe_interval;
        if end || (keyframes.is_some() && t > 0.0 && t >= self.next_keyframe) {
            due.keyframe = true;
            self.next_keyframe = next_after(t, keyframes.unwrap_or(0.0), self.scene.end_time);
        }
        due
    }

    /// Advances one step, ending no later than the next output time; does nothing once
    /// the end time is reached. Returns the instability message if the step went
    /// unstable. A loop that steps to the end calls [`Simulation::due_outputs`] before
    /// each step: that moves the output schedule on, and without it the steps stop at
    /// the first output time and the loop never ends.
    pub fn step(&mut self) -> Result<(), String> {
        if self.finished() {
            return Ok(());
        }
        let stop = self
            .next_frame
            .min(if self.scene.outputs.has_gauges() {
                self.next_gauge
            } else {
                f64::INFINITY
            })
            .min(self.scene.end_time);
        self.world.resource_mut::<SimClock>().next_stop = stop;
        self.world.run_schedule(Step);
        match self.world.resource_mut::<Instability>().message.take() {
            Some(message) => Err(message),
            None => Ok(()),
        }
    }

    /// Takes `other`'s output schedule: when its next frame, gauges and keyframe are due.
    pub(crate) fn follow_outputs_of(&mut self, other: &Simulation) {
        (self.next_frame, self.next_gauge, self.next_keyframe) =
            (other.next_frame, other.next_gauge, other.next_keyframe);
    }

    /// The fluid columns now.
    pub fn fluid_count(&mut self) -> usize {
        let mut q = self.world.query_filtered::<(), With<FluidColumn>>();
        q.iter(&self.world).len()
    }

    /// The water `mass` kg of columns stands for by the depths they read (m^3; m^2 in
    /// 1-D): `Discretisation::water_volume`.
    pub fn water_volume(&self, mass: f64) -> f64 {
        let rho_w = self.world.resource::<Physics>().water_density;
        (self.world.resource::<Discretisation>()).water_volume(mass, rho_w)
    }

    /// Total fluid mass and momentum, summed in particle order.
    pub fn totals(&mut self) -> (f64, DVec2) {
        let mut q = self
            .world
            .query_filtered::<(&Mass, &Velocity), With<FluidColumn>>();
        q.iter(&self.world)
            .fold((0.0, DVec2::ZERO), |(m, p), (mi, vi)| {
                (m + mi.0, p + mi.0 * vi.0)
            })
    }

    /// The fluid's centre of mass (m).
    pub fn centre_of_mass(&mut self) -> DVec2 {
        let mut q = (self.world).query_filtered::<(&Mass, &Position), With<FluidColumn>>();
        let (m, mx) = q
            .iter(&self.world)
            .fold((0.0, DVec2::ZERO), |(m, mx), (mi, xi)| {
                (m + mi.0, mx + mi.0 * xi.0)
            });
        mx / m
    }

    /// Mass, momentum, energy and the solver's figures now.
    pub fn diagnostics(&mut self) -> Diagnostics {
        let clock = self.clock();
        let stats = *self.world.resource::<StepStats>();
        let (mass, momentum) = self.totals();
        let energy = self.energy();
        Diagnostics {
            time: clock.time,
            step: clock.step,
            dt: clock.dt,
            mass,
            momentum_x: momentum.x,
            momentum_y: momentum.y,
            newton_iterations_max: stats.newton_iterations_max,
            capped_particles: stats.capped_particles,
            forced_rebuilds: stats.forced_rebuilds,
            energy,
        }
    }

    /// Total energy of the fluid, sum of m (|v|^2 / 2 + g (d / 2 + b)), in particle
    /// order: kinetic energy plus the potential energy of each column about the datum.
    pub fn energy(&mut self) -> f64 {
        let physics = self.world.resource::<Physics>();
        let (g, rho_w) = (physics.gravity, physics.water_density);
        let mut q = self
            .world
            .query_filtered::<(&Mass, &Velocity, &Density, Option<&BedSample>), With<FluidColumn>>(
            );
        q.iter(&self.world).fold(0.0, |e, (m, v, rho, bed)| {
            let b = bed.map_or(0.0, |b| b.0.elevation);
            e + m.0 * (0.5 * v.0.length_squared() + g * (0.5 * rho.0 / rho_w + b))
        })
    }
}

/// The first multiple of `interval` after t, or the end when the interval is zero.
fn next_after(t: f64, interval: f64, end: f64) -> f64 {
    if interval <= 0.0 {
        return end;
    }
    let k = (t / interval + 1e-9).floor() + 1.0;
    (k * interval).min(end)
}
