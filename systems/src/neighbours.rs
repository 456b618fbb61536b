//! Stage 2 of the force evaluation: the neighbour lists of the current positions and
//! smoothing lengths (see `swesph_engine::grid`).

use bevy_ecs::prelude::*;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength, WallParticle};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::tables::one_table;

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
pub fn refresh_neighbour_lists(
    mut grid: ResMut<NeighbourGrid>,
    fluid: FluidPlaces,
    walls: WallPlaces,
) {
    let (fx, fh) = one_table(fluid.contiguous_iter().expect("dense query")).unwrap_or_default();
    let (wx, wh) = one_table(walls.contiguous_iter().expect("dense query")).unwrap_or_default();
    grid.refresh(fx, fh, wx, wh);
}
