#![warn(missing_docs)]
//! swesph-engine: the data model and the frame of swesph. Components and resources, the
//! Wendland kernel (E1), the neighbour grid, the ordered schedule, the scene format and
//! the MCAP recorder. The physics lives in `swesph-systems`.

pub mod bed;
pub mod components;
pub mod decomposition;
pub mod geometry;
pub mod grid;
pub mod kernel;
pub mod parallel;
pub mod record;
pub mod resources;
pub mod scene;
pub mod schedule;
pub mod tables;
pub mod timing;
