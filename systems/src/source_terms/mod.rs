//! The scene's source terms (E13), each a system of its own in
//! [`ForceStage::SourceTerms`] that only adds to the fluid columns' accelerations, run in
//! the order the scene lists them, and scheduled only where the scene names them; a
//! program's own terms ([`CustomTerms`]) take their places in that order.

mod custom;

pub use custom::{CUSTOM_TERM_EXAMPLE, CustomTerms};

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::components::{Acceleration, Density, FluidColumn, Position, Velocity};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Numerics, Physics, SimClock};
use swesph_engine::scene::{PressureLow, Series, SourceTerm, WindDrag, coriolis_parameter};
use swesph_engine::schedule::{EvaluateForces, ForceStage, Plugin, add_systems};
use swesph_engine::tables::one_table;

/// The Coriolis parameter f (1/s) of the scene's f-plane.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Coriolis(pub f64);

/// The linear drag rate k (1/s).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct LinearFriction(pub f64);

/// The wind of `WindStress` (E13): U10 in time, the drag law, rho_air, the fade depth.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Wind {
    /// U10 along x (m/s).
    pub x: Series,
    /// U10 along y (m/s).
    pub y: Series,
    /// C_d.
    pub drag: WindDrag,
    /// rho_air (kg/m^3).
    pub air_density: f64,
    /// The depth below which the stress fades (m).
    pub fade_depth: f64,
}

impl Wind {
    /// The stress tau = rho_air C_d |U10| U10 at time t (Pa).
    pub fn stress(&self, t: f64) -> DVec2 {
        let u10 = DVec2::new(self.x.at(t), self.y.at(t));
        let speed = u10.length();
        self.air_density * self.drag.at(speed) * speed * u10
    }

    /// The acceleration it gives a column of depth d: tau / (rho_w d) above the fade
    /// depth d_f, tau d / (rho_w d_f^2) below it, to nothing at d = 0 (E13).
    pub fn acceleration(&self, tau: DVec2, rho_w: f64, depth: f64) -> DVec2 {
        let d_f = self.fade_depth;
        tau * (depth / d_f).min(1.0) / (rho_w * depth.max(d_f))
    }
}

/// An absorbing zone: sigma rises from 0 on the line through `from` to `rate` on the
/// line through `to`, across the direction from one to the other.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampingZone {
    /// Where it starts (m).
    pub from: DVec2,
    /// From `from` to where it reaches `rate` (m).
    pub across: DVec2,
    /// The full rate (1/s).
    pub rate: f64,
}

impl DampingZone {
    /// sigma(x) of E13: smoothstep of the distance across the zone, 0 before it and
    /// `rate` beyond it.
    pub fn sigma(&self, x: DVec2) -> f64 {
        let s = ((x - self.from).dot(self.across) / self.across.length_squared()).clamp(0.0, 1.0);
        self.rate * s * s * (3.0 - 2.0 * s)
    }
}

/// The scene's damping zones, in its order.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct DampingZones(pub Vec<DampingZone>);

/// What a source term reads and adds to: each column's position, velocity and
/// acceleration.
pub type SourceQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static Velocity,
        &'static mut Acceleration,
    ),
    With<FluidColumn>,
>;

/// Adds `term(x, v)` to every column's acceleration.
fn add_to_accelerations(fluid: &mut SourceQuery, term: impl Fn(DVec2, DVec2) -> DVec2 + Sync) {
    let tables = fluid.contiguous_iter_mut().expect("dense query");
    if let Some((x, v, mut a)) = one_table(tables) {
        (x, v, a.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(x, v, a)| a.0 += term(x.0, v.0));
    }
}

/// E13, Coriolis: a += -f k x v = f (v_y, -v_x).
pub fn add_coriolis(f: Res<Coriolis>, mut fluid: SourceQuery) {
    let f = f.0;
    add_to_accelerations(&mut fluid, |_, v| f * DVec2::new(v.y, -v.x));
}

/// E13, linear drag: a += -k v.
pub fn add_linear_friction(k: Res<LinearFriction>, mut fluid: SourceQuery) {
    let k = k.0;
    add_to_accelerations(&mut fluid, |_, v| -k * v);
}

/// What the wind's acceleration reads: each column's density, and its acceleration.
pub type WindQuery<'w, 's> =
    Query<'w, 's, (&'static Density, &'static mut Acceleration), With<FluidColumn>>;

/// E13, wind stress: a += tau(t) / (rho_w d), faded below the fade depth.
pub fn add_wind_stress(
    wind: Res<Wind>,
    clock: Res<SimClock>,
    physics: Res<Physics>,
    mut fluid: WindQuery,
) {
    let (tau, rho_w) = (wind.stress(clock.time), physics.water_density);
    let tables = fluid.contiguous_iter_mut().expect("dense query");
    if let Some((rho, mut a)) = one_table(tables) {
        (rho, a.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(rho, a)| a.0 += wind.acceleration(tau, rho_w, rho.0 / rho_w));
    }
}

/// The atmosphere's pressure of `AtmosphericPressure` (E13).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct AtmosphericPressure {
    /// A uniform gradient (Pa/m).
    pub gradient: DVec2,
    /// A moving low.
    pub low: Option<PressureLow>,
}

/// E13, atmospheric pressure: a += -grad(p_a)(x, t) / rho_w.
pub fn add_pressure_gradient(
    pressure: Res<AtmosphericPressure>,
    clock: Res<SimClock>,
    physics: Res<Physics>,
    mut fluid: SourceQuery,
) {
    let (t, rho_w) = (clock.time, physics.water_density);
    add_to_accelerations(&mut fluid, |x, _| {
        let low = (pressure.low.as_ref()).map_or(DVec2::ZERO, |l| l.gradient(x, t));
        -(pressure.gradient + low) / rho_w
    });
}

/// E13, absorbing zones: a += -sigma(x) v, each zone in turn.
pub fn add_damping(zones: Res<DampingZones>, mut fluid: SourceQuery) {
    add_to_accelerations(&mut fluid, |x, v| {
        let sigma: f64 = zones.0.iter().map(|z| z.sigma(x)).sum();
        -sigma * v
    });
}

/// The i-th kind of source term in the scene's order: the sets chain them.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SceneSourceTerm(pub usize);

/// The first term of each kind in `terms`, in their order: a kind's place is its set's.
pub(crate) fn kinds(terms: &[SourceTerm]) -> Vec<&SourceTerm> {
    let mut kinds: Vec<&SourceTerm> = Vec::new();
    for term in terms {
        if !kinds.iter().any(|k| k.name() == term.name()) {
            kinds.push(term);
        }
    }
    kinds
}

/// The scene's source terms: a system per kind, in the order the scene first names each,
/// after one another in [`ForceStage::SourceTerms`]. A custom term's set is configured
/// here and filled by its own plugin ([`CustomTerms`]); a program's unnamed source term
/// orders itself after `SceneSourceTerm(n - 1)`.
pub struct SourceTermsPlugin(pub Vec<SourceTerm>);

/// Coriolis's share of the step limit of E9: a step turns the flow by at most C / 20 rad.
pub const TURNS_PER_RATE: f64 = 20.0;

impl SourceTermsPlugin {
    /// The fastest rate of the terms (1/s), for dt <= C / rate (E9): 20 |f|, k, and the
    /// damping zones' rates summed (where they overlap they add).
    pub fn rate(&self) -> f64 {
        let damping: f64 = (self.0.iter())
            .map(|t| match *t {
                SourceTerm::Damping { rate, .. } => rate,
                _ => 0.0,
            })
            .sum();
        let others = self.0.iter().map(|t| match *t {
            SourceTerm::Coriolis { f, latitude } => {
                TURNS_PER_RATE * coriolis_parameter(f, latitude).abs()
            }
            SourceTerm::LinearFriction { k } => k,
            _ => 0.0,
        });
        others.fold(damping, f64::max)
    }
}

impl Plugin for SourceTermsPlugin {
    fn build(&self, world: &mut World) {
        world.resource_mut::<Numerics>().source_rate = self.rate();
        let mut zones = DampingZones::default();
        for term in &self.0 {
            match *term {
                SourceTerm::Coriolis { f, latitude } => {
                    world.insert_resource(Coriolis(coriolis_parameter(f, latitude)))
                }
                SourceTerm::LinearFriction { k } => world.insert_resource(LinearFriction(k)),
                SourceTerm::WindStress {
                    ref x,
                    ref y,
                    drag,
                    air_density,
                    fade_depth,
                } => world.insert_resource(Wind {
                    x: x.clone(),
                    y: y.clone(),
                    drag,
                    air_density,
                    fade_depth,
                }),
                SourceTerm::AtmosphericPressure { gradient, ref low } => {
                    world.insert_resource(AtmosphericPressure {
                        gradient: gradient.unwrap_or(DVec2::ZERO),
                        low: low.clone(),
                    })
                }
                SourceTerm::Damping { from, to, rate } => zones.0.push(DampingZone {
                    from,
                    across: to - from,
                    rate,
                }),
                SourceTerm::Custom { .. } => {}
            }
        }
        world.insert_resource(zones);
        for (k, kind) in kinds(&self.0).iter().enumerate() {
            let set = SceneSourceTerm(k);
            let mut schedules = world.resource_mut::<Schedules>();
            match k {
                0 => schedules.configure_sets(EvaluateForces, set.in_set(ForceStage::SourceTerms)),
                _ => schedules.configure_sets(
                    EvaluateForces,
                    set.in_set(ForceStage::SourceTerms)
                        .after(SceneSourceTerm(k - 1)),
                ),
            };
            match kind {
                SourceTerm::Coriolis { .. } => {
                    add_systems(world, EvaluateForces, add_coriolis.in_set(set))
                }
                SourceTerm::LinearFriction { .. } => {
                    add_systems(world, EvaluateForces, add_linear_friction.in_set(set))
                }
                SourceTerm::WindStress { .. } => {
                    add_systems(world, EvaluateForces, add_wind_stress.in_set(set))
                }
                SourceTerm::AtmosphericPressure { .. } => {
                    add_systems(world, EvaluateForces, add_pressure_gradient.in_set(set))
                }
                SourceTerm::Damping { .. } => {
                    add_systems(world, EvaluateForces, add_damping.in_set(set))
                }
                SourceTerm::Custom { .. } => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wind_fades_on_thin_water_and_wu_s_drag_grows_with_speed() {
        let wind = Wind {
            x: Series::Table(vec![(0.0, 10.0)]),
            y: Series::Table(vec![(0.0, 0.0)]),
            drag: WindDrag::Wu,
            air_density: 1.2,
            fade_depth: 0.01,
        };
        // Wu (1982) at 10 m/s: C_d = 1.45e-3; tau = 1.2 x 1.45e-3 x 100 Pa.
        let tau = wind.stress(3.0);
        assert!((tau.x - 0.174).abs() < 1e-12 && tau.y == 0.0, "{tau}");
        let a = |d: f64| wind.acceleration(tau, 1000.0, d).x;
        assert_eq!(a(0.0), 0.0);
        assert!((a(0.1) - 0.174 / 100.0).abs() < 1e-15);
        // Continuous at the fade depth, linear below it.
        assert!((a(0.01) - 0.174 / 10.0).abs() < 1e-15);
        assert!((a(0.005) - a(0.01) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn a_damping_zone_rises_smoothly_from_nothing_to_its_rate() {
        let zone = DampingZone {
            from: DVec2::new(8.0, 0.0),
            across: DVec2::new(2.0, 0.0),
            rate: 3.0,
        };
        assert_eq!(zone.sigma(DVec2::new(7.0, 5.0)), 0.0);
        assert_eq!(zone.sigma(DVec2::new(9.0, -1.0)), 1.5);
        assert_eq!(zone.sigma(DVec2::new(10.0, 0.0)), 3.0);
        assert_eq!(zone.sigma(DVec2::new(12.0, 0.0)), 3.0);
        // Smoothstep: flat at both edges.
        let slope = |x: f64| {
            (zone.sigma(DVec2::new(x + 1e-6, 0.0)) - zone.sigma(DVec2::new(x, 0.0))) / 1e-6
        };
        assert!(slope(8.0).abs() < 1e-5 && slope(10.0 - 1e-6).abs() < 1e-5);
    }
}
