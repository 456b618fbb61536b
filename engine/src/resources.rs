//! Resources: the parameters of a run and its clock. Scratch (neighbour lists) lives in
//! `grid`, apart from this state.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::geometry::Shape;
use crate::kernel::Wendland;

/// Physical constants of the scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    /// D, 1 or 2.
    pub dimension: usize,
    /// g (m/s^2).
    pub gravity: f64,
    /// rho_w (kg/m^3): rho = rho_w d.
    pub water_density: f64,
    /// The kernel (E1) in D dimensions.
    pub kernel: Wendland,
}

impl Physics {
    /// Constants of a D-dimensional scene under gravity g.
    pub fn new(dimension: usize, gravity: f64) -> Self {
        Self {
            dimension,
            gravity,
            water_density: 1000.0,
            kernel: Wendland::new(dimension),
        }
    }
}

/// Numerical parameters of the scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    /// Courant number C of E9.
    pub cfl: f64,
    /// Relative tolerance of the Newton-Raphson solve for rho (E2-E3).
    pub newton_tolerance: f64,
    /// Iteration cap of that solve.
    pub newton_max_iterations: u32,
    /// A speed above which the run is declared unstable (m/s).
    pub max_speed: f64,
    /// The fastest rate of the scene's source terms (1/s): 20 |f| for Coriolis, k and
    /// sigma for the drags; dt <= C / rate (E9). 0 where there is none.
    pub source_rate: f64,
}

/// Simulated time and step counter.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct SimClock {
    /// Time of the current state (s): t^n, or t^n + dt/2 between predictor and corrector.
    pub time: f64,
    /// Time at the start of the step in progress.
    pub step_start: f64,
    /// Completed steps.
    pub step: u64,
    /// Size of the step in progress (s).
    pub dt: f64,
    /// Time the step in progress ends at: exactly `next_stop` when it lands there.
    pub step_end: f64,
    /// The step must end no later than this (the next output time or the end time).
    pub next_stop: f64,
}

/// Figures of the last step that the diagnostics and recorder report.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Newton iterations of the last density solve: the most any particle took.
    pub newton_iterations_max: u32,
    /// Particles whose smoothing length sits at its cap.
    pub capped_particles: usize,
    /// Neighbour list rebuilds forced by h outgrowing the list's skin, all run long.
    pub forced_rebuilds: u64,
    /// Newton iterations summed over every column and density solve, all run long: the
    /// benchmark's mean iterations per column.
    pub newton_iterations_total: u64,
}

/// How often one safeguard acted: the times (column-steps, or column-solves for the
/// density solve, which runs twice a step) and on how many distinct columns.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SafeguardCount {
    /// Times it acted.
    pub times: u64,
    /// Columns it acted on at least once.
    pub columns: u64,
}

impl SafeguardCount {
    /// Adds `times` actions, `new` of them on columns it had not acted on before.
    pub fn add(&mut self, (times, new): (u64, u64)) {
        self.times += times;
        self.columns += new;
    }
}

/// Every safeguard that changes the physics where it acts, counted over the run (a
/// resumed run: since it resumed). Each column carries which have acted on it
/// ([`crate::components::Safeguarded`]), for the distinct counts.
#[derive(
    Resource, Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize,
)]
pub struct Safeguards {
    /// The wall contact put a column back outside a wall it had entered and removed its
    /// velocity into the wall.
    pub wall_contact: SafeguardCount,
    /// The contact's last resort: a column still inside after four faces went back to
    /// its start-of-step position, at rest.
    pub wall_contact_reset: SafeguardCount,
    /// Momentum the contact removed, sum of m |v - v'| (kg m/s).
    pub contact_momentum_removed: f64,
    /// Kinetic energy the contact removed, sum of m (|v|^2 - |v'|^2) / 2 (J).
    pub contact_energy_removed: f64,
    /// The density solve stopped at its limit of a factor 2 from its warm start, where
    /// E2 does not hold.
    pub density_limit: SafeguardCount,
    /// The density solve used up its iterations without meeting its tolerance.
    pub density_unconverged: SafeguardCount,
    /// The warm start's change over a half-step was held to 10 %.
    pub warm_start_limit: SafeguardCount,
    /// h sat at its cap (max_h_ratio h0) with alpha = 1.
    pub h_cap: SafeguardCount,
    /// alpha = 1 where no other particle lay inside the support (a zero radial sum).
    pub isolated: SafeguardCount,
}

impl Safeguards {
    /// Each count by its name in `summary.json`, in the order of the fields.
    pub fn counts(&self) -> [(&'static str, SafeguardCount); 7] {
        [
            ("wall_contact", self.wall_contact),
            ("wall_contact_reset", self.wall_contact_reset),
            ("density_limit", self.density_limit),
            ("density_unconverged", self.density_unconverged),
            ("warm_start_limit", self.warm_start_limit),
            ("h_cap", self.h_cap),
            ("isolated", self.isolated),
        ]
    }

    /// Each count, in the order of [`Safeguards::counts`].
    pub fn counts_mut(&mut self) -> [&mut SafeguardCount; 7] {
        [
            &mut self.wall_contact,
            &mut self.wall_contact_reset,
            &mut self.density_limit,
            &mut self.density_unconverged,
            &mut self.warm_start_limit,
            &mut self.h_cap,
            &mut self.isolated,
        ]
    }
}

/// Fluid mass that open boundaries let in and out (kg), all run long, summed in the order
/// the particles crossed: mass now = mass at the start + created - removed.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct MassBudget {
    /// Mass that entered (kg).
    pub created: f64,
    /// Mass that left (kg).
    pub removed: f64,
    /// Columns that entered.
    pub particles_created: u64,
    /// Columns that left.
    pub particles_removed: u64,
}

/// What, where and when, once a run has gone unstable; the first report of a step wins.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct Instability {
    /// The message naming the particle, the time and the quantity.
    pub message: Option<String>,
}

impl Instability {
    /// Records `message` unless an earlier stage of this step already reported.
    pub fn report(&mut self, message: impl FnOnce() -> String) {
        if self.message.is_none() {
            self.message = Some(message());
        }
    }
}

/// The walls of the scene as shapes, for keeping fluid out of them, in the order of
/// [`crate::scene::Scene::wall_pieces`]: each piece where its motion has taken it, or
/// gone once removed.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct WallGeometry {
    shapes: Vec<Shape>,
    bounds: Vec<(DVec2, DVec2)>,
    /// Each piece's bounds where it is now, and empty once it is removed: the quick
    /// rejection of [`WallGeometry::containing`].
    placed: Vec<(DVec2, DVec2)>,
    offsets: Vec<DVec2>,
    velocities: Vec<DVec2>,
    removed: Vec<bool>,
    /// The pieces removed so far, batch by batch, in the order they went.
    removals: Vec<Vec<u32>>,
    /// 1 or 2.
    pub dimension: usize,
    /// How far inside a wall a particle must be to count as inside, and how far outside
    /// it is put back at least (m).
    pub clearance: f64,
    /// The longest stride at which a column's path in a step is searched for walls it
    /// crossed (m).
    pub stride: f64,
}

impl WallGeometry {
    /// Every wall piece, at rest where it was spawned.
    pub fn new(shapes: Vec<Shape>, dimension: usize, clearance: f64, stride: f64) -> Self {
        let n = shapes.len();
        let bounds: Vec<_> = shapes.iter().map(Shape::bounds).collect();
        Self {
            placed: bounds.clone(),
            bounds,
            shapes,
            offsets: vec![DVec2::ZERO; n],
            velocities: vec![DVec2::ZERO; n],
            removed: vec![false; n],
            removals: Vec::new(),
            dimension,
            clearance,
            stride,
        }
    }

    /// The first point of the straight path from `from` to `to` that lies inside a wall,
    /// at a stride of at most [`WallGeometry::stride`], ending with `to` itself: a column
    /// fast enough to cross a thin wall in one step ends beyond it, outside.
    pub fn first_inside(&self, from: DVec2, to: DVec2) -> Option<DVec2> {
        let strides = ((to - from).length() / self.stride).ceil().clamp(1.0, 1e4) as usize;
        (1..strides)
            .map(|k| from + (k as f64 / strides as f64) * (to - from))
            .chain([to])
            .find(|&p| self.containing(p).is_some())
    }

    /// The first wall present that p lies inside by more than the clearance: a point on a
    /// face (lattice sites are), or off it by round-off, is not inside. Most points are
    /// outside every piece's placed bounds, which two comparisons tell; a point inside by
    /// the clearance is inside them by far more than their round-off.
    pub fn containing(&self, p: DVec2) -> Option<usize> {
        let one_d = self.dimension == 1;
        let near = |&(lo, hi): &(DVec2, DVec2)| {
            p.x > lo.x && p.x < hi.x && (one_d || (p.y > lo.y && p.y < hi.y))
        };
        (self.placed.iter().enumerate())
            .filter(|(_, bounds)| near(bounds))
            .map(|(k, _)| k)
            .find(|&k| self.inside(k, p))
    }

    /// Whether p lies inside piece k by more than the clearance.
    #[inline(never)]
    fn inside(&self, k: usize, p: DVec2) -> bool {
        let q = p - self.offsets[k];
        self.shapes[k].contains(q, self.dimension) && {
            let (face, normal) = self.shapes[k].nearest_exit(q, self.dimension);
            (face - q).dot(normal) > self.clearance
        }
    }

    /// For p inside wall k: the nearest point of its boundary and the outward normal.
    pub fn nearest_exit(&self, k: usize, p: DVec2) -> (DVec2, DVec2) {
        let (face, normal) = self.shapes[k].nearest_exit(p - self.offsets[k], self.dimension);
        (face + self.offsets[k], normal)
    }

    /// Places piece k at `offset` from where it was spawned, moving at `velocity`.
    pub fn place(&mut self, k: usize, offset: DVec2, velocity: DVec2) {
        self.offsets[k] = offset;
        self.velocities[k] = velocity;
        if !self.removed[k] {
            let (lo, hi) = self.bounds[k];
            self.placed[k] = (lo + offset, hi + offset);
        }
    }

    /// How far piece k is from where it was spawned.
    pub fn offset(&self, k: usize) -> DVec2 {
        self.offsets[k]
    }

    /// The velocity of piece k.
    pub fn velocity(&self, k: usize) -> DVec2 {
        self.velocities[k]
    }

    /// Whether piece k has been taken away.
    pub fn is_removed(&self, k: usize) -> bool {
        self.removed[k]
    }

    /// Takes the pieces of `batch` away, together.
    pub fn remove(&mut self, batch: &[u32]) {
        for &k in batch {
            self.removed[k as usize] = true;
            self.placed[k as usize] = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        }
        self.removals.push(batch.to_vec());
    }

    /// The batches of pieces removed so far, in order.
    pub fn removals(&self) -> &[Vec<u32>] {
        &self.removals
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_piece_contains_points_where_it_is_placed_and_none_once_removed() {
        let square = Shape::Box {
            min: DVec2::ZERO,
            max: DVec2::ONE,
        };
        let mut walls = WallGeometry::new(vec![square.clone(), square], 2, 1e-3, 0.1);
        let (middle, moved) = (DVec2::splat(0.5), DVec2::new(2.5, 0.5));
        assert_eq!(walls.containing(middle), Some(0));
        // On a face, or inside by less than the clearance: not inside.
        assert_eq!(walls.containing(DVec2::new(0.0, 0.5)), None);
        assert_eq!(walls.containing(DVec2::new(0.9995, 0.5)), None);
        walls.place(0, DVec2::new(2.0, 0.0), DVec2::X);
        assert_eq!(walls.containing(moved), Some(0));
        assert_eq!(walls.containing(middle), Some(1));
        walls.remove(&[1]);
        assert_eq!(walls.containing(middle), None);
        // A removed piece stays gone wherever its motion would place it.
        walls.place(1, DVec2::new(2.0, 0.0), DVec2::X);
        walls.remove(&[0]);
        assert_eq!(walls.containing(moved), None);
    }
}
