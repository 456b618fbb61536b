//! The simulation's state as Foxglove's 3D panel draws it (see
//! `swesph_engine::record::foxglove`): a point cloud of every fluid and wall particle,
//! one of the bed particles, and the wall pieces' outlines where they are now.

use bevy_ecs::prelude::*;
use swesph_engine::components::{
    BedElevation, BedParticle, BedSample, Density, FluidColumn, Position, Velocity, WallParticle,
};
use swesph_engine::record::foxglove::{
    CloudPoint, PointCloud, PointKind, SceneUpdate, WallOutline,
};
use swesph_engine::resources::{Physics, WallGeometry};

use super::Simulation;

impl Simulation {
    /// Fluid columns (z = surface) and wall particles (z = 0), in table order.
    pub fn point_cloud(&mut self) -> PointCloud {
        let rho_w = self.world.resource::<Physics>().water_density;
        let mut points = Vec::new();
        let mut fluid = self.world.query_filtered::<(
            &Position,
            &Velocity,
            &Density,
            Option<&BedSample>,
        ), With<FluidColumn>>();
        for (x, v, rho, bed) in fluid.iter(&self.world) {
            let depth = rho.0 / rho_w;
            points.push(CloudPoint {
                position: x.0,
                z: depth + bed.map_or(0.0, |b| b.0.elevation),
                depth,
                velocity: v.0,
                kind: PointKind::Fluid,
            });
        }
        let mut walls = (self.world)
            .query_filtered::<(&Position, &Velocity, &Density), (With<WallParticle>, Without<FluidColumn>)>();
        for (x, v, rho) in walls.iter(&self.world) {
            points.push(CloudPoint {
                position: x.0,
                z: 0.0,
                depth: rho.0 / rho_w,
                velocity: v.0,
                kind: PointKind::Wall,
            });
        }
        PointCloud::new(self.clock().time, &points)
    }

    /// The bed particles at their elevation, or None on a flat bed.
    pub fn bed_cloud(&mut self) -> Option<PointCloud> {
        let mut q = (self.world).query_filtered::<(&Position, &BedElevation), With<BedParticle>>();
        let points: Vec<CloudPoint> = (q.iter(&self.world))
            .map(|(x, b)| CloudPoint {
                position: x.0,
                z: b.0,
                depth: 0.0,
                velocity: glam::DVec2::ZERO,
                kind: PointKind::Bed,
            })
            .collect();
        (!points.is_empty()).then(|| PointCloud::new(self.clock().time, &points))
    }

    /// Every wall piece where it is now, a removed one as a deletion; None for a scene
    /// without walls.
    pub fn wall_update(&self) -> Option<SceneUpdate> {
        let geometry = self.world.get_resource::<WallGeometry>()?;
        let (walls, moving) = (self.scene.walls.len(), self.scene.moving_walls.len());
        let pieces: Vec<WallOutline> = (self.scene.wall_pieces().into_iter().enumerate())
            .map(|(k, (shape, _))| WallOutline {
                piece: k,
                kind: match k {
                    k if k < walls => "wall",
                    k if k < walls + moving => "moving wall",
                    _ => "gate",
                },
                outlines: (!geometry.is_removed(k)).then(|| {
                    let offset = geometry.offset(k);
                    (shape.outlines().into_iter())
                        .map(|o| o.into_iter().map(|p| p + offset).collect())
                        .collect()
                }),
            })
            .collect();
        Some(SceneUpdate::walls(self.clock().time, &pieces))
    }
}
