//! Keyframes: the state of a simulation between two steps, saved and put back so that a
//! resumed run continues bit for bit. A keyframe is the particles (every component a
//! step reads before it writes, in table order), the clock and the output schedule, and
//! one section per plugin with state of its own ([`PluginState`]).

use bevy_ecs::prelude::*;
use bevy_ecs::system::RunSystemOnce;
use glam::DVec2;
use swesph_engine::bed::BedFit;
use swesph_engine::components::{
    Alpha, Density, FluidColumn, Mass, Position, SmoothingLaw, SmoothingLength, SphState, Velocity,
    WallParticle,
};
use swesph_engine::record::{Keyframe, ParticleState};
use swesph_engine::resources::{Numerics, SimClock};
use swesph_engine::scene::domain;
use swesph_engine::schedule::PluginState;

use super::Simulation;

/// x, v, m, rho, h and alpha, to set (the mutable [`SphState`]).
pub(crate) type StateRowMut = (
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

impl Simulation {
    /// The state between two steps, for continuing the run later ([`Keyframe`]).
    pub fn keyframe(&mut self) -> Keyframe {
        let clock = self.clock();
        let mut fluid = ParticleState::default();
        let (mut law_scale, mut law_max) = (Vec::new(), Vec::new());
        let mut q = (self.world).query_filtered::<(SphState, &SmoothingLaw), With<FluidColumn>>();
        for (row, law) in q.iter(&self.world) {
            push_state(&mut fluid, row);
            law_scale.push(law.scale);
            law_max.push(law.max);
        }
        let mut walls = ParticleState::default();
        let mut q =
            (self.world).query_filtered::<SphState, (With<WallParticle>, Without<FluidColumn>)>();
        for row in q.iter(&self.world) {
            push_state(&mut walls, row);
        }
        let sections = (self.plugins.iter())
            .filter_map(|p| p.state())
            .map(|state| (state.name().to_string(), state.save(&mut self.world)))
            .collect();
        Keyframe {
            time: clock.time,
            step: clock.step,
            dt: clock.dt,
            next_frame: self.next_frame,
            next_gauge: self.next_gauge,
            next_keyframe: self.next_keyframe,
            fluid,
            walls,
            law_scale,
            law_max,
            sections,
            inundation: None,
        }
    }

    /// Refuses a keyframe with a particle further from the scene's fluid and walls than
    /// any column could have gone by its time at the speed limit (a wall particle moved to
    /// 1e308 m made the neighbour grid's cell count wrap round, a panic).
    fn within_reach(&self, k: &Keyframe) -> Result<(), String> {
        let (lo, hi) = domain(&self.scene);
        let speed = self.world.resource::<Numerics>().max_speed;
        let margin = speed * k.time + 10.0 * self.scene.numerics.particle_spacing;
        let out = |s: &ParticleState| {
            (0..s.x.len()).find(|&i| {
                let p = DVec2::new(s.x[i], s.y[i]);
                p.cmplt(lo - margin).any() || p.cmpgt(hi + margin).any()
            })
        };
        for (kind, state) in [("fluid", &k.fluid), ("wall", &k.walls)] {
            if let Some(i) = out(state) {
                return Err(format!(
                    "the keyframe puts {kind} particle {i} at ({:?}, {:?}) m, beyond where the scene's water can reach by t = {} s",
                    state.x[i], state.y[i], k.time
                ));
            }
        }
        Ok(())
    }

    /// Puts this freshly made simulation of the keyframe's scene, built with the same
    /// plugins, into the keyframe's state: each plugin's section first (in the order
    /// the plugins were installed), then the particles and the clock.
    pub fn restore(&mut self, k: &Keyframe) -> Result<(), String> {
        let states: Vec<&dyn PluginState> = self.plugins.iter().filter_map(|p| p.state()).collect();
        if let Some(name) = (k.sections.keys()).find(|n| !states.iter().any(|s| s.name() == *n)) {
            return Err(format!(
                "the keyframe holds the state of a plugin \"{name}\" that this run does not have; resume it with the plugins it was made with"
            ));
        }
        for state in states {
            let saved = k.sections.get(state.name()).ok_or_else(|| {
                format!(
                    "the keyframe holds no state of the plugin \"{}\" (a keyframe of an older swesph, or a run made without it)",
                    state.name()
                )
            })?;
            state.restore(&mut self.world, saved)?;
        }
        self.within_reach(k)?;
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
            *law = SmoothingLaw::new(k.law_scale[i], k.law_max[i]);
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
        (self.next_frame, self.next_gauge, self.next_keyframe) =
            (k.next_frame, k.next_gauge, k.next_keyframe);
        self.sample_bed_now()
    }

    /// The bed under each column where it is now (E6), which the steps sample before
    /// they read it: for the outputs before the next step.
    pub(crate) fn sample_bed_now(&mut self) -> Result<(), String> {
        if !self.world.contains_resource::<BedFit>() {
            return Ok(());
        }
        (self.world.run_system_once(crate::bed::sample_bed)).map_err(|e| e.to_string())?;
        Ok(())
    }
}
