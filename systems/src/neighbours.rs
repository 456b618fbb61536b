//! Stage 2 of the force evaluation: the neighbour lists of the current positions and
//! smoothing lengths (see `swesph_engine::grid`).

use bevy_ecs::prelude::*;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength, WallParticle};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::tables::one_table;

use crate::distributed::Ranks;

/// The columns' positions and smoothing lengths, for the lists.
pub type FluidPlaces<'w, 's> =
    Query<'w, 's, (&'static Position, &'static SmoothingLength), With<FluidColumn>>;
/// The wall particles' positions and smoothing lengths, for the lists.
pub type WallPlaces<'w, 's> = Query<
    'w,
    's,
    (&'static Position, &'static SmoothingLength),
    (With<WallParticle>, Without<FluidColumn>),
>;

/// Keeps the fluid-fluid, fluid-wall and wall-fluid lists while they hold every
/// interacting pair, and rebuilds them when not.
/// On several ranks all keep the lists or all rebuild them, the columns handed on first
/// ([`crate::distributed::redistribute_columns`], E15).
pub fn refresh_neighbour_lists(
    mut grid: ResMut<NeighbourGrid>,
    fluid: FluidPlaces,
    walls: WallPlaces,
    ranks: Option<ResMut<Ranks>>,
) {
    let (fx, fh) = one_table(fluid.contiguous_iter().expect("dense query")).unwrap_or_default();
    let (wx, wh) = one_table(walls.contiguous_iter().expect("dense query")).unwrap_or_default();
    match ranks {
        None => {
            grid.refresh(fx, fh, wx, wh);
        }
        Some(mut ranks) => {
            let keeps = grid.keeps(fx, fh, wx, |m| ranks.largest(m));
            ranks.rebuild = !keeps;
        }
    }
}
