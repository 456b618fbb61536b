//! The scene format: a versioned RON schema in SI units. `schema` is what a file says,
//! `load` reads it (with `compose`: bases, includes and `--set`, on the RON tree of
//! `ron_tree`), `validate` checks it, `spawn` fills the world with the particles it
//! describes, `estimate` tells what that will cost before it does, `warnings` what a valid scene may
//! still get wrong.

mod bed;
mod compose;
mod crs;
mod estimate;
pub mod geotiff;
mod lattice;
mod load;
mod open_boundary;
mod raster;
mod ron_tree;
mod schema;
mod spawn;
mod validate;
mod warnings;

pub use crate::geometry::Shape;
pub use bed::{BuiltBed, bed_elevation_at, bed_grid, build_bed, domain};
pub use crs::Crs;
pub use estimate::{Estimate, human_bytes};
pub use lattice::{Discretisation, Lattice};
pub use load::{SceneError, load_scene, load_scene_with, parse_scene, parse_scene_layout};
pub use open_boundary::*;
pub use raster::{NoData, Raster};
pub use schema::*;
pub use spawn::{
    ColumnExtras, RegionReport, SpawnReport, reset_fluid_columns, spawn_fluid_columns, spawn_scene,
};
