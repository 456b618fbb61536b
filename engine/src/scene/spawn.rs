//! Filling the world from a scene: lattice particles for the fluid regions and walls,
//! with masses calibrated so that the SPH density of the initial lattice reproduces the
//! scene's depth.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::bed::build_bed;
use super::lattice::Discretisation;
use super::schema::{Elevation, Scene};
use crate::bed::BedFit;
use crate::components::{
    BedElevation, BedParticle, BedSample, FluidBundle, FluidColumn, Manning, Position,
    SmoothingLaw, fluid_column, wall_particle,
};
use crate::grid::NeighbourGrid;
use crate::resources::{
    Instability, Numerics, Physics, Safeguards, SimClock, StepStats, WallGeometry,
};

/// Relative skin of the neighbour lists at and below the median h: they are built at
/// radius 2 h (1 + skin) and kept while h growth plus displacement (in units of h) stay
/// within it; columns of larger h get up to twice this skin (`grid::skin_at`). On the
/// radial dam break at 40k particles (`swesph bench`, 2 threads), with one skin for all,
/// 0.2 built the lists 61 times in 200 force evaluations (29.8 entries per particle), 0.3
/// 42 times (31.6) and 0.4 32 times (37.4): 1.44e6, 1.56e6 and 1.57e6 particle-steps per
/// second.
const LIST_SKIN: f64 = 0.3;

/// The wall contact's tolerance, in particle spacings: a column less deep in a wall than
/// this is on its face (lattice sites lie on wall faces, and round-off moves them by
/// 1e-20 m; pushing those out stirred still water to 5 mm/s), and one deeper is put back
/// at least this far outside.
const WALL_CLEARANCE: f64 = 1e-6;

/// The stride, in particle spacings, at which the contact searches a column's path in a
/// step for walls it crossed: finer than any wall, which is at least a row of particles
/// thick.
const WALL_STRIDE: f64 = 0.5;

/// What became of a fluid region's lattice sites: each is placed or left out for the
/// first reason that applies, in this order.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RegionReport {
    /// Sites of the region's lattice inside its shape.
    pub sites: usize,
    /// Sites an earlier region holds.
    pub claimed: usize,
    /// Sites inside a wall, gate or moving wall.
    pub in_walls: usize,
    /// Sites in an open boundary's buffer.
    pub in_buffers: usize,
    /// Sites where the water would be no deep: a level at or below the bed.
    pub dry: usize,
    /// Fluid columns placed.
    pub placed: usize,
}

impl RegionReport {
    /// Why a region placed no water, as a sentence; None where it placed some.
    pub fn why_empty(&self) -> Option<String> {
        if self.placed > 0 {
            return None;
        }
        let reasons: Vec<String> = [
            (self.claimed, "lie in an earlier region"),
            (self.in_walls, "lie inside walls"),
            (self.in_buffers, "lie in an open boundary's buffer"),
            (
                self.dry,
                "lie where the water has no depth (its level at or below the bed)",
            ),
        ]
        .into_iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, why)| format!("{n} {why}"))
        .collect();
        Some(match self.sites {
            0 => "holds no lattice site: it is narrower than its particle spacing".into(),
            n => format!(
                "places no water: of its {n} lattice sites, {}",
                reasons.join(", ")
            ),
        })
    }
}

/// What was spawned.
#[derive(Debug, Clone, PartialEq)]
pub struct SpawnReport {
    /// Fluid columns.
    pub fluid_particles: usize,
    /// Wall particles.
    pub wall_particles: usize,
    /// Bed particles.
    pub bed_particles: usize,
    /// Total fluid mass (kg).
    pub fluid_mass: f64,
    /// The water the scene places, by its own depths: the depth at each lattice site
    /// times the site's area (its length in 1-D), summed (m^3, m^2 in 1-D). The
    /// particles carry the lattice calibration's share of it (docs/method.md).
    pub nominal_volume: f64,
    /// The kernel sum of the initial lattice, S, that the masses were divided by: the
    /// same for every region's spacing, as it depends on h/dx alone.
    pub lattice_sum: f64,
    /// Each fluid region's sites, placed and left out.
    pub regions: Vec<RegionReport>,
}

/// Spawns the particles of `scene` into `world` and inserts the run's resources. The scene
/// must have passed `validate`, which builds its bed once already.
pub fn spawn_scene(world: &mut World, scene: &Scene) -> SpawnReport {
    let d = scene.dimension;
    let physics = Physics::new(d, scene.gravity);
    let n = &scene.numerics;
    // One uniform factor: the kernel sum of the initial lattice (docs/method.md).
    let grid = Discretisation::of(scene, &physics.kernel);
    // Where wall pieces overlap, the first wins.
    let wall_shapes = scene.wall_pieces();
    let inside_wall = |p: DVec2| wall_shapes.iter().any(|(w, _)| w.contains(p, d));
    // Open boundaries keep the ground behind them for their buffers.
    let buffers: Vec<_> = (scene.open_boundaries.iter())
        .map(|b| b.frame(d, grid.spacing, grid.h_over_dx))
        .collect();
    let in_buffer = |p: DVec2| buffers.iter().any(|f| f.in_buffer(p));
    let bed = build_bed(scene).unwrap_or_else(|(field, message)| {
        panic!("spawn_scene needs a validated scene: {field}: {message}")
    });
    let fit = (bed.as_ref()).map(|b| BedFit::new(b.grid.clone(), |k| b.elevation[k]));
    // The bed as the particle will see it (E6), so that water given by level starts level.
    let bed_at = |p: DVec2| {
        (fit.as_ref())
            .and_then(|f| f.at(p))
            .map_or(0.0, |s| s.elevation)
    };

    let mut fluid = Vec::new();
    let (mut fluid_mass, mut nominal_volume) = (0.0, 0.0);
    let mut fastest_wave: f64 = 0.0;
    let mut regions = vec![RegionReport::default(); scene.fluid.len()];
    for (r, region) in scene.fluid.iter().enumerate() {
        let report = &mut regions[r];
        let own = match region.spacing {
            Some(spacing) => Discretisation::at(d, spacing, n.h_over_dx, &physics.kernel),
            None => grid,
        };
        let h0 = own.h0;
        for p in own.lattice.points_in(&region.shape) {
            report.sites += 1;
            let still = region.depth_at(p, bed_at(p));
            let left_out = if scene.fluid[..r].iter().any(|e| e.shape.contains(p, d)) {
                Some(&mut report.claimed)
            } else if inside_wall(p) {
                Some(&mut report.in_walls)
            } else if in_buffer(p) {
                Some(&mut report.in_buffers)
            } else if still <= 0.0 {
                Some(&mut report.dry)
            } else {
                None
            };
            if let Some(count) = left_out {
                *count += 1;
                continue;
            }
            report.placed += 1;
            let (eta, wave_velocity) =
                (region.wave.as_ref()).map_or((0.0, DVec2::ZERO), |w| w.at(p, scene.gravity, d));
            let (depth, velocity) = (still + eta, region.velocity + wave_velocity);
            let rho0 = physics.water_density * depth;
            let mass = rho0 * own.lattice.cell() / own.lattice_sum;
            let law = SmoothingLaw::new(h0 * rho0.powf(1.0 / d as f64), n.max_h_ratio * h0);
            fastest_wave = fastest_wave.max((scene.gravity * depth).sqrt() + velocity.length());
            fluid.push(fluid_column(p, velocity, mass, rho0, h0, law));
            fluid_mass += mass;
            nominal_volume += depth * own.lattice.cell();
        }
    }
    let mut walls = Vec::new();
    for (w, (shape, movable)) in wall_shapes.iter().enumerate() {
        for p in grid.lattice.points_in(shape) {
            if !wall_shapes[..w].iter().any(|(e, _)| e.contains(p, d)) {
                // The same lattice factor as the fluid, so that a wall particle carrying
                // the depth of the fluid beside it weighs what a fluid particle would.
                walls.push(wall_particle(
                    p,
                    grid.h0,
                    grid.calibrated_cell(),
                    movable.then_some(w as u32),
                ));
            }
        }
    }
    let report = SpawnReport {
        fluid_particles: fluid.len(),
        wall_particles: walls.len(),
        bed_particles: bed.as_ref().map_or(0, |b| b.grid.len()),
        fluid_mass,
        nominal_volume,
        lattice_sum: grid.lattice_sum,
        regions,
    };
    world.insert_resource(ColumnExtras {
        bed_sample: scene.bed.elevation != Elevation::Flat,
        manning: scene.bed.manning.as_ref().map(|roughness| match roughness {
            super::schema::Roughness::Uniform(n) => *n,
            super::schema::Roughness::Raster { .. } => 0.0,
        }),
    });
    spawn_fluid_columns(world, fluid);
    world.spawn_batch(walls);
    if let Some(bed) = bed {
        // Row by row, so that a bed particle's table row is its grid index.
        world.spawn_batch((0..bed.grid.len()).map(|k| {
            (
                BedParticle,
                Position(bed.grid.position(k)),
                BedElevation(bed.elevation[k]),
                Manning(bed.manning[k]),
            )
        }));
        world.insert_resource(bed.grid);
    }
    if let Some(fit) = fit {
        world.insert_resource(fit);
    }
    world.insert_resource(physics);
    world.insert_resource(grid);
    world.insert_resource(Numerics {
        cfl: n.cfl,
        newton_tolerance: n.newton_tolerance,
        newton_max_iterations: n.newton_max_iterations,
        max_speed: n.max_speed.unwrap_or(20.0 * fastest_wave),
        source_rate: 0.0,
    });
    world.insert_resource(SimClock {
        next_stop: scene.end_time,
        ..Default::default()
    });
    world.init_resource::<StepStats>();
    world.init_resource::<Safeguards>();
    world.init_resource::<Instability>();
    if !wall_shapes.is_empty() {
        world.insert_resource(WallGeometry::new(
            wall_shapes.iter().map(|(w, _)| (*w).clone()).collect(),
            d,
            WALL_CLEARANCE * grid.spacing,
            WALL_STRIDE * grid.spacing,
        ));
    }
    world.insert_resource(NeighbourGrid::new(LIST_SKIN));
    report
}

/// The components a scene's fluid columns carry beyond [`FluidBundle`], so that every
/// column, spawned with the scene or later at an open boundary, lives in one table.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct ColumnExtras {
    /// The bed under the column ([`BedSample`]), on a bed that is not flat.
    pub bed_sample: bool,
    /// Manning's n at the column, uniform or (0 until sampled) from a map.
    pub manning: Option<f64>,
}

/// Spawns fluid columns with the scene's [`ColumnExtras`], in order.
pub fn spawn_fluid_columns(
    world: &mut World,
    columns: impl IntoIterator<Item = FluidBundle>,
) -> Vec<Entity> {
    let extras = *world.resource::<ColumnExtras>();
    let fluid: Vec<Entity> = world.spawn_batch(columns).collect();
    if extras.bed_sample {
        world.insert_batch(fluid.iter().map(|&e| (e, BedSample::default())));
    }
    if let Some(n) = extras.manning {
        world.insert_batch(fluid.iter().map(|&e| (e, Manning(n))));
    }
    fluid
}

/// Replaces the fluid columns by `n` blank ones, for a keyframe whose columns came and
/// went to set their state in table order.
pub fn reset_fluid_columns(world: &mut World, n: usize) {
    let mut q = world.query_filtered::<Entity, With<FluidColumn>>();
    let old: Vec<Entity> = q.iter(world).collect();
    for e in old {
        world.despawn(e);
    }
    let law = SmoothingLaw::new(0.0, 0.0);
    let blank = fluid_column(DVec2::ZERO, DVec2::ZERO, 0.0, 0.0, 0.0, law);
    spawn_fluid_columns(world, vec![blank; n]);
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
        let s = super::super::Lattice::new(1, 0.005)
            .kernel_sum(&crate::kernel::Wendland::new(1), 0.006);
        assert!((report.fluid_mass - 1000.0 * 0.005 * 5.0 / s).abs() < 1e-9);
        let mut q = world.query_filtered::<(&Position, &Mass), With<FluidColumn>>();
        let first = q.iter(&world).next().unwrap();
        assert_eq!(first.0.0, DVec2::new(0.0025, 0.0));
        let mut w = world.query_filtered::<&Position, With<WallParticle>>();
        assert!(w.iter(&world).all(|p| p.0.x < 0.0));
    }

    #[test]
    fn water_by_level_fills_below_it_and_bed_rows_follow_the_grid() {
        let scene = parse_scene(
            r#"Scene(version: 1, name: "t", dimension: 2,
                numerics: (particle_spacing: 0.05),
                fluid: [(shape: Box(min: (0.0, 0.0), max: (2.0, 1.0)), level: 0.1)],
                bed: (elevation: Shapes([Plane(elevation: 0.0, slope: (0.1, 0.0))])),
                end_time: 1.0)"#,
            "t",
        )
        .unwrap();
        let mut world = World::new();
        let report = spawn_scene(&mut world, &scene);
        // The bed rises above the level at x = 1 m: water only on x < 1.
        let mut q = world.query_filtered::<(&Position, &Mass), With<FluidColumn>>();
        assert!(q.iter(&world).all(|(p, _)| p.0.x < 1.0));
        assert!((380..=420).contains(&report.fluid_particles), "{report:?}");
        // Deeper water weighs more.
        let (shallow, deep) = q.iter(&world).fold((f64::MAX, 0.0f64), |(s, d), (p, m)| {
            if p.0.x > 0.9 {
                (s.min(m.0), d)
            } else if p.0.x < 0.1 {
                (s, d.max(m.0))
            } else {
                (s, d)
            }
        });
        assert!(deep > 5.0 * shallow, "{deep} {shallow}");
        let grid = world.resource::<crate::bed::BedGrid>().clone();
        let mut bed = world.query_filtered::<&Position, With<BedParticle>>();
        let positions: Vec<DVec2> = bed.iter(&world).map(|p| p.0).collect();
        assert_eq!(positions.len(), grid.len());
        assert!((0..grid.len()).all(|k| positions[k] == grid.position(k)));
    }
}
