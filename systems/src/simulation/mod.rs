//! The run driver: a world built from a scene, stepped to the end time with steps that
//! land on output times, with frames, gauge samples and diagnostics written on their
//! schedules and a stop with a clear message when the run goes unstable.

use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::bed::BedFit;
use swesph_engine::components::{
    Alpha, BedSample, Density, FluidColumn, Mass, Position, SmoothingLaw, SmoothingLength,
    Velocity, Volume, WallAnchor, WallParticle, fluid_column, wall_particle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::record::{
    Diagnostics, GaugeSample, Keyframe, LineSample, OpenKeyframe, ParticleFrame, ParticleState,
};
use swesph_engine::resources::{
    Instability, MassBudget, Physics, SimClock, StepStats, WallGeometry,
};
use swesph_engine::scene::{Scene, SpawnReport, spawn_fluid_columns, spawn_scene};
use swesph_engine::schedule::Plugin;
use swesph_engine::schedule::Step;

use crate::open_boundaries::OpenBoundaries;

mod foxglove;

/// A scene's world, ready to step.
pub struct Simulation {
    pub world: World,
    pub scene: Scene,
    pub spawned: SpawnReport,
    next_frame: f64,
    next_gauge: f64,
    next_keyframe: f64,
}

type StateRow = (
    &'static Position,
    &'static Velocity,
    &'static Mass,
    &'static Density,
    &'static SmoothingLength,
    &'static Alpha,
);

type StateRowMut = (
    &'static mut Position,
    &'static mut Velocity,
    &'static mut Mass,
    &'static mut Density,
    &'static mut SmoothingLength,
    &'static mut Alpha,
);

fn push_state(
    s: &mut ParticleState,
    (x, v, m, rho, h, alpha): (
        &Position,
        &Velocity,
        &Mass,
        &Density,
        &SmoothingLength,
        &Alpha,
    ),
) {
    s.x.push(x.0.x);
    s.y.push(x.0.y);
    s.vx.push(v.0.x);
    s.vy.push(v.0.y);
    s.mass.push(m.0);
    s.density.push(rho.0);
    s.h.push(h.0);
    s.alpha.push(alpha.0);
}

/// One particle's row of [`StateRowMut`], as a query yields it.
type StateRowItem<'a> = (
    Mut<'a, Position>,
    Mut<'a, Velocity>,
    Mut<'a, Mass>,
    Mut<'a, Density>,
    Mut<'a, SmoothingLength>,
    Mut<'a, Alpha>,
);

fn set_state(s: &ParticleState, i: usize, row: StateRowItem) {
    let (mut x, mut v, mut m, mut rho, mut h, mut alpha) = row;
    x.0 = DVec2::new(s.x[i], s.y[i]);
    v.0 = DVec2::new(s.vx[i], s.vy[i]);
    m.0 = s.mass[i];
    rho.0 = s.density[i];
    h.0 = s.h[i];
    alpha.0 = s.alpha[i];
}

/// A scene and the plugins to run it with: those the scene needs
/// ([`crate::plugins::plugins_for`]) and any a program adds, each placing its systems in
/// the named sets of the schedule (a source term in
/// [`ForceStage::SourceTerms`](swesph_engine::schedule::ForceStage::SourceTerms)).
pub struct SimulationBuilder {
    scene: Scene,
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

    /// The scene, for changes before the build (a finer spacing, a later end).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }

    /// Spawns the scene, installs its plugins and then the extra ones, and settles the
    /// initial state ([`crate::plugins::prepare`]).
    pub fn build(self) -> Simulation {
        let mut world = World::new();
        let spawned = spawn_scene(&mut world, &self.scene);
        crate::plugins::prepare(&mut world, &self.scene, &self.extra);
        Simulation {
            world,
            scene: self.scene,
            spawned,
            next_frame: 0.0,
            next_gauge: 0.0,
            next_keyframe: 0.0,
        }
    }
}

/// What a step produced for the writers.
#[derive(Clone, Copy, Debug, Default)]
pub struct Due {
    pub frame: bool,
    pub gauges: bool,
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

    pub fn clock(&self) -> SimClock {
        *self.world.resource::<SimClock>()
    }

    pub fn end_time(&self) -> f64 {
        self.scene.end_time
    }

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
    /// unstable.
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

    /// The fluid state as a frame.
    pub fn frame(&mut self) -> ParticleFrame {
        let clock = self.clock();
        let rho_w = self.world.resource::<Physics>().water_density;
        let mut q = self.world.query_filtered::<(
            &Position,
            &Velocity,
            &Density,
            &SmoothingLength,
            &Mass,
            Option<&BedSample>,
        ), With<FluidColumn>>();
        let mut f = ParticleFrame {
            time: clock.time,
            step: clock.step,
            x: Vec::new(),
            y: Vec::new(),
            depth: Vec::new(),
            vx: Vec::new(),
            vy: Vec::new(),
            h: Vec::new(),
            mass: Vec::new(),
            bed: Vec::new(),
        };
        for (x, v, rho, h, m, bed) in q.iter(&self.world) {
            f.x.push(x.0.x);
            f.y.push(x.0.y);
            f.depth.push(rho.0 / rho_w);
            f.vx.push(v.0.x);
            f.vy.push(v.0.y);
            f.h.push(h.0);
            f.mass.push(m.0);
            f.bed.push(bed.map_or(0.0, |b| b.0.elevation));
        }
        f
    }

    /// Depth and velocity at each gauge: the Shepard-normalised SPH interpolation of
    /// [`crate::metrics::shepard_sample`].
    pub fn gauge_sample(&mut self) -> GaugeSample {
        let frame = self.frame();
        let sample = self.sampler(&frame);
        let samples: Vec<_> = (self.scene.outputs.gauges.iter())
            .map(|g| sample(g.position))
            .collect();
        GaugeSample {
            time: frame.time,
            depth: samples.iter().map(|s| s.depth).collect(),
            vx: samples.iter().map(|s| s.velocity.x).collect(),
            vy: samples.iter().map(|s| s.velocity.y).collect(),
        }
    }

    /// Every line gauge sampled as the point gauges are. The water surface is
    /// interpolated as a whole (so a lake at rest reads level up to its shore), and is
    /// the bed, as the fluid sees it (E6), where the line is dry or the interpolated
    /// surface would lie below it.
    pub fn line_samples(&mut self) -> Vec<LineSample> {
        let frame = self.frame();
        let sample = self.sampler(&frame);
        let fit = self.world.get_resource::<BedFit>();
        let bed_at = |p| fit.and_then(|f| f.at(p)).map_or(0.0, |b| b.elevation);
        (self.scene.outputs.lines.iter().enumerate())
            .map(|(i, line)| {
                let mut out = LineSample {
                    time: frame.time,
                    line: i as u32,
                    x: Vec::new(),
                    y: Vec::new(),
                    depth: Vec::new(),
                    surface: Vec::new(),
                    vx: Vec::new(),
                    vy: Vec::new(),
                };
                for p in line.positions() {
                    let s = sample(p);
                    out.x.push(p.x);
                    out.y.push(p.y);
                    out.depth.push(s.depth);
                    out.surface.push(s.surface.max(bed_at(p)));
                    out.vx.push(s.velocity.x);
                    out.vy.push(s.velocity.y);
                }
                out
            })
            .collect()
    }

    /// Depth and velocity at a point of `frame`.
    fn sampler<'f>(
        &self,
        frame: &'f ParticleFrame,
    ) -> impl Fn(DVec2) -> crate::metrics::PointSample + 'f {
        let physics = *self.world.resource::<Physics>();
        move |p| crate::metrics::shepard_sample(frame, &physics.kernel, physics.water_density, p)
    }

    /// The state between two steps, for continuing the run later ([`Keyframe`]).
    pub fn keyframe(&mut self) -> Keyframe {
        let clock = self.clock();
        let mut fluid = ParticleState::default();
        let (mut law_scale, mut law_max) = (Vec::new(), Vec::new());
        let mut q = (self.world).query_filtered::<(StateRow, &SmoothingLaw), With<FluidColumn>>();
        for (row, law) in q.iter(&self.world) {
            push_state(&mut fluid, row);
            law_scale.push(law.scale);
            law_max.push(law.max);
        }
        let mut walls = ParticleState::default();
        let mut q =
            (self.world).query_filtered::<StateRow, (With<WallParticle>, Without<FluidColumn>)>();
        for row in q.iter(&self.world) {
            push_state(&mut walls, row);
        }
        Keyframe {
            time: clock.time,
            step: clock.step,
            dt: clock.dt,
            next_frame: self.next_frame,
            next_gauge: self.next_gauge,
            next_keyframe: self.next_keyframe,
            forced_rebuilds: self.world.resource::<StepStats>().forced_rebuilds,
            removed_pieces: (self.world.get_resource::<WallGeometry>())
                .map_or_else(Vec::new, |g| g.removals().to_vec()),
            fluid,
            walls,
            law_scale,
            law_max,
            open: self.open_keyframe(),
            lists_built_from: self.world.resource::<NeighbourGrid>().built_from(),
        }
    }

    /// The open boundaries' part of a keyframe, if the scene has any.
    fn open_keyframe(&mut self) -> Option<OpenKeyframe> {
        self.world.get_resource::<OpenBoundaries>()?;
        let mut q = (self.world)
            .query_filtered::<(Entity, &WallAnchor, &Volume), (With<WallParticle>, Without<FluidColumn>)>();
        let mut k = OpenKeyframe::default();
        let mut rows = std::collections::HashMap::new();
        for (row, (e, anchor, volume)) in q.iter(&self.world).enumerate() {
            rows.insert(e, row as u32);
            k.wall_rest_x.push(anchor.rest.x);
            k.wall_rest_y.push(anchor.rest.y);
            k.wall_piece.push(anchor.piece.map_or(-1, i64::from));
            k.wall_volume.push(volume.0);
        }
        k.buffers = (self.world.resource::<OpenBoundaries>()).snapshot(|e| rows[&e]);
        let budget = *self.world.resource::<MassBudget>();
        (k.mass_created, k.mass_removed) = (budget.created, budget.removed);
        (k.particles_created, k.particles_removed) =
            (budget.particles_created, budget.particles_removed);
        Some(k)
    }

    /// Rebuilds the fluid and wall tables of a scene with open boundaries with the
    /// keyframe's particle counts and the walls' anchors, in the keyframe's order, and
    /// restores the buffers and the mass budget; `restore` then sets the particles'
    /// state.
    fn restore_open(&mut self, k: &Keyframe) -> Result<(), String> {
        let open = k
            .open
            .as_ref()
            .ok_or("the keyframe holds no open-boundary state")?;
        let n = k.walls.x.len();
        if [
            open.wall_rest_x.len(),
            open.wall_piece.len(),
            open.wall_volume.len(),
        ] != [n; 3]
        {
            return Err("the keyframe's wall anchors do not match its walls".into());
        }
        let mut q = self
            .world
            .query_filtered::<Entity, Or<(With<FluidColumn>, With<WallParticle>)>>();
        let old: Vec<Entity> = q.iter(&self.world).collect();
        for e in old {
            self.world.despawn(e);
        }
        let w = &k.walls;
        let walls: Vec<Entity> = (0..n)
            .map(|i| {
                let piece = u32::try_from(open.wall_piece[i]).ok();
                let rest = DVec2::new(open.wall_rest_x[i], open.wall_rest_y[i]);
                let wall = wall_particle(rest, w.h[i], open.wall_volume[i], piece);
                self.world.spawn(wall).id()
            })
            .collect();
        // As many columns as the keyframe holds; `restore` then sets their state.
        let law = SmoothingLaw {
            scale: 0.0,
            max: 0.0,
        };
        let blank = fluid_column(DVec2::ZERO, DVec2::ZERO, 0.0, 0.0, 0.0, law);
        spawn_fluid_columns(&mut self.world, vec![blank; k.fluid.x.len()]);
        (self.world.resource_mut::<OpenBoundaries>()).restore(&open.buffers, &walls)?;
        *self.world.resource_mut::<MassBudget>() = MassBudget {
            created: open.mass_created,
            removed: open.mass_removed,
            particles_created: open.particles_created,
            particles_removed: open.particles_removed,
        };
        self.world.resource_mut::<NeighbourGrid>().invalidate();
        Ok(())
    }

    /// Puts this freshly made simulation of the keyframe's scene into the keyframe's state.
    pub fn restore(&mut self, k: &Keyframe) -> Result<(), String> {
        // The set-up has removed the gates due at t = 0 already.
        let done = (self.world.get_resource::<WallGeometry>()).map_or(0, |g| g.removals().len());
        for batch in k.removed_pieces.iter().skip(done) {
            crate::gates::remove_pieces(&mut self.world, batch);
        }
        if !self.scene.open_boundaries.is_empty() {
            self.restore_open(k)?;
        }
        let mut q =
            (self.world).query_filtered::<(StateRowMut, &mut SmoothingLaw), With<FluidColumn>>();
        let n = q.iter(&self.world).count();
        if n != k.fluid.x.len() {
            return Err(format!(
                "the keyframe holds {} fluid particles, the scene makes {n}",
                k.fluid.x.len()
            ));
        }
        for (i, (row, mut law)) in q.iter_mut(&mut self.world).enumerate() {
            set_state(&k.fluid, i, row);
            *law = SmoothingLaw {
                scale: k.law_scale[i],
                max: k.law_max[i],
            };
        }
        let mut q = (self.world)
            .query_filtered::<StateRowMut, (With<WallParticle>, Without<FluidColumn>)>();
        let n = q.iter(&self.world).count();
        if n != k.walls.x.len() {
            return Err(format!(
                "the keyframe holds {} wall particles, the scene makes {n}",
                k.walls.x.len()
            ));
        }
        for (i, row) in q.iter_mut(&mut self.world).enumerate() {
            set_state(&k.walls, i, row);
        }
        let mut clock = self.world.resource_mut::<SimClock>();
        (clock.time, clock.step, clock.dt) = (k.time, k.step, k.dt);
        self.world.resource_mut::<StepStats>().forced_rebuilds = k.forced_rebuilds;
        (self.next_frame, self.next_gauge, self.next_keyframe) =
            (k.next_frame, k.next_gauge, k.next_keyframe);
        if let Some(lists) = &k.lists_built_from {
            self.world.resource_mut::<NeighbourGrid>().restore(lists)?;
        }
        Ok(())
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
