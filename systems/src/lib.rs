#![warn(missing_docs)]
//! swesph: depth-averaged (shallow-water) SPH as a library.
//!
//! - The physics: one bevy system per stage of the step ([`density`], [`momentum`],
//!   [`bed`], [`friction`], [`walls`], ...), grouped in one plugin per physical concern
//!   ([`plugins`]). A scene gets only the plugins it needs.
//! - The run driver: a [`Simulation`] built from a scene and any extra plugins
//!   ([`SimulationBuilder`]), stepped by hand or run to a recorded log with its outputs,
//!   keyframes and resume ([`run`]), and what its safeguards did ([`safeguards`]).
//! - Reading results back: recorded runs ([`engine::record::RunLog`]), their export
//!   ([`export`], [`info`]), gauge scores against measured data ([`compare`]) and the
//!   validation cases ([`validation`], against [`analytic`] solutions).
//!
//! The data model and the frame (components, kernel, grid, schedule sets, scene format,
//! recorder) are `swesph-engine`, re-exported as [`engine`].

pub use bevy_ecs;
pub use glam;
pub use swesph_engine as engine;

pub mod analytic;
pub mod bed;
pub mod compare;
pub mod density;
pub mod distributed;
pub mod export;
pub mod friction;
pub mod gates;
pub mod info;
pub mod integrate;
pub mod interpolate;
pub mod inundation;
pub mod maps;
pub mod metrics;
pub mod momentum;
pub mod neighbours;
pub mod netcdf;
pub mod open_boundaries;
pub mod paraview;
pub mod plugins;
pub mod refinement;
pub mod run;
pub mod safeguards;
pub mod scenes;
pub mod simulation;
pub mod source_terms;
pub mod stability;
pub mod validation;
pub mod wall_motion;
pub mod walls;

pub use simulation::{Simulation, SimulationBuilder};
