//! The scene format: a versioned RON schema in SI units. `schema` is what a file says,
//! `load` reads and validates it, `spawn` fills the world with the particles it
//! describes.

mod bed;
mod lattice;
mod load;
mod raster;
mod schema;
mod shape;
mod spawn;

pub use bed::{BuiltBed, bed_elevation_at, build_bed, domain};
pub use lattice::Lattice;
pub use load::{SceneError, load_scene, parse_scene, parse_scene_layout};
pub use raster::{NoData, Raster};
pub use schema::*;
pub use spawn::{SpawnReport, spawn_scene};
