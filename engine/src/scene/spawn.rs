//! Filling the world from a scene: lattice particles for the fluid regions and walls,
//! with masses calibrated so that the SPH density of the initial lattice reproduces the
//! scene's depth.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::lattice::Lattice;
use super::schema::Scene;
use crate::components::{SmoothingLaw, fluid_column, wall_particle};
use crate::grid::NeighbourGrid;
use crate::resources::{Numerics, Physics, SimClock, StepStats};

/// Relative skin of the neighbour lists: h may grow this much before a rebuild.
const LIST_SKIN: f64 = 0.1;

/// What was spawned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpawnReport {
    pub fluid_particles: usize,
    pub wall_particles: usize,
    /// Total fluid mass (kg).
    pub fluid_mass: f64,
}

/// Spawns the particles of `scene` into `world` and inserts the run's resources.
pub fn spawn_scene(world: &mut World, scene: &Scene) -> SpawnReport {
    let d = scene.dimension;
    let physics = Physics::new(d, scene.gravity);
    let n = &scene.numerics;
    let dx = n.particle_spacing;
    let h0 = n.h_over_dx * dx;
    let lattice = Lattice::new(d, dx);
    let cell = lattice.cell();
    // One uniform factor: the kernel sum of the initial lattice (method.md, prototype).
    let lattice_sum = lattice.kernel_sum(&physics.kernel, h0);
    let inside_wall = |p: DVec2| scene.walls.iter().any(|w| w.contains(p, d));

    let mut fluid = Vec::new();
    let mut fluid_mass = 0.0;
    let mut fastest_wave: f64 = 0.0;
    for (r, region) in scene.fluid.iter().enumerate() {
        let rho0 = physics.water_density * region.depth;
        let mass = rho0 * cell / lattice_sum;
        let law = SmoothingLaw {
            scale: h0 * rho0.powf(1.0 / d as f64),
            max: n.max_h_ratio * h0,
        };
        fastest_wave =
            fastest_wave.max((scene.gravity * region.depth).sqrt() + region.velocity.length());
        for p in lattice.points_in(&region.shape) {
            let claimed = scene.fluid[..r].iter().any(|e| e.shape.contains(p, d));
            if !claimed && !inside_wall(p) {
                fluid.push(fluid_column(p, region.velocity, mass, rho0, h0, law));
                fluid_mass += mass;
            }
        }
    }
    let mut walls = Vec::new();
    for (w, shape) in scene.walls.iter().enumerate() {
        for p in lattice.points_in(shape) {
            if !scene.walls[..w].iter().any(|e| e.contains(p, d)) {
                // The same lattice factor as the fluid, so that a wall particle carrying
                // the depth of the fluid beside it weighs what a fluid particle would.
                walls.push(wall_particle(p, h0, cell / lattice_sum));
            }
        }
    }
    let report = SpawnReport {
        fluid_particles: fluid.len(),
        wall_particles: walls.len(),
        fluid_mass,
    };
    world.spawn_batch(fluid);
    world.spawn_batch(walls);
    world.insert_resource(physics);
    world.insert_resource(Numerics {
        cfl: n.cfl,
        newton_tolerance: n.newton_tolerance,
        newton_max_iterations: n.newton_max_iterations,
        max_speed: n.max_speed.unwrap_or(20.0 * fastest_wave),
    });
    world.insert_resource(SimClock {
        next_stop: scene.end_time,
        ..Default::default()
    });
    world.init_resource::<StepStats>();
    world.insert_resource(NeighbourGrid::new(LIST_SKIN));
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::{FluidColumn, Mass, Position, WallParticle};
    use crate::scene::parse_scene;

    #[test]
    fn dam_break_lattice_counts_and_mass() {
        let scene = parse_scene(
            r#"Scene(version: 1, name: "t", dimension: 1,
                numerics: (particle_spacing: 0.005),
                fluid: [(shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.005)],
                walls: [Box(min: (-0.02, 0.0), max: (0.0, 0.0))],
                end_time: 1.0)"#,
            "t",
        )
        .unwrap();
        let mut world = World::new();
        let report = spawn_scene(&mut world, &scene);
        assert_eq!(report.fluid_particles, 1000);
        assert_eq!(report.wall_particles, 4);
        let s = Lattice::new(1, 0.005).kernel_sum(&crate::kernel::Wendland::new(1), 0.006);
        assert!((report.fluid_mass - 1000.0 * 0.005 * 5.0 / s).abs() < 1e-9);
        let mut q = world.query_filtered::<(&Position, &Mass), With<FluidColumn>>();
        let first = q.iter(&world).next().unwrap();
        assert_eq!(first.0.0, DVec2::new(0.0025, 0.0));
        let mut w = world.query_filtered::<&Position, With<WallParticle>>();
        assert!(w.iter(&world).all(|p| p.0.x < 0.0));
    }
}
