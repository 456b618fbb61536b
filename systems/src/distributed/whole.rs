//! The whole run on rank 0, for its log and its summary (E15): a simulation of the scene
//! that never steps, set before each output to the state of every rank's own columns in
//! global order, the walls (the gates opened, the moving walls moved), the clock, the counts summed over the ranks and, for a
//! keyframe, what the lists were built from. Rank 0 then writes every output of a run
//! (frames, diagnostics, gauges, keyframes, the summary) from it with the code one
//! process uses, so the log is one process's, byte for byte, and a keyframe resumes on
//! any number of ranks.

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::bed::BedPoint;
use swesph_engine::components::{
    Acceleration, Alpha, BedSample, Density, DensityRate, FluidColumn, Mass, Position, Safeguarded,
    SmoothingLaw, SmoothingLength, SphState, StepStart, Velocity, WallParticle,
};
use swesph_engine::grid::{ListsBuiltFrom, NeighbourGrid};
use swesph_engine::resources::{Safeguards, SimClock, StepStats, WallGeometry};
use swesph_engine::scene::reset_fluid_columns;

use super::{ColumnRef, ROW, Ranks, column_of, row_of};
use crate::Simulation;
use crate::open_boundaries::{self, OpenBoundaries};
use crate::refinement::Refinements;
use crate::simulation::keyframe::StateRowMut;

/// A column as gathered: its row as sent between ranks, where its lists were built (x,
/// y, h) and the bed under it (b, grad b, grad grad b).
const GATHERED: usize = ROW + 3 + 7;

/// Sets `whole` (rank 0's; none on the other ranks) to the run's state on all ranks, its
/// lists' build too where `lists` (a keyframe holds it). Every rank calls it at once.
pub fn gather_whole(sim: &mut Simulation, whole: Option<&mut Simulation>, lists: bool) {
    let (safeguards, stats) = totals_over_ranks(&sim.world);
    let refined = refinements_over_ranks(&sim.world);
    let rows = gathered_rows(&mut sim.world);
    let Some(whole) = whole else {
        return;
    };
    // Columns that came and went at the open boundaries, and the buffers' particles: the
    // whole run takes the tables' sizes and the buffers from the boundaries' keyframe
    // section of this rank, which holds every wall particle.
    if sim.world.contains_resource::<OpenBoundaries>() {
        let mut section = open_boundaries::keyframe::save(&mut sim.world);
        section.fluid_columns = rows.len();
        open_boundaries::keyframe::restore(&mut whole.world, &section)
            .expect("this rank's own section");
        let local = &sim.world.resource::<OpenBoundaries>().buffers;
        let mut boundaries = whole.world.resource_mut::<OpenBoundaries>();
        for (b, from) in boundaries.buffers.iter_mut().zip(local) {
            (b.inflow, b.outflow) = (from.inflow, from.outflow);
        }
    }
    let mut q = whole.world.query_filtered::<(), With<FluidColumn>>();
    if q.iter(&whole.world).len() != rows.len() {
        reset_fluid_columns(&mut whole.world, rows.len());
    }
    set_columns(&mut whole.world, &rows);
    if let Some(refined) = refined {
        whole.world.insert_resource(refined);
    }
    // The gates opened since, and where the moving walls are.
    if let Some(geometry) = sim.world.get_resource::<WallGeometry>().cloned() {
        let done = whole.world.resource::<WallGeometry>().removals().len();
        for batch in &geometry.removals()[done..] {
            crate::gates::remove_pieces(&mut whole.world, batch);
        }
        *whole.world.resource_mut::<WallGeometry>() = geometry;
    }
    let mut q =
        (sim.world).query_filtered::<SphState, (With<WallParticle>, Without<FluidColumn>)>();
    let walls: Vec<_> = q.iter(&sim.world).collect();
    let mut w =
        (whole.world).query_filtered::<StateRowMut, (With<WallParticle>, Without<FluidColumn>)>();
    for ((mut x, mut v, mut m, mut rho, mut h, mut alpha), from) in
        w.iter_mut(&mut whole.world).zip(walls)
    {
        (*x, *v, *m, *rho, *h, *alpha) = (*from.0, *from.1, *from.2, *from.3, *from.4, *from.5);
    }
    *whole.world.resource_mut::<SimClock>() = *sim.world.resource::<SimClock>();
    *whole.world.resource_mut::<Safeguards>() = safeguards;
    *whole.world.resource_mut::<StepStats>() = stats;
    whole.follow_outputs_of(sim);
    if lists {
        let local = sim.world.resource::<NeighbourGrid>().built_from();
        let mut grid = whole.world.resource_mut::<NeighbourGrid>();
        match local {
            Some(local) => {
                let built = |k: usize| rows.iter().map(move |r| r[ROW + k]).collect();
                let from = ListsBuiltFrom {
                    fluid_x: built(0),
                    fluid_y: built(1),
                    fluid_h: built(2),
                    ..local
                };
                grid.restore(&from).expect("lists built on the ranks");
            }
            None => grid.invalidate(),
        }
    }
}

/// The safeguards' counts and the solver's figures over all ranks: each rank's own
/// summed (the most iterations: the largest), the contact's sums as they stand (every
/// rank adds all ranks' in global order), the forced rebuilds as every rank has them.
pub(super) fn totals_over_ranks(world: &World) -> (Safeguards, StepStats) {
    let mut safeguards = *world.resource::<Safeguards>();
    let mut stats = *world.resource::<StepStats>();
    let mut values: Vec<u64> = (safeguards.counts().iter())
        .flat_map(|(_, c)| [c.times, c.columns])
        .chain([stats.newton_iterations_total, stats.capped_particles as u64])
        .collect();
    let ranks = world.resource::<Ranks>();
    ranks.transport.sum(&mut values);
    for (k, c) in safeguards.counts_mut().into_iter().enumerate() {
        (c.times, c.columns) = (values[2 * k], values[2 * k + 1]);
    }
    let [.., total, capped] = values[..] else {
        unreachable!("the counts and two figures")
    };
    let [most] = ranks.largest([f64::from(stats.newton_iterations_max)]);
    stats.newton_iterations_total = total;
    stats.capped_particles = capped as usize;
    stats.newton_iterations_max = most as u32;
    (safeguards, stats)
}

/// The splits and merges over all ranks, each rank's own summed, where the scene
/// refines.
fn refinements_over_ranks(world: &World) -> Option<Refinements> {
    let mine = *world.get_resource::<Refinements>()?;
    let mut counts = [mine.splits, mine.daughters, mine.merges];
    world.resource::<Ranks>().transport.sum(&mut counts);
    let [splits, daughters, merges] = counts;
    Some(Refinements {
        splits,
        daughters,
        merges,
    })
}

/// Every rank's own columns as gathered, on rank 0 in global order; none elsewhere.
fn gathered_rows(world: &mut World) -> Vec<[f64; GATHERED]> {
    let built = world.resource::<NeighbourGrid>().built_from();
    let mut q =
        world.query_filtered::<(ColumnRef<'static>, Option<&BedSample>), With<FluidColumn>>();
    let ranks = world.resource::<Ranks>();
    let mut mine = Vec::new();
    for (i, (column, bed)) in q.iter(world).enumerate() {
        if !ranks.owns(i) {
            continue;
        }
        mine.extend(row_of(ranks.global_row(i), column));
        match &built {
            Some(b) => mine.extend([b.fluid_x[i], b.fluid_y[i], b.fluid_h[i]]),
            None => mine.extend([0.0; 3]),
        }
        let b = bed.map_or(BedPoint::default(), |b| b.0);
        let k = b.curvature.to_cols_array();
        mine.extend([
            b.elevation,
            b.gradient.x,
            b.gradient.y,
            k[0],
            k[1],
            k[2],
            k[3],
        ]);
    }
    let mut send = vec![Vec::new(); ranks.transport.ranks()];
    send[0] = mine;
    let received = ranks.transport.exchange(send).concat();
    // The global rows are 0..columns, each owned once: each row goes to its place.
    let mut rows = vec![[0.0; GATHERED]; received.len() / GATHERED];
    for r in received.chunks_exact(GATHERED) {
        rows[r[0] as usize].copy_from_slice(r);
    }
    rows
}

/// Sets the whole run's columns, in global order, to `rows`.
fn set_columns(world: &mut World, rows: &[[f64; GATHERED]]) {
    let mut q = world.query_filtered::<(
        &mut Position,
        &mut Velocity,
        &mut Mass,
        &mut Density,
        &mut SmoothingLength,
        &mut Alpha,
        &mut Acceleration,
        &mut DensityRate,
        &mut SmoothingLaw,
        &mut StepStart,
        &mut Safeguarded,
        Option<&mut BedSample>,
    ), With<FluidColumn>>();
    assert_eq!(q.iter(world).len(), rows.len(), "the columns of all ranks");
    for (c, r) in q.iter_mut(world).zip(rows) {
        let (
            mut x,
            mut v,
            mut m,
            mut rho,
            mut h,
            mut alpha,
            mut a,
            mut rate,
            mut law,
            mut start,
            mut marks,
            bed,
        ) = c;
        let (_, x1, v1, m1, rho1, h1, alpha1, a1, rate1, law1, start1, marks1) = column_of(r);
        (*x, *v, *m, *rho, *h, *alpha) = (x1, v1, m1, rho1, h1, alpha1);
        (*a, *rate, *law, *start, *marks) = (a1, rate1, law1, start1, marks1);
        if let Some(mut bed) = bed {
            let b = &r[ROW + 3..];
            bed.0 = BedPoint {
                elevation: b[0],
                gradient: DVec2::new(b[1], b[2]),
                curvature: glam::DMat2::from_cols_array(&[b[3], b[4], b[5], b[6]]),
            };
        }
    }
}
