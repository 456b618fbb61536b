//! The simulation's state as Foxglove's 3D panel draws it beside the frames (see
//! `swesph_engine::record::foxglove`): a point cloud of the bed particles, and the wall
//! pieces' outlines where they are now.

use bevy_ecs::prelude::*;
use swesph_engine::components::{BedElevation, BedParticle, Position};
use swesph_engine::record::cloud::{CloudLayout, PointCloud};
use swesph_engine::record::foxglove::{SceneUpdate, WallOutline};
use swesph_engine::resources::WallGeometry;
use swesph_engine::scene::domain;

use super::Simulation;

impl Simulation {
    /// How the log packs this scene's frames: its `outputs.fields` and precision, f32
    /// positions from the domain's lower corner.
    pub fn cloud_layout(&self) -> CloudLayout {
        let outputs = &self.scene.outputs;
        CloudLayout::new(&outputs.fields, outputs.precision, domain(&self.scene).0)
    }

    /// The bed particles at their elevation, or None on a flat bed.
    pub fn bed_cloud(&mut self) -> Option<PointCloud> {
        let mut q = (self.world).query_filtered::<(&Position, &BedElevation), With<BedParticle>>();
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for (p, b) in q.iter(&self.world) {
            x.push(p.0.x);
            y.push(p.0.y);
            z.push(b.0);
        }
        let time = self.clock().time;
        (!x.is_empty()).then(|| self.cloud_layout().pack_bed(time, &x, &y, &z))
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
