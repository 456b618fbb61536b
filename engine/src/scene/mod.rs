//! The scene format: a versioned RON schema in SI units. `schema` is what a file says,
//! `load` reads and validates it, `spawn` fills the world with the particles it
//! describes.

mod bed;
mod lattice;
mod load;
mod open_boundary;
mod raster;
mod schema;
mod shape;
mod spawn;

pub use bed::{BuiltBed, bed_elevation_at, build_bed, domain};
pub use lattice::Lattice;
pub use load::{SceneError, load_scene, parse_scene, parse_scene_layout};
pub use open_boundary::*;
pub use raster::{NoData, Raster};
pub use schema::*;
pub use spawn::{ColumnExtras, SpawnReport, spawn_fluid_columns, spawn_scene};
