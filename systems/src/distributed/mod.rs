//! A run on several ranks (method E15). Each rank holds the columns it owns and copies of
//! those of other ranks its own may pair with (its halo), all in global order (the rows
//! of one process), and runs the step's systems over all of them. A halo copy's own
//! sums lack neighbours, so what it computes from them is replaced by its owner's: its
//! rho, h and alpha after the density solve, its acceleration and drho/dt after the
//! forces. Its per-particle updates (the integrator, the bed, friction, source terms)
//! then take exactly its owner's inputs and give its owner's results, so a copy equals
//! its original at every point where a step reads it, and the
//! time step, the lists' test and the stability check, taken over a rank's columns and
//! combined over the ranks, are one process's; a run that goes unstable stops on every
//! rank with the message one process gives; the safeguards and the solver's work are
//! counted by the rank that owns each column ([`Ranks::counts`]). The lists are rebuilt on all ranks
//! together; each rebuild first moves the columns that left a rank's region to their
//! new owner and sends each rank its halo anew ([`redistribute_columns`]).
//!
//! Walls are held whole by every rank, which all move them and open their gates alike,
//! each wall particle's state extrapolated (E8) by the rank whose region held it at the
//! last build of the lists and given to all ([`share_walls`]).
//!
//! The bed and its particles are held whole by every rank too.
//!
//! A run's log and summary are written by rank 0 from the whole run it holds, set from
//! all ranks' before each output ([`gather_whole`], [`crate::run::run_scene_on_ranks`]);
//! [`run_on_ranks`] steps a scene without them, to its final state and counts.
//!
//! At the open boundaries every rank moves the buffers and imposes their state alike,
//! from the interior state summed over every rank's own columns in global order; the
//! columns that leave and come keep one process's rows ([`rows::Renumbering`]), and the
//! lists are then rebuilt, the columns handed on.
//!
//! Columns split (E14) by their owner, the daughters numbered as one process numbers
//! them ([`rows::Renumbering`]); columns merge as every rank finds from all ranks' own
//! choices in global order.
//!
//! A program's own plugins and source terms run on every rank, over its own columns and
//! its halo copies, as the built-in ones do; those that keep state of their own are
//! refused (`run::run_scene_on_ranks`).

pub mod in_process;
#[cfg(feature = "mpi")]
pub mod mpi;
pub(crate) mod rows;
mod timed;
mod whole;
mod widen;

pub use timed::Timed;

pub use whole::gather_whole;
pub use widen::widen_halo_for_density;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use bevy_ecs::prelude::*;
use glam::DVec2;
use swesph_engine::components::{
    Acceleration, Alpha, Density, DensityRate, FluidBundle, FluidColumn, Mass, Position,
    Safeguarded, SmoothingLaw, SmoothingLength, StepStart, Velocity, WallParticle,
};
use swesph_engine::decomposition::{
    Collective, Decomposition, Reach, Region, Tile, halo_ranks, imbalance,
};
use swesph_engine::grid::{NeighbourGrid, list_radius, median, median_stride};
use swesph_engine::record::ParticleFrame;
use swesph_engine::resources::{SafeguardCount, Safeguards, StepStats};
use swesph_engine::scene::{Scene, spawn_fluid_columns};
use swesph_engine::schedule::{EvaluateForces, ForceStage};

use swesph_engine::tables::one_table;

use crate::Simulation;
use crate::walls::WallStateQuery;

/// How ranks reach one another: sums and extremes over all of them, and an exchange in
/// which each sends every other a buffer of its own. MPI is one (the `mpi` feature's
/// example); [`in_process::Threads`] runs ranks as threads of one process.
pub trait Transport: Collective + Send + Sync {
    /// This rank, 0..ranks.
    fn rank(&self) -> usize;
    /// How many ranks there are.
    fn ranks(&self) -> usize;
    /// Sends `send[q]` to each rank q; returns what each rank sent this one, by rank.
    fn exchange(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>>;

    /// [`Transport::exchange`] where each rank knows how many values each other sends
    /// it (`sizes`, by rank): only the ranks with something to send or to get need
    /// meet, the neighbours of a halo exchange. The same as `exchange` by default.
    fn exchange_known(&self, send: Vec<Vec<f64>>, sizes: &[usize]) -> Vec<Vec<f64>> {
        let received = self.exchange(send);
        debug_assert!(received.iter().map(Vec::len).eq(sizes.iter().copied()));
        received
    }
}

/// A column as sent: global row, x, v, m, rho, h, alpha, a, drho/dt, its law, x^n, v^n
/// and its safeguard marks.
const ROW: usize = 20;

/// The regions are cut anew at a redistribution where the most loaded rank holds more
/// than this times the mean count, by default ([`Ranks::rebalance_above`]): the radial
/// dam break on 3 ranks drifted to 1.30 (851, 558 and 562 of 1,971 columns) with the
/// regions of the start.
pub const REBALANCE_ABOVE: f64 = 1.1;

/// A tile as sent: its cell, its bounds' corners, its radius.
const TILE: usize = 7;

/// This rank's part of the run: its transport, the regions, which local columns it owns,
/// and the halo it sends and receives.
#[derive(Resource)]
pub struct Ranks {
    transport: Arc<dyn Transport>,
    regions: Decomposition,
    /// The global row of each local column, in table order: ascending after a
    /// redistribution, not always once columns have been split or exchanged at an open
    /// boundary since (the tests' split and open-boundary scenes find it out of order).
    global: Vec<u64>,
    /// Whether this rank owns each local column.
    owned: Vec<bool>,
    /// Local rows of the columns this rank sends each rank as halo, in the order sent.
    send: Vec<Vec<u32>>,
    /// Local rows of the halo copies from each rank, in the order they come.
    receive: Vec<Vec<u32>>,
    /// The columns of all ranks.
    columns: u64,
    /// The lists' relative skin (`NeighbourGrid::skin`).
    skin: f64,
    /// The scene's dimension, for the bisection.
    dimension: usize,
    /// Which wall particles this rank extrapolates for all (E8): those in its region at
    /// the last build. Each rank holds them all, in global order.
    walls_mine: Vec<bool>,
    /// The lists no longer hold: the columns move and the halos are sent anew before the
    /// next build ([`redistribute_columns`]).
    pub(crate) rebuild: bool,
    /// What this rank sent the others, for the figures.
    pub traffic: Traffic,
    /// The global row of the first column the stability check found faulty here.
    fault: Option<u64>,
    /// The load past which the regions are cut anew ([`REBALANCE_ABOVE`]).
    rebalance_above: f64,
}

/// What a rank sent the others.
#[derive(Debug, Default)]
pub struct Traffic {
    /// Times the columns were handed on and the halos sent anew.
    pub redistributions: u64,
    /// Times the regions were cut anew first, the load having drifted.
    pub rebalances: u64,
    /// Times the halo was widened for a rebuild the density solve forced.
    pub widenings: u64,
    /// Bytes sent in those.
    pub redistribution_bytes: AtomicU64,
    /// Bytes sent to keep the halo copies equal to their owners between them.
    pub halo_bytes: AtomicU64,
}

impl Ranks {
    /// The largest of each value over the ranks.
    pub fn largest<const N: usize>(&self, mut values: [f64; N]) -> [f64; N] {
        self.transport.max(&mut values);
        values
    }

    /// The least of a value over the ranks.
    pub fn least(&self, value: f64) -> f64 {
        let mut v = [value];
        self.transport.min(&mut v);
        v[0]
    }

    /// Whether any rank says so.
    pub fn any(&self, yes: bool) -> bool {
        self.transport.any(yes)
    }

    /// Cuts the regions anew at a redistribution where the most loaded rank holds more
    /// than `ratio` times the mean count (infinity: never); every rank sets the same.
    pub fn rebalance_above(&mut self, ratio: f64) {
        self.rebalance_above = ratio;
    }

    /// Whether any rank says so, of each, in one reduction.
    pub fn any_of<const N: usize>(&self, yes: [bool; N]) -> [bool; N] {
        let mut counts = yes.map(u64::from);
        self.transport.sum(&mut counts);
        counts.map(|c| c > 0)
    }

    /// The columns of all ranks.
    pub fn columns(&self) -> usize {
        self.columns as usize
    }

    /// Whether local column `i` counts here: whether this rank owns it, where there are
    /// ranks (a halo copy is counted by its owner). Counts of safeguards and of the
    /// solver's work count only what a rank owns.
    pub fn counts(ranks: Option<&Ranks>, i: usize) -> bool {
        ranks.is_none_or(|r| r.owned[i])
    }

    /// The pairs of this rank's own columns and every other rank's, the nonzero ones, in
    /// global order: what a sum over all columns adds, in one process's order.
    pub fn in_global_order(&self, values: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mine = (values.iter().enumerate())
            .filter(|&(i, v)| self.owned[i] && *v != (0.0, 0.0))
            .map(|(i, v)| (self.global[i], [v.0, v.1]))
            .collect();
        (self.all_by_row(mine).into_iter())
            .map(|(_, v)| (v[0], v[1]))
            .collect()
    }

    /// Every rank's `mine` (global row, values), by global row: what a sum in one
    /// process's order adds.
    pub fn all_by_row<const N: usize>(&self, mine: Vec<(u64, [f64; N])>) -> Vec<(u64, [f64; N])> {
        let flat = mine
            .iter()
            .flat_map(|(row, v)| std::iter::once(*row as f64).chain(*v));
        let all = self.gather(flat.collect()).concat();
        let mut rows: Vec<(u64, [f64; N])> = (all.chunks_exact(N + 1))
            .map(|r| (r[0] as u64, r[1..].try_into().expect("N values")))
            .collect();
        rows.sort_unstable_by_key(|&(row, _)| row);
        rows
    }

    /// Notes local column `i` as found faulty by the stability check; returns its global
    /// row.
    pub fn faulty(&mut self, i: usize) -> u64 {
        let row = self.global[i];
        self.fault = Some(row);
        row
    }

    /// The message of the instability of lowest global row over the ranks, on every rank
    /// (`mine` this rank's, if any): one process reports its first faulty column.
    pub(crate) fn first_fault(&self, mine: Option<&str>) -> String {
        let row = self.fault.unwrap_or(u64::MAX) as f64;
        let reports = self.gather(mine.map_or_else(Vec::new, |m| report(row, m)));
        let first = (reports.iter().filter(|r| !r.is_empty()))
            .min_by(|a, b| a[0].total_cmp(&b[0]))
            .expect("a rank reported");
        text_of(first)
    }

    /// The halo copies this rank holds.
    pub fn halo_copies(&self) -> usize {
        self.receive.iter().map(Vec::len).sum()
    }

    /// The columns this rank owns.
    pub fn own_columns(&self) -> usize {
        self.owned.iter().filter(|&&o| o).count()
    }

    /// Whether this rank owns local column `i`.
    pub fn owns(&self, i: usize) -> bool {
        self.owned[i]
    }

    /// The local column of global row `row`, where this rank holds it and its rows stand
    /// in global order (as they do from one build of the lists to the next).
    pub fn local_of(&self, row: u64) -> Option<usize> {
        self.global.binary_search(&row).ok()
    }

    /// The global row of local column `i`.
    pub fn global_row(&self, i: usize) -> u64 {
        self.global[i]
    }

    /// Sends each rank its halo copies' values from their owners here, `read(i)` those of
    /// local column i, to the neighbouring ranks only (each knows what it gets). Returns
    /// what every rank sent this one, for [`Ranks::take_from_owners`].
    pub fn send_to_halos<const N: usize>(&self, read: impl Fn(usize) -> [f64; N]) -> Vec<Vec<f64>> {
        let send: Vec<Vec<f64>> = (self.send.iter())
            .map(|rows| rows.iter().flat_map(|&i| read(i as usize)).collect())
            .collect();
        let bytes = send.iter().map(|b| 8 * b.len() as u64).sum();
        self.traffic.halo_bytes.fetch_add(bytes, Ordering::Relaxed);
        let sizes: Vec<usize> = self.receive.iter().map(|rows| N * rows.len()).collect();
        self.transport.exchange_known(send, &sizes)
    }

    /// Gives each halo copy the values its owner sent: `write(i, values)` for local
    /// column i.
    pub fn take_from_owners<const N: usize>(
        &self,
        received: Vec<Vec<f64>>,
        mut write: impl FnMut(usize, [f64; N]),
    ) {
        for (rows, values) in self.receive.iter().zip(received) {
            for (&i, v) in rows.iter().zip(values.chunks_exact(N)) {
                write(i as usize, v.try_into().expect("N values"));
            }
        }
    }

    /// Every rank's `mine`, by rank.
    fn gather(&self, mine: Vec<f64>) -> Vec<Vec<f64>> {
        self.transport.exchange(vec![mine; self.transport.ranks()])
    }

    /// The median h of the columns at global rows 0, s, 2 s, ... (E15), `h(i)` that of
    /// local column i.
    pub fn median_h(&self, h: impl Fn(usize) -> f64) -> f64 {
        let stride = median_stride(self.columns as usize) as u64;
        let sample = (0..self.global.len())
            .filter(|&i| self.owned[i] && self.global[i].is_multiple_of(stride))
            .map(h)
            .collect();
        median(&mut self.gather(sample).concat())
    }

    /// Where every rank's own columns reach with list radii `radius(i)` at positions `x`.
    /// The wall particles it extrapolates count where their own radius, `wall_radius(h)`,
    /// reaches from `walls` (every wall particle's place and h).
    fn reaches(
        &self,
        x: &[DVec2],
        radius: impl Fn(usize) -> f64,
        (walls, wall_radius): (&[(DVec2, f64)], impl Fn(f64) -> f64),
        width: f64,
    ) -> Vec<Reach> {
        let own = (0..x.len())
            .filter(|&i| self.owned[i])
            .map(|i| (x[i], radius(i)));
        let walls = (walls.iter().zip(&self.walls_mine))
            .filter(|(_, mine)| **mine)
            .map(|(&(w, h), _)| (w, wall_radius(h)));
        let reach = Reach::of(own.chain(walls), width);
        let tiles = reach.tiles.iter().flat_map(|t| {
            let (b, c) = (t.bounds, t.cell);
            [
                c.0 as f64, c.1 as f64, b.min.x, b.min.y, b.max.x, b.max.y, t.radius,
            ]
        });
        (self.gather(tiles.collect()).iter())
            .map(|flat| {
                let tile = |t: &[f64]| Tile {
                    cell: (t[0] as i64, t[1] as i64),
                    bounds: Region {
                        min: DVec2::new(t[2], t[3]),
                        max: DVec2::new(t[4], t[5]),
                    },
                    radius: t[6],
                };
                Reach::from_tiles(flat.chunks_exact(TILE).map(tile).collect(), width)
            })
            .collect()
    }

    /// For each rank, the local rows of this rank's own columns that lists of radii
    /// `radius(i)` at positions `x` pair with its columns or wall particles but its halo
    /// lacks, ascending.
    fn missing_from_halos(
        &self,
        x: &[DVec2],
        radius: impl Fn(usize) -> f64,
        walls: &[(DVec2, f64)],
        h_ref: f64,
    ) -> Vec<Vec<u32>> {
        let me = self.transport.rank();
        let skin = self.skin;
        let wall_radius = |h| list_radius(skin, h_ref, h);
        let width = list_radius(skin, h_ref, h_ref);
        let reaches = self.reaches(x, &radius, (walls, wall_radius), width);
        let mut sent = self.send.clone();
        sent.iter_mut().for_each(|rows| rows.sort_unstable());
        let mut missing = vec![Vec::new(); self.send.len()];
        for i in (0..x.len()).filter(|&i| self.owned[i]) {
            for q in halo_ranks(x[i], radius(i), me, &reaches) {
                if sent[q].binary_search(&(i as u32)).is_err() {
                    missing[q].push(i as u32);
                }
            }
        }
        missing
    }
}

/// The message of the lowest rank that has one (`mine` this rank's, if any), on every
/// rank; none where no rank has. Every rank calls it at once.
pub fn first_error(transport: &dyn Transport, mine: Option<&str>) -> Option<String> {
    let sent = mine.map_or_else(Vec::new, |m| report(0.0, m));
    let reports = transport.exchange(vec![sent; transport.ranks()]);
    reports.iter().find(|r| !r.is_empty()).map(|r| text_of(r))
}

/// A message as sent between ranks: a leading figure (what orders the reports), then
/// its bytes.
fn report(lead: f64, message: &str) -> Vec<f64> {
    std::iter::once(lead)
        .chain(message.bytes().map(f64::from))
        .collect()
}

/// The message of a [`report`].
fn text_of(report: &[f64]) -> String {
    String::from_utf8(report[1..].iter().map(|&b| b as u8).collect()).expect("UTF-8 sent")
}

/// A local column's state as sent, its global row first.
fn row_of(global: u64, c: ColumnRef) -> [f64; ROW] {
    let (x, v, m, rho, h, alpha, a, rate, law, start, marks) = c;
    [
        global as f64,
        x.0.x,
        x.0.y,
        v.0.x,
        v.0.y,
        m.0,
        rho.0,
        h.0,
        alpha.0,
        a.0.x,
        a.0.y,
        rate.0,
        law.scale,
        law.max,
        law.sum_factor,
        start.position.x,
        start.position.y,
        start.velocity.x,
        start.velocity.y,
        f64::from(marks.0),
    ]
}

/// The column a sent row describes.
fn column_of(r: &[f64]) -> FluidBundle {
    let v2 = |k: usize| DVec2::new(r[k], r[k + 1]);
    (
        FluidColumn,
        Position(v2(1)),
        Velocity(v2(3)),
        Mass(r[5]),
        Density(r[6]),
        SmoothingLength(r[7]),
        Alpha(r[8]),
        Acceleration(v2(9)),
        DensityRate(r[11]),
        SmoothingLaw {
            scale: r[12],
            max: r[13],
            sum_factor: r[14],
        },
        StepStart {
            position: v2(15),
            velocity: v2(17),
        },
        Safeguarded(r[19] as u8),
    )
}

/// What a row reads of a column.
type ColumnRef<'a> = (
    &'a Position,
    &'a Velocity,
    &'a Mass,
    &'a Density,
    &'a SmoothingLength,
    &'a Alpha,
    &'a Acceleration,
    &'a DensityRate,
    &'a SmoothingLaw,
    &'a StepStart,
    &'a Safeguarded,
);

/// The state of the local columns as rows, with their global rows, in table order.
fn local_rows(world: &mut World, global: &[u64]) -> Vec<[f64; ROW]> {
    let mut q = world.query_filtered::<ColumnRef<'static>, With<FluidColumn>>();
    (q.iter(world).zip(global))
        .map(|(c, &g)| row_of(g, c))
        .collect()
}

/// What a row writes of a column.
type ColumnMut<'a> = (
    &'a mut Position,
    &'a mut Velocity,
    &'a mut Mass,
    &'a mut Density,
    &'a mut SmoothingLength,
    &'a mut Alpha,
    &'a mut Acceleration,
    &'a mut DensityRate,
    &'a mut SmoothingLaw,
    &'a mut StepStart,
    &'a mut Safeguarded,
);

/// The rows as the local columns, in their order: the columns there were take the first
/// rows' state in table order, and the table is cut or grown at its end (despawning and
/// spawning them all took 22-55 ms at 82k columns, this 2-3 ms). The bed under a column
/// is sampled anew before it is read (E6).
fn respawn(world: &mut World, rows: &[[f64; ROW]]) {
    let mut q = world.query_filtered::<(Entity, ColumnMut<'static>), With<FluidColumn>>();
    let mut beyond = Vec::new();
    let mut held = 0;
    for (k, (e, c)) in q.iter_mut(world).enumerate() {
        held += 1;
        let Some(r) = rows.get(k) else {
            beyond.push(e);
            continue;
        };
        let (_, x, v, m, rho, h, alpha, a, rate, law, start, marks) = column_of(r);
        let (
            mut cx,
            mut cv,
            mut cm,
            mut crho,
            mut ch,
            mut calpha,
            mut ca,
            mut crate_,
            mut claw,
            mut cstart,
            mut cmarks,
        ) = c;
        (*cx, *cv, *cm, *crho, *ch, *calpha) = (x, v, m, rho, h, alpha);
        (*ca, *crate_, *claw, *cstart, *cmarks) = (a, rate, law, start, marks);
    }
    // The table's last first, so that each leaves from its end.
    for e in beyond.into_iter().rev() {
        world.despawn(e);
    }
    let more = &rows[held.min(rows.len())..];
    spawn_fluid_columns(world, more.iter().map(|r| column_of(r)));
}

/// Hands this rank's columns to their owners, sends every rank its halo, and rebuilds
/// the lists over what the rank then holds, `built` the positions and h to build them
/// at (the columns' own but at the start, where the single process's lists were built
/// earlier) and `walls` the wall particles' (every one's place and h). `rows` are this
/// rank's own columns.
fn distribute(
    world: &mut World,
    ranks: &mut Ranks,
    rows: Vec<[f64; ROW]>,
    built: Option<(&[DVec2], &[f64], f64)>,
    walls: &[(DVec2, f64)],
) {
    let (me, count) = (ranks.transport.rank(), ranks.transport.ranks());
    // Each column to the rank whose region holds it, those that stay kept as they are
    // (copying every row through the exchange took 20-30 ms at 82k columns).
    let mut send = vec![Vec::new(); count];
    let mut own = Vec::with_capacity(rows.len());
    for r in rows {
        match ranks.regions.owner(DVec2::new(r[1], r[2])) {
            q if q == me => own.push(r),
            q => send[q].extend_from_slice(&r),
        }
    }
    ranks.traffic.redistributions += 1;
    let to_others = |buffers: &[Vec<f64>]| {
        (buffers.iter().enumerate())
            .filter(|&(q, _)| q != me)
            .map(|(_, b)| b.len())
            .sum::<usize>()
    };
    let mut sent = to_others(&send);
    let came = ranks.transport.exchange(send);
    // The columns that stay are in global order but where columns were split, merged or
    // exchanged at an open boundary since the last redistribution: then they are sorted;
    // else only those that came are, and merged in (sorting every row again cost about
    // 14 ms a redistribution at 81k columns a rank).
    if !own.is_sorted_by_key(|r| r[0] as u64) {
        own.sort_unstable_by_key(|r| r[0] as u64);
    }
    let mut came: Vec<[f64; ROW]> = (came.iter().flat_map(|b| b.chunks_exact(ROW)))
        .map(|r| -> [f64; ROW] { r.try_into().expect("a whole row") })
        .collect();
    came.sort_unstable_by_key(|r| r[0] as u64);
    let own = merged(own, came, |r| r[0] as u64);
    // The halo of the new ownership, for lists at the positions and h they are built at.
    ranks.global = own.iter().map(|r| r[0] as u64).collect();
    ranks.owned = vec![true; own.len()];
    let h_ref = match &built {
        Some((_, _, h_ref)) => *h_ref,
        None => ranks.median_h(|i| own[i][7]),
    };
    // Where a column's lists are built from: its own place and h, or where given, the
    // earlier ones by global row.
    let place = |r: &[f64]| match &built {
        Some((x, h, _)) => (x[r[0] as usize], h[r[0] as usize]),
        None => (DVec2::new(r[1], r[2]), r[7]),
    };
    let (x, h): (Vec<DVec2>, Vec<f64>) = own.iter().map(|r| place(r)).unzip();
    let skin = ranks.skin;
    let radius = |i: usize| list_radius(skin, h_ref, h[i]);
    let wall_radius = |h| list_radius(skin, h_ref, h);
    ranks.walls_mine = (walls.iter())
        .map(|&(w, _)| ranks.regions.owner(w) == me)
        .collect();
    let width = list_radius(skin, h_ref, h_ref);
    let reaches = ranks.reaches(&x, radius, (walls, wall_radius), width);
    let mut halo_of = vec![Vec::new(); count];
    let mut halo = vec![Vec::new(); count];
    for (i, r) in own.iter().enumerate() {
        for q in halo_ranks(x[i], radius(i), me, &reaches) {
            halo_of[q].push(i);
            halo[q].extend_from_slice(r);
        }
    }
    sent += to_others(&halo);
    (ranks.traffic.redistribution_bytes).fetch_add(8 * sent as u64, Ordering::Relaxed);
    let received = ranks.transport.exchange(halo);
    // What the rank holds, in global order: its own and the copies, by global row.
    let own_rows = (0..own.len()).map(|i| (ranks.global[i], usize::MAX, i));
    let mut copies: Vec<(u64, usize, usize)> = Vec::new();
    for (q, values) in received.iter().enumerate() {
        copies.extend((values.chunks_exact(ROW).enumerate()).map(|(k, r)| (r[0] as u64, q, k)));
    }
    copies.sort_unstable_by_key(|&(g, _, _)| g);
    let held = merged(own_rows.collect(), copies, |&(g, _, _)| g);
    let mut local_of_own = vec![0u32; own.len()];
    let mut receive = vec![Vec::new(); count];
    let mut state = Vec::with_capacity(held.len());
    let mut built_x = Vec::with_capacity(held.len());
    let mut built_h = Vec::with_capacity(held.len());
    for (local, &(_, q, k)) in held.iter().enumerate() {
        let (row, at, size): ([f64; ROW], DVec2, f64) = if q == usize::MAX {
            local_of_own[k] = local as u32;
            (own[k], x[k], h[k])
        } else {
            receive[q].push(local as u32);
            let r: [f64; ROW] = received[q][k * ROW..(k + 1) * ROW]
                .try_into()
                .expect("a row");
            let (at, size) = place(&r);
            (r, at, size)
        };
        state.push(row);
        built_x.push(Position(at));
        built_h.push(SmoothingLength(size));
    }
    ranks.send = (halo_of.iter())
        .map(|rows| rows.iter().map(|&i| local_of_own[i]).collect())
        .collect();
    ranks.receive = receive;
    ranks.global = held.iter().map(|&(g, _, _)| g).collect();
    ranks.owned = held.iter().map(|&(_, q, _)| q == usize::MAX).collect();
    respawn(world, &state);
    let (wall_x, wall_h): (Vec<Position>, Vec<SmoothingLength>) = (walls.iter())
        .map(|&(x, h)| (Position(x), SmoothingLength(h)))
        .unzip();
    let mut grid = world.resource_mut::<NeighbourGrid>();
    grid.rebuild_about(h_ref, &built_x, &built_h, &wall_x, &wall_h);
}

/// `a` and `b`, each ascending by `key`, as one ascending sequence.
fn merged<T>(a: Vec<T>, b: Vec<T>, key: impl Fn(&T) -> u64) -> Vec<T> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut a, mut b) = (a.into_iter().peekable(), b.into_iter().peekable());
    while let (Some(x), Some(y)) = (a.peek(), b.peek()) {
        let next = if key(x) <= key(y) { a.next() } else { b.next() };
        out.extend(next);
    }
    out.extend(a.chain(b));
    out
}

/// Where the lists no longer hold (`refresh_neighbour_lists` found so on all ranks
/// together), hands the columns that left this rank's region to their owners, sends
/// every rank its halo anew and rebuilds the lists over what the rank then holds (E15).
pub fn redistribute_columns(world: &mut World) {
    world.resource_scope(|world, mut ranks: Mut<Ranks>| {
        if !ranks.rebuild {
            return;
        }
        ranks.rebuild = false;
        let global = std::mem::take(&mut ranks.global);
        let mut rows = local_rows(world, &global);
        let owned = std::mem::take(&mut ranks.owned);
        let mut keep = owned.iter();
        rows.retain(|_| *keep.next().expect("a flag a column"));
        rebalance(&mut ranks, &rows);
        let walls = wall_places(world);
        distribute(world, &mut ranks, rows, None, &walls);
    });
}

/// Every wall particle's place and h now, in table order.
fn wall_places(world: &mut World) -> Vec<(DVec2, f64)> {
    let mut q = world.query_filtered::<(&Position, &SmoothingLength), (With<WallParticle>, Without<FluidColumn>)>();
    q.iter(world).map(|(x, h)| (x.0, h.0)).collect()
}

/// Cuts the regions anew from the columns' places when the most loaded rank holds more
/// than [`Ranks::rebalance_above`] times the mean (E15); `rows` are this rank's own
/// columns.
fn rebalance(ranks: &mut Ranks, rows: &[[f64; ROW]]) {
    let (me, count) = (ranks.transport.rank(), ranks.transport.ranks());
    let mut counts = vec![0u64; count];
    counts[me] = rows.len() as u64;
    ranks.transport.sum(&mut counts);
    let counts: Vec<usize> = counts.iter().map(|&c| c as usize).collect();
    if imbalance(&counts) <= ranks.rebalance_above {
        return;
    }
    let points: Vec<DVec2> = rows.iter().map(|r| DVec2::new(r[1], r[2])).collect();
    let collective = &*ranks.transport;
    ranks.regions = Decomposition::bisect_among(&points, count, ranks.dimension, collective);
    ranks.traffic.rebalances += 1;
}

/// Gives each halo copy its owner's rho, h and alpha after the density solve.
pub fn share_density(
    ranks: Res<Ranks>,
    mut fluid: Query<(&mut Density, &mut SmoothingLength, &mut Alpha), With<FluidColumn>>,
) {
    let Some((mut rho, mut h, mut alpha)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let received = ranks.send_to_halos(|i| [rho[i].0, h[i].0, alpha[i].0]);
    let (rho, h, alpha) = (
        rho.bypass_change_detection(),
        h.bypass_change_detection(),
        alpha.bypass_change_detection(),
    );
    ranks.take_from_owners(received, |i, [r, hi, a]| {
        (rho[i].0, h[i].0, alpha[i].0) = (r, hi, a);
    });
}

/// Gives every wall particle the state its owner extrapolated (E8): each rank holds all
/// of them, but only the owner of one holds all the columns beside it.
pub fn share_walls(ranks: Res<Ranks>, mut walls: WallStateQuery) {
    let mut rows: Vec<_> = walls.iter_mut().collect();
    let mine: Vec<f64> = (rows.iter().enumerate())
        .filter(|&(k, _)| ranks.walls_mine[k])
        .flat_map(|(k, (_, _, v, m, rho, alpha))| [k as f64, v.0.x, v.0.y, m.0, rho.0, alpha.0])
        .collect();
    let others = 8 * mine.len() as u64 * (ranks.transport.ranks() as u64 - 1);
    ranks
        .traffic
        .halo_bytes
        .fetch_add(others, Ordering::Relaxed);
    for r in ranks.gather(mine).concat().chunks_exact(6) {
        let (_, _, v, m, rho, alpha) = &mut rows[r[0] as usize];
        (v.0, m.0, rho.0, alpha.0) = (DVec2::new(r[1], r[2]), r[3], r[4], r[5]);
    }
}

/// Gives each halo copy its owner's acceleration and drho/dt after the forces: the
/// corrector moves a copy with the one, and the warm start carries its depth with the
/// other, which friction then reads (E7).
pub fn share_accelerations(
    ranks: Res<Ranks>,
    mut fluid: Query<(&mut Acceleration, &mut DensityRate), With<FluidColumn>>,
) {
    let Some((mut a, mut rate)) = one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let received = ranks.send_to_halos(|i| [a[i].0.x, a[i].0.y, rate[i].0]);
    let (a, rate) = (a.bypass_change_detection(), rate.bypass_change_detection());
    ranks.take_from_owners(received, |i, [ax, ay, r]| {
        (a[i].0, rate[i].0) = (DVec2::new(ax, ay), r);
    });
}

/// Splits a freshly built simulation among the ranks of `transport`: regions from all
/// the columns (each rank has all of them at the start), each rank keeping its own and
/// its halo, with the lists the single process built at the start.
pub fn split_among_ranks(
    sim: &mut Simulation,
    transport: Arc<dyn Transport>,
) -> Result<(), String> {
    let world = &mut sim.world;
    let columns = world
        .query_filtered::<(), With<FluidColumn>>()
        .iter(world)
        .count();
    let global: Vec<u64> = (0..columns as u64).collect();
    let rows = local_rows(world, &global);
    let points: Vec<DVec2> = rows.iter().map(|r| DVec2::new(r[1], r[2])).collect();
    let grid = world.resource::<NeighbourGrid>();
    let from = grid
        .built_from()
        .ok_or("the lists were not built at the start")?;
    let built_x: Vec<DVec2> = (from.fluid_x.iter().zip(&from.fluid_y))
        .map(|(&x, &y)| DVec2::new(x, y))
        .collect();
    let mut ranks = Ranks {
        regions: Decomposition::bisect(&points, transport.ranks(), sim.scene.dimension),
        transport,
        global,
        owned: vec![true; columns],
        send: Vec::new(),
        receive: Vec::new(),
        columns: columns as u64,
        skin: grid.skin(),
        dimension: sim.scene.dimension,
        walls_mine: Vec::new(),
        rebuild: false,
        traffic: Traffic::default(),
        fault: None,
        rebalance_above: REBALANCE_ABOVE,
    };
    let h_ref = grid.h_ref();
    // The walls where the single process's lists were built (a resumed run's moving
    // walls have moved on since).
    let walls: Vec<(DVec2, f64)> = (0..from.wall_x.len())
        .map(|k| (DVec2::new(from.wall_x[k], from.wall_y[k]), from.wall_h[k]))
        .collect();
    let me = ranks.transport.rank();
    let mine: Vec<usize> = (0..columns)
        .filter(|&i| ranks.regions.owner(points[i]) == me)
        .collect();
    let built = (&built_x[..], &from.fluid_h[..], h_ref);
    // Every rank holds every column: each keeps its own (the exchange sends each to
    // itself) and the halo.
    distribute(
        world,
        &mut ranks,
        mine.iter().map(|&i| rows[i]).collect(),
        Some(built),
        &walls,
    );
    // Every rank settled the whole scene alike; rank 0 alone keeps the count of it, every
    // rank the sums, to which all add every rank's contact in global order.
    if me != 0 {
        let sums = *world.resource::<Safeguards>();
        world.insert_resource(Safeguards {
            contact_momentum_removed: sums.contact_momentum_removed,
            contact_energy_removed: sums.contact_energy_removed,
            ..Default::default()
        });
        world.resource_mut::<StepStats>().newton_iterations_total = 0;
        if world.contains_resource::<crate::refinement::Refinements>() {
            world.insert_resource(crate::refinement::Refinements::default());
        }
    }
    world.insert_resource(ranks);
    // The columns spawned anew have no bed under them yet.
    sim.sample_bed_now()?;
    sim.add_systems(
        EvaluateForces,
        redistribute_columns
            .in_set(ForceStage::NeighbourGrid)
            .after(crate::neighbours::refresh_neighbour_lists),
    );
    sim.add_systems(
        EvaluateForces,
        (widen_halo_for_density, share_density)
            .chain()
            .in_set(ForceStage::Density)
            .after(crate::density::solve_density),
    );
    sim.add_systems(EvaluateForces, share_accelerations.in_set(ForceStage::Halo));
    if sim.spawned.wall_particles > 0 {
        // Before a moving wall's particles mirror the shared state about its motion, and
        // before the buffers' take their imposed state.
        sim.add_systems(
            EvaluateForces,
            share_walls
                .in_set(ForceStage::WallExtrapolation)
                .after(crate::walls::extrapolate_wall_particles)
                .before(crate::wall_motion::mirror_about_wall_motion)
                .before(crate::open_boundaries::impose_buffer_state),
        );
    }
    Ok(())
}

/// What one rank's part of a run gives.
#[derive(Debug)]
pub struct RankRun {
    /// On rank 0, the final frame of every column in global order; empty elsewhere.
    pub frame: ParticleFrame,
    /// Steps taken.
    pub steps: u64,
    /// Columns this rank owns at the end.
    pub own_columns: usize,
    /// Halo copies it holds at the end.
    pub halo_copies: usize,
    /// Wall time of the steps (s), the set-up and the split left out.
    pub step_seconds: f64,
    /// How often each safeguard acted and on how many columns, over all ranks
    /// ([`Safeguards::counts`]).
    pub safeguards: [(&'static str, SafeguardCount); 7],
    /// The density solve's Newton iterations, over all ranks.
    pub newton_iterations: u64,
    /// The momentum and energy the wall contact removed, over all ranks.
    pub contact_removed: (f64, f64),
    /// What it sent.
    pub traffic: Traffic,
}

/// Steps `scene` to its end on the ranks of `transport`; all ranks stop together where
/// one goes unstable, each with the message one process gives.
pub fn run_on_ranks(scene: Scene, transport: Arc<dyn Transport>) -> Result<RankRun, String> {
    run_on_ranks_rebalanced(scene, transport, REBALANCE_ABOVE)
}

/// [`run_on_ranks`], the regions cut anew past a load of `rebalance_above` times the
/// mean ([`Ranks::rebalance_above`]).
pub fn run_on_ranks_rebalanced(
    scene: Scene,
    transport: Arc<dyn Transport>,
    rebalance_above: f64,
) -> Result<RankRun, String> {
    let mut whole = (transport.rank() == 0).then(|| Simulation::new(scene.clone()));
    let mut sim = Simulation::new(scene);
    split_among_ranks(&mut sim, transport)?;
    (sim.world.resource_mut::<Ranks>()).rebalance_above(rebalance_above);
    let started = std::time::Instant::now();
    while !sim.finished() {
        sim.due_outputs();
        let result = sim.step();
        let ranks = sim.world.resource::<Ranks>();
        if ranks.any(result.is_err()) {
            return Err(ranks.first_fault(result.as_ref().err().map(String::as_str)));
        }
    }
    let step_seconds = started.elapsed().as_secs_f64();
    gather_whole(&mut sim, whole.as_mut(), false);
    let frame = whole
        .as_mut()
        .map_or_else(ParticleFrame::default, Simulation::frame);
    let steps = sim.clock().step;
    let (sums, stats) = whole::totals_over_ranks(&sim.world);
    let contact_removed = (sums.contact_momentum_removed, sums.contact_energy_removed);
    let ranks = sim.world.remove_resource::<Ranks>().expect("the ranks");
    Ok(RankRun {
        frame,
        steps,
        own_columns: ranks.own_columns(),
        halo_copies: ranks.halo_copies(),
        step_seconds,
        safeguards: sums.counts(),
        newton_iterations: stats.newton_iterations_total,
        contact_removed,
        traffic: ranks.traffic,
    })
}
