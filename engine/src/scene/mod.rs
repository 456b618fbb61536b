//! The scene format: a versioned RON schema in SI units. `schema` is what a file says,
//! `load` reads and validates it, `spawn` fills the world with the particles it
//! describes.

mod lattice;
mod load;
mod schema;
mod spawn;

pub use lattice::Lattice;
pub use load::{SceneError, load_scene, parse_scene};
pub use schema::*;
pub use spawn::{SpawnReport, spawn_scene};
