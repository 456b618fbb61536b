//! Step stage 9, after the exchange: the fluid table sorted back into rows, so that
//! columns near in space stay near in memory.
//!
//! Columns are spawned row by row (y, then x), and a flow that only moves them keeps that
//! order well enough (README, Speed: particle order). Open boundaries scramble it: a
//! removed column's row is taken by the table's last, and entering columns join at the
//! end, so in time the neighbours of a column lie all over the table and each sum's loads
//! miss the cache (in a random order the radial dam break ran 2.1x slower). Every
//! [`REORDER_INTERVAL`] steps the table is sorted by rows one particle spacing tall, then
//! by x. The state a step reads before it writes (what a keyframe holds) moves with its
//! column; the rest is made again by the next evaluation, and the lists are rebuilt.

use bevy_ecs::prelude::*;
use swesph_engine::components::{
    Alpha, Density, FluidColumn, Mass, Position, SmoothingLaw, SmoothingLength, Velocity,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::resources::SimClock;
use swesph_engine::tables::one_table;

/// Steps between two sorts of the fluid table.
pub const REORDER_INTERVAL: u64 = 100;

/// The height of the rows the fluid table is sorted into (m): the scene's particle
/// spacing, which makes the order of the spawn.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct RowHeight(pub f64);

pub type FluidStateQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static mut Position,
        &'static mut Velocity,
        &'static mut Mass,
        &'static mut Density,
        &'static mut SmoothingLength,
        &'static mut Alpha,
        &'static mut SmoothingLaw,
    ),
    With<FluidColumn>,
>;

/// The rows of `x` in the order of rows of height `row` (by y), then of x; a stable sort,
/// so ties keep their order.
pub fn row_order(x: &[Position], row: f64, order: &mut Vec<u32>) {
    let key = |i: u32| {
        let p = x[i as usize].0;
        ((p.y / row).floor(), p.x)
    };
    order.clear();
    order.extend(0..x.len() as u32);
    order.sort_by(|&a, &b| {
        let ((row_a, x_a), (row_b, x_b)) = (key(a), key(b));
        row_a.total_cmp(&row_b).then(x_a.total_cmp(&x_b))
    });
}

/// Puts `items[order[k]]` at k.
fn permute<T: Copy>(items: &mut [T], order: &[u32]) {
    let sorted: Vec<T> = order.iter().map(|&i| items[i as usize]).collect();
    items.copy_from_slice(&sorted);
}

/// Every [`REORDER_INTERVAL`] steps, sorts the fluid table into rows ([`row_order`]) and
/// has the lists rebuilt; a table already in order is left as it is.
pub fn sort_fluid_into_rows(
    clock: Res<SimClock>,
    row: Res<RowHeight>,
    mut grid: ResMut<NeighbourGrid>,
    mut fluid: FluidStateQuery,
    mut order: Local<Vec<u32>>,
) {
    if !clock.step.is_multiple_of(REORDER_INTERVAL) {
        return;
    }
    let Some((mut x, mut v, mut m, mut rho, mut h, mut alpha, mut law)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    row_order(&x, row.0, &mut order);
    if order.iter().enumerate().all(|(k, &i)| k == i as usize) {
        return;
    }
    permute(x.bypass_change_detection(), &order);
    permute(v.bypass_change_detection(), &order);
    permute(m.bypass_change_detection(), &order);
    permute(rho.bypass_change_detection(), &order);
    permute(h.bypass_change_detection(), &order);
    permute(alpha.bypass_change_detection(), &order);
    permute(law.bypass_change_detection(), &order);
    grid.invalidate();
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_ecs::system::RunSystemOnce;
    use glam::DVec2;
    use swesph_engine::components::fluid_column;

    /// A 6 x 4 lattice of spacing 0.1 m, spawned in a scrambled order, each column's state
    /// made from its place, and lists built for it.
    fn scrambled() -> World {
        let mut world = World::new();
        let places: Vec<DVec2> = (0..24)
            .map(|k| (7 * k) % 24)
            .map(|k| {
                DVec2::new(
                    0.1 * (k % 6) as f64,
                    0.1 * (k / 6) as f64 + 0.003 * (k % 2) as f64,
                )
            })
            .collect();
        world.spawn_batch(places.iter().map(|&p| {
            let law = SmoothingLaw {
                scale: p.x,
                max: p.y,
            };
            let mut column = fluid_column(p, 2.0 * p, 1.0 + p.x, 10.0 + p.y, 0.12 + p.x, law);
            column.6 = Alpha(0.5 + p.y);
            column
        }));
        world.insert_resource(SimClock {
            step: 2 * REORDER_INTERVAL,
            ..Default::default()
        });
        world.insert_resource(RowHeight(0.1));
        let mut grid = NeighbourGrid::new(0.3);
        let mut q = world.query_filtered::<(&Position, &SmoothingLength), With<FluidColumn>>();
        let (x, h): (Vec<Position>, Vec<SmoothingLength>) =
            q.iter(&world).map(|(x, h)| (*x, *h)).unzip();
        grid.rebuild(&x, &h, &[], &[]);
        world.insert_resource(grid);
        world
    }

    fn table(world: &mut World) -> Vec<(DVec2, DVec2, f64, f64, f64, f64, SmoothingLaw)> {
        let mut q = world.query_filtered::<(
            &Position,
            &Velocity,
            &Mass,
            &Density,
            &SmoothingLength,
            &Alpha,
            &SmoothingLaw,
        ), With<FluidColumn>>();
        q.iter(world)
            .map(|(x, v, m, rho, h, a, law)| (x.0, v.0, m.0, rho.0, h.0, a.0, *law))
            .collect()
    }

    #[test]
    fn a_scrambled_table_is_sorted_into_rows_and_each_column_keeps_its_state() {
        let mut world = scrambled();
        world.run_system_once(sort_fluid_into_rows).unwrap();
        let sorted = table(&mut world);
        // Row by row (y within a row varies by 3 mm), x increasing along each.
        for (k, &(x, v, m, rho, h, a, law)) in sorted.iter().enumerate() {
            let p = DVec2::new(0.1 * (k % 6) as f64, 0.1 * (k / 6) as f64);
            assert!((x - p).length() < 0.005, "row {k} holds the column at {x}");
            assert_eq!(
                (v, m, rho, h, a),
                (2.0 * x, 1.0 + x.x, 10.0 + x.y, 0.12 + x.x, 0.5 + x.y)
            );
            assert_eq!((law.scale, law.max), (x.x, x.y));
        }
        // The lists named the old rows: the next refresh rebuilds them.
        assert_eq!(world.resource::<NeighbourGrid>().built_from(), None);
    }

    #[test]
    fn a_table_in_order_or_a_step_between_sorts_is_left_as_it_is() {
        let mut world = scrambled();
        world.resource_mut::<SimClock>().step += 1;
        let before = table(&mut world);
        world.run_system_once(sort_fluid_into_rows).unwrap();
        assert_eq!(table(&mut world), before);
        assert!(world.resource::<NeighbourGrid>().built_from().is_some());
        world.resource_mut::<SimClock>().step -= 1;
        world.run_system_once(sort_fluid_into_rows).unwrap();
        let sorted = table(&mut world);
        assert_ne!(sorted, before);
        // Sorted once, and lists built for the sorted table: a second sort keeps both.
        let (x, h): (Vec<Position>, Vec<SmoothingLength>) = sorted
            .iter()
            .map(|s| (Position(s.0), SmoothingLength(s.4)))
            .unzip();
        world
            .resource_mut::<NeighbourGrid>()
            .rebuild(&x, &h, &[], &[]);
        world.run_system_once(sort_fluid_into_rows).unwrap();
        assert_eq!(table(&mut world), sorted);
        assert!(world.resource::<NeighbourGrid>().built_from().is_some());
    }
}
