//! Open boundaries (Vacondio et al. 2012, J. Hydraul. Eng. 138; method.md "Open
//! boundaries"). Behind each boundary segment a buffer of a few layers of particles, on
//! the scene's lattice continued past the segment (so that still water sees no seam),
//! stands in for the water outside. Buffer particles are wall
//! boundary particles whose depth and velocity are imposed rather than extrapolated, so
//! the density sum (E2) and the momentum equation (E5) of the columns beside the
//! boundary see the imposed state. The whole buffer moves rigidly along the boundary's
//! normal at the imposed normal velocity:
//! - `advance_buffers` (stage 1) places it for the current time;
//! - `impose_buffer_state` (stage 4) sets its depth, velocity and mass from the
//!   boundary's condition and the interior state next to the segment;
//! - `exchange_particles` (step stage `Exchange`) turns the buffer particles that have
//!   crossed into the domain into fluid columns and the columns that have crossed out of
//!   it into buffer particles, removes the buffer particles left behind the buffer's
//!   depth, fills the ground the buffer opens behind it as it moves in (with the
//!   lattice, moved as the buffer has), and counts the mass
//!   in [`MassBudget`]. A column that leaves joins the buffer where it is, rather than
//!   vanishing beside new buffer particles: rows made at the front for an outflow sat on the
//!   columns still leaving, and a boundary whose velocity changed sign pumped water in.
//!
//! The conditions take the normal velocity u and depth d of the buffer from the Riemann
//! invariants u +- 2 sqrt(g d) along the inward normal: the outgoing one, u - 2c, is the
//! interior's; the incoming one is imposed (a level, a discharge, or still water outside).

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::bed::BedFit;
use swesph_engine::components::{
    Alpha, Density, FluidColumn, Mass, Position, SmoothingLaw, Velocity, WallAnchor, WallParticle,
    fluid_column, wall_particle,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::resources::{MassBudget, Physics, SimClock};
use swesph_engine::scene::{
    BoundaryCondition, BoundaryFrame, Discretisation, Lattice, OpenBoundary, Scene, Shape,
    spawn_fluid_columns,
};

pub mod keyframe;

use crate::distributed::Ranks;
use crate::distributed::rows::Renumbering;

pub use keyframe::{BufferKeyframe, OpenKeyframe};

/// How far behind the segment, in units of h0, a column must be to have left: lattice
/// sites on the segment itself stay fluid when round-off moves them (1e-17 m in still
/// water), rather than leaving and joining the buffer.
const LINE_TOLERANCE: f64 = 1e-9;

/// How deep a strip, in lattice pitches, the sites are counted over for a segment's
/// width: the count is within one column of sites of the strip's, 1e-3 of it.
const LATTICE_WIDTH_STRIP: f64 = 1000.0;

/// Below this depth (m) a buffer is dry: it carries no mass and does not move.
const DRY_DEPTH: f64 = 1e-6;

/// Depth, normal velocity (into the domain) and alpha (E4) of water beside a boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WaterState {
    /// d (m).
    pub depth: f64,
    /// u along the inward normal (m/s).
    pub normal_velocity: f64,
    /// alpha (E4).
    pub alpha: f64,
}

/// The buffer's depth and normal velocity under `condition` at time t, given the
/// interior state beside the boundary, the bed elevation there and the segment's width
/// (1 in 1-D).
pub fn buffer_state(
    condition: &BoundaryCondition,
    t: f64,
    interior: WaterState,
    bed: f64,
    width: f64,
    gravity: f64,
) -> (f64, f64) {
    let celerity = |d: f64| (gravity * d.max(0.0)).sqrt();
    let (ui, ci) = (interior.normal_velocity, celerity(interior.depth));
    let (depth, u) = match condition {
        // The outgoing invariant: u - 2 c = u_i - 2 c_i.
        BoundaryCondition::Level(level) => {
            let d = level.at(t) - bed;
            (d, ui + 2.0 * (celerity(d) - ci))
        }
        // At the interior's depth, but no less than the critical depth (q^2/g)^(1/3)
        // that a discharge entering dry ground runs at.
        BoundaryCondition::Discharge(discharge) => {
            let q = discharge.at(t) / width;
            let d = interior.depth.max((q * q / gravity).cbrt());
            (d, q / d)
        }
        BoundaryCondition::Outflow => (interior.depth, ui),
        // Incoming u + 2c = 2 c0 of still water at `level`; outgoing u - 2c = u_i - 2 c_i.
        BoundaryCondition::NonReflecting { level } => {
            let (incoming, outgoing) = (2.0 * celerity(level - bed), ui - 2.0 * ci);
            let c = (0.25 * (incoming - outgoing)).max(0.0);
            (c * c / gravity, 0.5 * (incoming + outgoing))
        }
    };
    if depth < DRY_DEPTH {
        (0.0, 0.0)
    } else {
        (depth, u)
    }
}

/// One open boundary's buffer.
#[derive(Clone, Debug)]
pub struct Buffer {
    /// Where the segment and its buffer lie.
    pub frame: BoundaryFrame,
    condition: BoundaryCondition,
    switch: Option<(f64, BoundaryCondition)>,
    lattice: Lattice,
    /// Width of the segment for a discharge: the lattice's (`lattice_width`), 1 in 1-D.
    width: f64,
    /// Volume, smoothing length and h cap of a buffer particle and of the columns it
    /// becomes.
    volume: f64,
    h0: f64,
    h_max: f64,
    /// Bed elevation beside the segment's middle.
    bed: f64,
    /// How far the lattice has moved along the normal since the start (m), and when it
    /// was last moved.
    offset: f64,
    moved_at: f64,
    /// The imposed state, with alpha from the interior.
    pub state: WaterState,
    /// The buffer particles; each one's `WallAnchor::rest` is where it lies at offset 0.
    particles: Vec<Entity>,
    /// How far behind the segment (a normal coordinate at offset 0, negative) the
    /// lattice has been filled.
    filled_to: f64,
    /// Fluid mass that came in and went out through this boundary since its buffer was
    /// built (kg): over a resumed run, since it resumed.
    pub inflow: f64,
    /// See `inflow`.
    pub outflow: f64,
}

impl Buffer {
    fn condition_at(&self, t: f64) -> &BoundaryCondition {
        match &self.switch {
            Some((at, to)) if t >= *at => to,
            _ => &self.condition,
        }
    }

    /// Where a particle resting at `rest` lies now.
    fn place(&self, rest: DVec2) -> DVec2 {
        rest + self.offset * self.frame.normal
    }

    /// Calls `each` with the scene lattice's sites (at offset 0) across the segment's
    /// span with normal coordinate in [from, to).
    fn each_site(&self, from: f64, to: f64, mut each: impl FnMut(DVec2)) {
        let f = &self.frame;
        let margin = self.lattice.pitch();
        let corner = |a: f64, n: f64| f.origin + a * f.along + n * f.normal;
        let (a0, a1, n0, n1) = (-margin, f.length + margin, from - margin, to + margin);
        let cover = if f.length == 0.0 {
            let (x0, x1) = (corner(0.0, n0).x, corner(0.0, n1).x);
            Shape::Box {
                min: DVec2::new(x0.min(x1), 0.0),
                max: DVec2::new(x0.max(x1), 0.0),
            }
        } else {
            Shape::Polygon {
                points: vec![
                    corner(a0, n0),
                    corner(a1, n0),
                    corner(a1, n1),
                    corner(a0, n1),
                ],
            }
        };
        for p in self.lattice.points_in(&cover) {
            let (n, a) = f.coordinates(p);
            if f.spans(a) && n >= from && n < to {
                each(p);
            }
        }
    }

    /// The sites `each_site` visits.
    fn sites(&self, from: f64, to: f64) -> Vec<DVec2> {
        let mut sites = Vec::new();
        self.each_site(from, to, |p| sites.push(p));
        sites
    }

    /// The width of water whose depth times its normal velocity makes the discharge
    /// through the segment: the lattice sites across the span per unit depth behind
    /// it, times a site's area, counted over a strip LATTICE_WIDTH_STRIP pitches deep
    /// (method.md "Open boundaries"). The span's length itself is off by up to a row of
    /// sites (a 5 m segment at dx 0.1 m holds 0.7 % more).
    fn lattice_width(&self) -> f64 {
        let depth = LATTICE_WIDTH_STRIP * self.lattice.pitch();
        let mut count = 0usize;
        self.each_site(-depth, 0.0, |_| count += 1);
        count as f64 * self.lattice.cell() / depth
    }

    /// Moves the lattice at the imposed velocity up to time t.
    fn advance(&mut self, t: f64) {
        self.offset += self.state.normal_velocity * (t - self.moved_at);
        self.moved_at = t;
    }

    /// How far buffer particle `e` lies inside the domain, where the buffer has moved to.
    fn inward_of(&self, world: &World, e: Entity) -> f64 {
        let rest = world.get::<WallAnchor>(e).map_or(DVec2::ZERO, |a| a.rest);
        self.frame
            .coordinates(rest + self.offset * self.frame.normal)
            .0
    }

    /// Whether a column at x lies behind the segment, in the buffer: it joins it.
    fn takes(&self, x: DVec2) -> bool {
        let (inward, along) = self.frame.coordinates(x);
        let behind = inward < -LINE_TOLERANCE * self.h0 && inward >= -self.frame.buffer;
        behind && self.frame.spans(along)
    }

    /// Sets the imposed state for time t from the interior state beside the segment.
    fn impose(&mut self, t: f64, interior: WaterState, gravity: f64) {
        let (depth, normal_velocity) = buffer_state(
            self.condition_at(t),
            t,
            interior,
            self.bed,
            self.width,
            gravity,
        );
        let alpha = if interior.alpha > 0.0 {
            interior.alpha
        } else {
            1.0
        };
        self.state = WaterState {
            depth,
            normal_velocity,
            alpha,
        };
    }

    fn velocity(&self) -> DVec2 {
        self.state.normal_velocity * self.frame.normal
    }
}

/// Every open boundary's buffer, and the band beside a segment whose columns give the
/// interior state (m).
#[derive(Resource, Clone, Debug)]
pub struct OpenBoundaries {
    /// One per open boundary, in the scene's order.
    pub buffers: Vec<Buffer>,
    band: f64,
}

impl OpenBoundaries {
    /// The buffers of `scene`'s open boundaries, on its lattice (`grid`), empty of
    /// particles and at rest.
    pub fn of(scene: &Scene, grid: &Discretisation, fit: Option<&BedFit>) -> Self {
        let (d, n) = (scene.dimension, &scene.numerics);
        let (dx, h0, lattice) = (grid.spacing, grid.h0, grid.lattice);
        let buffers = (scene.open_boundaries.iter())
            .map(|b: &OpenBoundary| {
                let frame = b.frame(d, dx, grid.h_over_dx);
                let beside =
                    frame.origin + 0.5 * frame.length * frame.along + 0.5 * dx * frame.normal;
                Buffer {
                    frame,
                    condition: b.condition.clone(),
                    switch: b.switch.as_ref().map(|s| (s.at, s.to.clone())),
                    lattice,
                    width: 1.0,
                    volume: grid.calibrated_cell(),
                    h0,
                    h_max: n.max_h_ratio * h0,
                    bed: fit.and_then(|f| f.at(beside)).map_or(0.0, |p| p.elevation),
                    offset: 0.0,
                    moved_at: 0.0,
                    state: WaterState::default(),
                    particles: Vec::new(),
                    filled_to: 0.0,
                    inflow: 0.0,
                    outflow: 0.0,
                }
            })
            .map(|mut buffer: Buffer| {
                if d == 2 {
                    buffer.width = buffer.lattice_width();
                }
                buffer
            })
            .collect();
        Self {
            buffers,
            band: 2.0 * h0,
        }
    }

    /// The buffers' state for a keyframe, their particles named by wall-table row.
    pub fn snapshot(&self, row_of: impl Fn(Entity) -> u32) -> Vec<BufferKeyframe> {
        (self.buffers.iter())
            .map(|b| BufferKeyframe {
                offset: b.offset,
                moved_at: b.moved_at,
                depth: b.state.depth,
                normal_velocity: b.state.normal_velocity,
                alpha: b.state.alpha,
                filled_to: b.filled_to,
                rows: b.particles.iter().map(|&e| row_of(e)).collect(),
            })
            .collect()
    }

    /// Puts the buffers into a keyframe's state; `walls` are the wall particles in
    /// table order.
    pub fn restore(
        &mut self,
        keyframes: &[BufferKeyframe],
        walls: &[Entity],
    ) -> Result<(), String> {
        if keyframes.len() != self.buffers.len() {
            return Err(format!(
                "the keyframe holds {} open boundaries, the scene has {}",
                keyframes.len(),
                self.buffers.len()
            ));
        }
        for (b, k) in self.buffers.iter_mut().zip(keyframes) {
            if let Some(&row) = k.rows.iter().find(|&&r| r as usize >= walls.len()) {
                return Err(format!(
                    "a buffer particle at wall row {row}, beyond the {} walls",
                    walls.len()
                ));
            }
            b.offset = k.offset;
            b.moved_at = k.moved_at;
            b.state = WaterState {
                depth: k.depth,
                normal_velocity: k.normal_velocity,
                alpha: k.alpha,
            };
            b.filled_to = k.filled_to;
            b.particles = k.rows.iter().map(|&r| walls[r as usize]).collect();
        }
        Ok(())
    }

    /// The mean depth, normal velocity and alpha of the columns within the band beside
    /// each segment (zero where none is), summed in particle order.
    fn interior_states(
        &self,
        fluid: impl Iterator<Item = (u64, DVec2, DVec2, f64, f64)>,
        rho_w: f64,
        ranks: Option<&Ranks>,
    ) -> Vec<WaterState> {
        // Each column's depth, normal velocity and alpha, by row, for each buffer.
        let mut shares = vec![Vec::new(); self.buffers.len()];
        for (row, x, v, rho, alpha) in fluid {
            for (buffer, shares) in self.buffers.iter().zip(&mut shares) {
                let (inward, along) = buffer.frame.coordinates(x);
                if inward >= 0.0 && inward <= self.band && buffer.frame.spans(along) {
                    shares.push((row, [rho / rho_w, v.dot(buffer.frame.normal), alpha]));
                }
            }
        }
        // On several ranks, every rank's own columns', in one process's order (E15).
        if let Some(ranks) = ranks {
            shares = shares.into_iter().map(|s| ranks.all_by_row(s)).collect();
        }
        (shares.into_iter())
            .map(|shares| {
                let mut sum = WaterState::default();
                for (_, [depth, u, alpha]) in &shares {
                    sum.depth += depth;
                    sum.normal_velocity += u;
                    sum.alpha += alpha;
                }
                let n = shares.len().max(1) as f64;
                WaterState {
                    depth: sum.depth / n,
                    normal_velocity: sum.normal_velocity / n,
                    alpha: sum.alpha / n,
                }
            })
            .collect()
    }
}

/// Buffer particles' anchors and positions, for moving the buffer.
pub type BufferPlaces<'w, 's> =
    Query<'w, 's, (&'static WallAnchor, &'static mut Position), With<WallParticle>>;

/// Moves each buffer along its normal at its imposed velocity up to the current time.
pub fn advance_buffers(
    clock: Res<SimClock>,
    mut boundaries: ResMut<OpenBoundaries>,
    mut places: BufferPlaces,
) {
    for buffer in &mut boundaries.buffers {
        buffer.advance(clock.time);
        for &e in &buffer.particles {
            if let Ok((anchor, mut x)) = places.get_mut(e) {
                x.0 = buffer.place(anchor.rest);
            }
        }
    }
}

/// What the interior state beside a segment is read from.
pub type InteriorQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Velocity,
        &'static Density,
        &'static Alpha,
    ),
    With<FluidColumn>,
>;

/// What the buffer particles' imposed state is written to.
pub type BufferStateQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static mut Velocity,
        &'static mut Mass,
        &'static mut Density,
        &'static mut Alpha,
    ),
    (With<WallParticle>, Without<FluidColumn>),
>;

/// Imposes each boundary's condition on its buffer particles: depth, velocity, mass
/// rho V, and the interior's alpha (as E8 gives wall particles).
pub fn impose_buffer_state(
    physics: Res<Physics>,
    clock: Res<SimClock>,
    mut boundaries: ResMut<OpenBoundaries>,
    fluid: InteriorQuery,
    mut particles: BufferStateQuery,
    ranks: Option<Res<Ranks>>,
) {
    let ranks = ranks.as_deref();
    let own = (fluid.iter().enumerate()).filter(|&(i, _)| Ranks::counts(ranks, i));
    let interior = boundaries.interior_states(
        own.map(|(i, (x, v, rho, a))| {
            let row = ranks.map_or(i as u64, |r| r.global_row(i));
            (row, x.0, v.0, rho.0, a.0)
        }),
        physics.water_density,
        ranks,
    );
    for (buffer, interior) in boundaries.buffers.iter_mut().zip(interior) {
        buffer.impose(clock.time, interior, physics.gravity);
        let rho = physics.water_density * buffer.state.depth;
        for &e in &buffer.particles {
            if let Ok((mut v, mut m, mut density, mut alpha)) = particles.get_mut(e) {
                v.0 = buffer.velocity();
                density.0 = rho;
                m.0 = rho * buffer.volume;
                alpha.0 = buffer.state.alpha;
            }
        }
    }
}

/// Spawns a buffer particle resting at each of `rests` (where it lies at offset 0),
/// placed for the buffer's offset, in the buffer's state.
fn spawn_buffer_particles(
    world: &mut World,
    buffer: &mut Buffer,
    rests: impl IntoIterator<Item = DVec2>,
    rho_w: f64,
) {
    let rho = rho_w * buffer.state.depth;
    for rest in rests {
        let (marker, _, _, _, _, h, _, volume, anchor) =
            wall_particle(rest, buffer.h0, buffer.volume, None);
        let (x, v, m, density, alpha) = (
            Position(buffer.place(rest)),
            Velocity(buffer.velocity()),
            Mass(rho * buffer.volume),
            Density(rho),
            Alpha(buffer.state.alpha),
        );
        let e = (world.spawn((marker, x, v, m, density, h, alpha, volume, anchor))).id();
        buffer.particles.push(e);
    }
}

/// Fills the lattice from where it was filled to down to the buffer's depth behind the
/// segment, as the buffer has moved; a buffer that moved out has lost that ground.
fn fill_behind(world: &mut World, buffer: &mut Buffer, rho_w: f64) -> bool {
    let deepest = -buffer.frame.buffer - buffer.offset;
    let sites = if deepest < buffer.filled_to {
        buffer.sites(deepest, buffer.filled_to)
    } else {
        Vec::new()
    };
    buffer.filled_to = deepest;
    let made = !sites.is_empty();
    spawn_buffer_particles(world, buffer, sites, rho_w);
    made
}

/// Fills each buffer for the state beside it as spawned: the set-up's part.
pub fn fill_buffers(world: &mut World) {
    let physics = *world.resource::<Physics>();
    let time = world.resource::<SimClock>().time;
    let mut fluid =
        world.query_filtered::<(&Position, &Velocity, &Density, &Alpha), With<FluidColumn>>();
    let states: Vec<_> = (fluid.iter(world).enumerate())
        .map(|(i, (x, v, rho, a))| (i as u64, x.0, v.0, rho.0, a.0))
        .collect();
    world.resource_scope(|world, mut boundaries: Mut<OpenBoundaries>| {
        let interior = boundaries.interior_states(states.into_iter(), physics.water_density, None);
        for (buffer, interior) in boundaries.buffers.iter_mut().zip(interior) {
            buffer.impose(time, interior, physics.gravity);
            buffer.moved_at = time;
            fill_behind(world, buffer, physics.water_density);
        }
    });
}

/// The state of a particle about to change kind.
fn take_state(world: &mut World, e: Entity) -> (DVec2, DVec2, f64, f64, f64) {
    let particle = world.entity(e);
    let state = (
        particle.get::<Position>().map_or(DVec2::ZERO, |x| x.0),
        particle.get::<Velocity>().map_or(DVec2::ZERO, |v| v.0),
        particle.get::<Mass>().map_or(0.0, |m| m.0),
        particle.get::<Density>().map_or(0.0, |r| r.0),
        particle.get::<Alpha>().map_or(1.0, |a| a.0),
    );
    world.despawn(e);
    state
}

/// Whether a buffer particle enters the domain or a column here joins a buffer this step.
fn columns_come_or_go(world: &mut World) -> bool {
    let mut columns = world.query_filtered::<&Position, With<FluidColumn>>();
    let boundaries = world.resource::<OpenBoundaries>();
    let enters = |b: &Buffer| b.particles.iter().any(|&e| b.inward_of(world, e) >= 0.0);
    (boundaries.buffers.iter()).any(|b| enters(b) || columns.iter(world).any(|x| b.takes(x.0)))
}

/// After a step: buffer particles inside the domain become fluid columns with their mass,
/// columns behind a segment join its buffer, buffer particles behind the buffer's depth
/// go, and the ground opened behind a buffer moving in is filled.
pub fn exchange_particles(world: &mut World) {
    let physics = *world.resource::<Physics>();
    let time = world.resource::<SimClock>().time;
    let exponent = 1.0 / physics.dimension as f64;
    let mut budget = *world.resource::<MassBudget>();
    let mut changed = false;
    let mut columns = world.query_filtered::<(Entity, &Position), With<FluidColumn>>();
    let mut boundaries = world.resource_mut::<OpenBoundaries>();
    for buffer in &mut boundaries.buffers {
        buffer.advance(time);
    }
    // On several ranks, the global rows as one process's change, in a step where
    // columns come or go on any rank (E15).
    let renumbered = world.contains_resource::<Ranks>() && {
        let here = columns_come_or_go(world);
        world.resource::<Ranks>().any(here)
    };
    let mut rows = renumbered.then(|| Renumbering::of(world)).flatten();
    world.resource_scope(|world, mut boundaries: Mut<OpenBoundaries>| {
        for buffer in &mut boundaries.buffers {
            // Where each buffer particle is at the step's end: in the domain, in the
            // buffer, or behind it.
            let (mut entering, mut behind) = (Vec::new(), Vec::new());
            let inward: Vec<f64> = (buffer.particles.iter())
                .map(|&e| buffer.inward_of(world, e))
                .collect();
            let (mut inward, depth) = (inward.into_iter(), buffer.frame.buffer);
            buffer.particles.retain(|&e| {
                let inward = inward.next().expect("one a particle");
                let (enters, stays) = (inward >= 0.0, inward >= -depth);
                if enters {
                    entering.push(e);
                } else if !stays {
                    behind.push(e);
                }
                stays && !enters
            });
            for e in behind {
                world.despawn(e);
                changed = true;
            }
            let mut columns_in = Vec::new();
            let mut alphas = Vec::new();
            for e in entering {
                let (x, v, m, rho, alpha) = take_state(world, e);
                changed = true;
                if m > 0.0 {
                    let law = SmoothingLaw::new(buffer.h0 * rho.powf(exponent), buffer.h_max);
                    columns_in.push(fluid_column(x, v, m, rho, buffer.h0, law));
                    alphas.push(alpha);
                    budget.created += m;
                    buffer.inflow += m;
                    budget.particles_created += 1;
                }
            }
            let leaving: Vec<Entity> = (columns.iter(world))
                .filter(|(_, x)| buffer.takes(x.0))
                .map(|(e, _)| e)
                .collect();
            let gone: Vec<_> = (leaving.into_iter())
                .map(|e| {
                    let (x, _, m, _, _) = take_state(world, e);
                    (e, x, m)
                })
                .collect();
            let gone: Vec<(DVec2, f64)> = match &mut rows {
                None => gone.into_iter().map(|(_, x, m)| (x, m)).collect(),
                Some(rows) => (rows.leave(world, &gone).into_iter())
                    .map(|(_, x, m)| (x, m))
                    .collect(),
            };
            let mut rests = Vec::new();
            for (x, m) in gone {
                budget.removed += m;
                buffer.outflow += m;
                budget.particles_removed += 1;
                rests.push(x - buffer.offset * buffer.frame.normal);
                changed = true;
            }
            spawn_buffer_particles(world, buffer, rests, physics.water_density);
            let spawned = spawn_fluid_columns(world, columns_in);
            if let Some(rows) = &mut rows {
                rows.came(world, &spawned);
            }
            for (e, a) in spawned.into_iter().zip(alphas) {
                world.entity_mut(e).insert(Alpha(a));
            }
            changed |= fill_behind(world, buffer, physics.water_density);
        }
    });
    *world.resource_mut::<MassBudget>() = budget;
    if let Some(rows) = rows {
        rows.finish(world);
    }
    if changed {
        world.resource_mut::<NeighbourGrid>().invalidate();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph_engine::scene::Series;

    const G: f64 = 9.81;

    fn still(depth: f64) -> WaterState {
        WaterState {
            depth,
            normal_velocity: 0.0,
            alpha: 1.0,
        }
    }

    #[test]
    fn a_level_over_still_water_enters_as_a_simple_wave() {
        let level = BoundaryCondition::Level(Series::Table(vec![(0.0, 0.6)]));
        let (d, u) = buffer_state(&level, 0.0, still(0.5), 0.1, 1.0, G);
        assert!((d - 0.5).abs() < 1e-12);
        assert_eq!(u, 0.0);
        let (d, u) = buffer_state(&level, 0.0, still(0.4), 0.0, 1.0, G);
        assert!((d - 0.6).abs() < 1e-12);
        assert!((u - 2.0 * ((G * 0.6).sqrt() - (G * 0.4).sqrt())).abs() < 1e-12);
        // A level below the bed is a dry buffer.
        assert_eq!(
            buffer_state(&level, 0.0, still(0.4), 0.7, 1.0, G),
            (0.0, 0.0)
        );
    }

    #[test]
    fn non_reflecting_passes_an_outgoing_simple_wave_unchanged() {
        let boundary = BoundaryCondition::NonReflecting { level: 0.0 };
        // A wave leaving the domain keeps u + 2c = 2 c0 of the water it entered.
        let (d0, d) = (0.3, 0.33);
        let u = 2.0 * ((G * d0).sqrt() - (G * d).sqrt());
        let interior = WaterState {
            depth: d,
            normal_velocity: u,
            alpha: 1.0,
        };
        let (db, ub) = buffer_state(&boundary, 0.0, interior, -d0, 1.0, G);
        assert!(
            (db - d).abs() < 1e-12 && (ub - u).abs() < 1e-12,
            "{db} {ub}"
        );
        // Still water at the reference level stays still.
        let (db, ub) = buffer_state(&boundary, 0.0, still(d0), -d0, 1.0, G);
        assert!((db - d0).abs() < 1e-12 && ub.abs() < 1e-12);
    }

    #[test]
    fn a_discharge_runs_at_the_interior_depth_or_at_least_critical() {
        let q = BoundaryCondition::Discharge(Series::Table(vec![(0.0, 0.0), (10.0, 2.0)]));
        let (d, u) = buffer_state(&q, 5.0, still(0.5), 0.0, 2.0, G);
        assert!((d - 0.5).abs() < 1e-12 && (u * d * 2.0 - 1.0).abs() < 1e-12);
        let (d, u) = buffer_state(&q, 10.0, still(0.0), 0.0, 1.0, G);
        assert!((u - (G * d).sqrt()).abs() < 1e-9, "critical: {d} {u}");
    }
}
