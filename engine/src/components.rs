//! Per-particle state (method.md, "State"). Fluid columns and wall boundary particles are
//! two archetypes, told apart by the `FluidColumn` and `WallParticle` markers. Every
//! archetype lives in one table, so systems borrow its components as contiguous slices
//! and a particle's index is its row in that table.

use bevy_ecs::prelude::*;
use glam::DVec2;

/// Marker of a fluid particle: one depth-averaged water column.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct FluidColumn;

/// Marker of a wall boundary particle (E8).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct WallParticle;

/// Horizontal position x (m); y = 0 in 1-D.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Position(pub DVec2);

/// Depth-averaged velocity v (m/s).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity(pub DVec2);

/// Mass m (kg): constant for fluid columns, extrapolated for walls (E8).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Mass(pub f64);

/// "Density" rho = rho_w d, mass per unit area (kg/m^D) (E2).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Density(pub f64);

/// Smoothing length h (m) (E3).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct SmoothingLength(pub f64);

/// The variable-h correction alpha (E4); 1 for walls.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Alpha(pub f64);

impl Default for Alpha {
    fn default() -> Self {
        Self(1.0)
    }
}

/// The continuity equation's drho/dt at the last force evaluation (kg/m^D/s),
/// (1/alpha_i) sum_j m_j (v_i - v_j).gradW(r_ij, h_i) (Price 2012, J. Comput. Phys. 231,
/// 759, eq. 34 with Omega = alpha): it carries rho across each half-step as the warm start
/// of the next Newton solve (E2-E4), which then needs one update for most columns.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct DensityRate(pub f64);

/// What the force evaluation reads of a particle, and what a keyframe keeps of it:
/// x, v, m, rho, h and alpha, as one query's data (`Query<SphState, With<..>>`).
pub type SphState = (
    &'static Position,
    &'static Velocity,
    &'static Mass,
    &'static Density,
    &'static SmoothingLength,
    &'static Alpha,
);

/// Acceleration dv/dt (m/s^2) (E5 plus source terms).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Acceleration(pub DVec2);

/// E3 as a law of the particle: h = h0 (rho0 / rho)^(1/D) = scale * rho^(-1/D), capped at
/// `max` (the dry-front cap; a capped particle takes alpha = 1).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct SmoothingLaw {
    /// h0 rho0^(1/D).
    pub scale: f64,
    /// Largest h the particle may take.
    pub max: f64,
    /// c, the factor on E2's kernel sum: 1, but where adaptive resolution grades h away
    /// from the scene's h/dx, the lattice sum at the scene's h/dx over that at the
    /// column's own (E14).
    pub sum_factor: f64,
}

impl SmoothingLaw {
    /// The law h = scale rho^(-1/D) up to `max`, on E2's plain kernel sum.
    pub fn new(scale: f64, max: f64) -> Self {
        Self {
            scale,
            max,
            sum_factor: 1.0,
        }
    }
}

/// x^n and v^n, kept by the predictor for the corrector (E9).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStart {
    /// x^n (m).
    pub position: DVec2,
    /// v^n (m/s).
    pub velocity: DVec2,
}

/// Lattice volume V of a wall particle (m^D): its mass is rho V (E8).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Volume(pub f64);

/// Where a wall particle sits when its wall is at rest, and the wall piece it belongs to
/// when that piece can move or be removed (`None` for a fixed wall).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct WallAnchor {
    /// Its position with the wall at rest (m).
    pub rest: DVec2,
    /// Its wall piece, where that can move or be removed.
    pub piece: Option<u32>,
}

/// Marker of a bed particle (E6).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct BedParticle;

/// Bed elevation b of a bed particle (m).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct BedElevation(pub f64);

/// Manning's n (s/m^(1/3)) of a bed particle, or at a fluid column of a scene with
/// friction (E7).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Manning(pub f64);

/// The bed under a fluid column, interpolated from the bed particles (E6): present on
/// fluid columns of scenes whose bed is not flat.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct BedSample(pub crate::bed::BedPoint);

/// Which safeguards have acted on a fluid column, one bit each
/// ([`crate::resources::Safeguards`] counts them).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Safeguarded(pub u8);

impl Safeguarded {
    /// The wall contact pushed it out of a wall.
    pub const WALL_CONTACT: u8 = 1;
    /// The wall contact put it back at its start, at rest.
    pub const WALL_CONTACT_RESET: u8 = 1 << 1;
    /// Its density solve stopped at the factor-2 limit.
    pub const DENSITY_LIMIT: u8 = 1 << 2;
    /// Its density solve did not converge.
    pub const DENSITY_UNCONVERGED: u8 = 1 << 3;
    /// Its warm start was held to 10 %.
    pub const WARM_START_LIMIT: u8 = 1 << 4;
    /// Its h sat at the cap.
    pub const H_CAP: u8 = 1 << 5;
    /// It had no neighbour inside its support.
    pub const ISOLATED: u8 = 1 << 6;

    /// Where the safeguard `bit` `acted`, marks it: the tally (times, new columns) is
    /// (1, 1) the first time, (1, 0) after, (0, 0) where it did not act.
    pub fn mark(&mut self, acted: bool, bit: u8) -> (u64, u64) {
        if !acted {
            return (0, 0);
        }
        let new = self.0 & bit == 0;
        self.0 |= bit;
        (1, new as u64)
    }
}

/// Adds two (times, new columns) tallies of [`Safeguarded::mark`].
pub fn tally(a: (u64, u64), b: (u64, u64)) -> (u64, u64) {
    (a.0 + b.0, a.1 + b.1)
}

/// The archetype of a fluid column.
pub type FluidBundle = (
    FluidColumn,
    Position,
    Velocity,
    Mass,
    Density,
    SmoothingLength,
    Alpha,
    Acceleration,
    DensityRate,
    SmoothingLaw,
    StepStart,
    Safeguarded,
);

/// The archetype of a wall boundary particle.
pub type WallBundle = (
    WallParticle,
    Position,
    Velocity,
    Mass,
    Density,
    SmoothingLength,
    Alpha,
    Volume,
    WallAnchor,
);

/// The archetype of a bed particle.
pub type BedBundle = (BedParticle, Position, BedElevation, Manning);

/// Everything a fluid column is spawned with.
pub fn fluid_column(
    position: DVec2,
    velocity: DVec2,
    mass: f64,
    density: f64,
    h: f64,
    law: SmoothingLaw,
) -> FluidBundle {
    (
        FluidColumn,
        Position(position),
        Velocity(velocity),
        Mass(mass),
        Density(density),
        SmoothingLength(h),
        Alpha(1.0),
        Acceleration::default(),
        DensityRate::default(),
        law,
        StepStart { position, velocity },
        Safeguarded::default(),
    )
}

/// Everything a wall boundary particle is spawned with: depth, velocity and mass start at
/// zero and are extrapolated from the fluid (E8).
pub fn wall_particle(position: DVec2, h: f64, volume: f64, piece: Option<u32>) -> WallBundle {
    (
        WallParticle,
        Position(position),
        Velocity::default(),
        Mass(0.0),
        Density(0.0),
        SmoothingLength(h),
        Alpha(1.0),
        Volume(volume),
        WallAnchor {
            rest: position,
            piece,
        },
    )
}
