//! Walls with a prescribed motion: moving walls (pistons, paddles) and sliding gates.
//! `move_walls` (stage 1, `Kinematics`) places them for the current time, before the
//! neighbour grid; `mirror_about_wall_motion` (stage 4) makes their wall particles mirror
//! the fluid's velocity about the wall's own, so that a wall pushing the water is seen
//! to (E8 in the wall's frame).

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use swesph_engine::components::{Position, Velocity, WallAnchor, WallParticle};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{SimClock, WallGeometry};
use swesph_engine::scene::{Path, Scene};
use swesph_engine::tables::one_table;

/// Every wall piece that moves, with its path.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct WallMotions(pub Vec<(u32, Path)>);

impl WallMotions {
    /// The moving walls and sliding gates of `scene`, by wall piece.
    pub fn of(scene: &Scene) -> Self {
        let first_moving = scene.walls.len();
        let first_gate = scene.first_gate_piece();
        let moving = (scene.moving_walls.iter().enumerate())
            .map(|(i, w)| ((first_moving + i) as u32, w.path.clone()));
        let sliding = (scene.gates.iter().enumerate())
            .filter_map(|(g, gate)| Some(((first_gate + g) as u32, gate.path()?)));
        Self(moving.chain(sliding).collect())
    }
}

/// Wall particles' anchors and positions, for placing moving pieces.
pub type MovingWallQuery<'w, 's> =
    Query<'w, 's, (&'static WallAnchor, &'static mut Position), With<WallParticle>>;

/// Places every moving piece, its shape for the wall contact and its wall particles, at
/// its displacement for the current time.
pub fn move_walls(
    motions: Res<WallMotions>,
    clock: Res<SimClock>,
    mut geometry: ResMut<WallGeometry>,
    mut walls: MovingWallQuery,
) {
    for (k, path) in &motions.0 {
        let (offset, velocity) = path.at(clock.time);
        geometry.place(*k as usize, offset, velocity);
    }
    let geometry = &*geometry;
    if let Some((anchor, mut x)) = one_table(walls.contiguous_iter_mut().expect("dense query")) {
        (anchor, x.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(anchor, x)| {
                if let Some(k) = anchor.piece {
                    x.0 = anchor.rest + geometry.offset(k as usize);
                }
            });
    }
}

/// Wall particles' anchors and velocities, for mirroring about a piece's motion.
pub type WallVelocityQuery<'w, 's> =
    Query<'w, 's, (&'static WallAnchor, &'static mut Velocity), With<WallParticle>>;

/// Turns E8's mirrored velocity -v_f into 2 u - v_f on the particles of a piece moving at
/// u: the fluid's velocity mirrored about the wall's.
pub fn mirror_about_wall_motion(geometry: Res<WallGeometry>, mut walls: WallVelocityQuery) {
    if let Some((anchor, mut v)) = one_table(walls.contiguous_iter_mut().expect("dense query")) {
        (anchor, v.bypass_change_detection())
            .into_par_iter()
            .with_min_len(MIN_PARALLEL_LEN)
            .for_each(|(anchor, v)| {
                if let Some(k) = anchor.piece {
                    v.0 += 2.0 * geometry.velocity(k as usize);
                }
            });
    }
}
