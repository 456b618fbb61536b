//! The halo exchange of a run on several ranks (method E15), over MPI: what each rank
//! does at a rebuild of the neighbour lists. Every rank first steps a small scene to a
//! time alone, so that each knows one process's state and lists to check against. Then
//! each keeps the columns and wall particles it owns, takes the median h of every rank's
//! sample, sends every rank where its particles reach (their tiles), sends each rank the
//! particles in that rank's halo, builds its lists over what it holds and checks every
//! list of its own particles against one process's. Rank 0 prints what each rank owns,
//! holds and sent; any list that differs fails the run on every rank.
//!
//!     cargo build --release --features mpi --example halo_exchange
//!     mpirun -np 3 target/release/examples/halo_exchange scenes/radial_dam_break.ron 0.02 0.1
//!
//! (arguments: the scene, its particle spacing in m, the time in s).

use std::path::Path;

use bevy_ecs::query::{ArchetypeFilter, QueryFilter, With, Without};
use glam::DVec2;
use mpi::Count;
use mpi::datatype::{Partition, PartitionMut};
use mpi::traits::*;
use swesph::run::apply_overrides;
use swesph::simulation::Simulation;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength, WallParticle};
use swesph_engine::decomposition::{Decomposition, Reach, Region, Tile, halo_ranks};
use swesph_engine::grid::{NeighbourGrid, NeighbourLists, list_radius, median, median_stride};
use swesph_engine::scene::load_scene;
use swesph_engine::tables::one_table;

/// A particle as sent: kind (0 a column, 1 a wall particle), global row, x, y, h.
const ROW: usize = 5;
/// A tile as sent: its cell, its bounds' corners, its radius.
const TILE: usize = 7;

/// Positions and smoothing lengths of one archetype, in row order.
type Places = (Vec<Position>, Vec<SmoothingLength>);

fn main() {
    if let Err(e) = run() {
        eprintln!("halo_exchange: {e}");
        std::process::exit(1);
    }
}

fn places<F: QueryFilter + ArchetypeFilter>(sim: &mut Simulation) -> Places {
    let mut q = sim
        .world
        .query_filtered::<(&Position, &SmoothingLength), F>();
    one_table(q.contiguous_iter(&sim.world).expect("dense query"))
        .map(|(x, h)| (x.to_vec(), h.to_vec()))
        .unwrap_or_default()
}

/// The exclusive prefix sums of `counts`: where each rank's part starts.
fn starts(counts: &[Count]) -> Vec<Count> {
    let mut at = 0;
    counts
        .iter()
        .map(|&c| {
            at += c;
            at - c
        })
        .collect()
}

/// Every rank's `mine`, in rank order, with each rank's count.
fn gather_all(world: &impl Communicator, mine: &[f64]) -> (Vec<f64>, Vec<Count>) {
    let mut counts = vec![0 as Count; world.size() as usize];
    world.all_gather_into(&(mine.len() as Count), &mut counts[..]);
    let mut all = vec![0.0; counts.iter().sum::<Count>() as usize];
    let at = starts(&counts);
    world.all_gather_varcount_into(
        mine,
        &mut PartitionMut::new(&mut all[..], &counts[..], &at[..]),
    );
    (all, counts)
}

/// Sends `send[p]` to rank p and returns what every rank sent this one, in rank order.
fn exchange(world: &impl Communicator, send: &[Vec<f64>]) -> Vec<f64> {
    let counts: Vec<Count> = send.iter().map(|s| s.len() as Count).collect();
    let mut incoming = vec![0 as Count; send.len()];
    world.all_to_all_into(&counts[..], &mut incoming[..]);
    let flat = send.concat();
    let mut received = vec![0.0; incoming.iter().sum::<Count>() as usize];
    let (out_at, in_at) = (starts(&counts), starts(&incoming));
    world.all_to_all_varcount_into(
        &Partition::new(&flat[..], &counts[..], &out_at[..]),
        &mut PartitionMut::new(&mut received[..], &incoming[..], &in_at[..]),
    );
    received
}

/// The tiles of a reach, flat.
fn tiles_sent(reach: &Reach) -> Vec<f64> {
    let tile = |t: &Tile| {
        let (b, c) = (t.bounds, t.cell);
        [
            c.0 as f64, c.1 as f64, b.min.x, b.min.y, b.max.x, b.max.y, t.radius,
        ]
    };
    reach.tiles.iter().flat_map(tile).collect()
}

/// A reach from its tiles as sent.
fn reach_received(flat: &[f64], width: f64) -> Reach {
    let tile = |t: &[f64]| Tile {
        cell: (t[0] as i64, t[1] as i64),
        bounds: Region {
            min: DVec2::new(t[2], t[3]),
            max: DVec2::new(t[4], t[5]),
        },
        radius: t[6],
    };
    Reach::from_tiles(flat.chunks_exact(TILE).map(tile).collect(), width)
}

/// A list with its entries turned into global rows.
fn rows_of(list: &[u32], rows: &[usize]) -> Vec<usize> {
    list.iter().map(|&j| rows[j as usize]).collect()
}

/// The lists of this rank's own particles that differ from one process's.
fn differing(
    grid: &NeighbourGrid,
    whole: &NeighbourGrid,
    held: &[Vec<usize>; 2],
    own: &[Vec<bool>; 2],
) -> usize {
    let same =
        |mine: &NeighbourLists, local: usize, to: &[usize], one: &NeighbourLists, row: usize| {
            rows_of(mine.of(local), to)
                == one.of(row).iter().map(|&j| j as usize).collect::<Vec<_>>()
        };
    let mut bad = 0;
    for (local, &row) in held[0].iter().enumerate() {
        if own[0][row] {
            bad += usize::from(!same(
                &grid.fluid_fluid,
                local,
                &held[0],
                &whole.fluid_fluid,
                row,
            ));
            bad += usize::from(!same(
                &grid.fluid_wall,
                local,
                &held[1],
                &whole.fluid_wall,
                row,
            ));
        }
    }
    for (local, &row) in held[1].iter().enumerate() {
        if own[1][row] {
            bad += usize::from(!same(
                &grid.wall_fluid,
                local,
                &held[0],
                &whole.wall_fluid,
                row,
            ));
        }
    }
    bad
}

fn run() -> Result<(), String> {
    let universe = mpi::initialize().ok_or("MPI was initialised already")?;
    let world = universe.world();
    let (rank, ranks) = (world.rank() as usize, world.size() as usize);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, dx, until] = args.as_slice() else {
        return Err("usage: halo_exchange SCENE DX UNTIL".into());
    };
    let number = |s: &str| s.parse::<f64>().map_err(|e| format!("{s:?}: {e}"));
    let (scene, _) = load_scene(Path::new(path)).map_err(|e| e.to_string())?;
    let scene = apply_overrides(scene, Some(number(dx)?), Some(number(until)?))
        .map_err(|e| e.to_string())?;
    let dimension = scene.dimension;
    let mut sim = Simulation::new(scene);
    while !sim.finished() {
        sim.due_outputs();
        sim.step()?;
    }
    let kinds: [Places; 2] = [
        places::<With<FluidColumn>>(&mut sim),
        places::<(With<WallParticle>, Without<FluidColumn>)>(&mut sim),
    ];
    let skin = sim.world.resource::<NeighbourGrid>().skin();
    let mut whole = NeighbourGrid::new(skin);
    whole.rebuild(&kinds[0].0, &kinds[0].1, &kinds[1].0, &kinds[1].1);

    // Regions from the columns; this rank keeps what lies in its own.
    let columns: Vec<DVec2> = kinds[0].0.iter().map(|p| p.0).collect();
    let regions = Decomposition::bisect(&columns, ranks, dimension);
    let own: [Vec<bool>; 2] = [0, 1].map(|k| {
        kinds[k]
            .0
            .iter()
            .map(|x| regions.owner(x.0) == rank)
            .collect()
    });
    let own_ref = &own;
    let own_rows = move |k: usize| (0..own_ref[k].len()).filter(move |&i| own_ref[k][i]);

    // The median h of the rows 0, s, 2 s, ... of every rank (E15).
    let reference = usize::from(kinds[0].1.is_empty());
    let stride = median_stride(kinds[reference].1.len());
    let sample: Vec<f64> = own_rows(reference)
        .filter(|i| i % stride == 0)
        .map(|i| kinds[reference].1[i].0)
        .collect();
    let h_ref = median(&mut gather_all(&world, &sample).0);

    // Where each rank's particles reach, in tiles as wide as the median radius.
    let kinds_ref = &kinds;
    let radius = move |k: usize, i: usize| list_radius(skin, h_ref, kinds_ref[k].1[i].0);
    let width = list_radius(skin, h_ref, h_ref);
    let mine = (0..2).flat_map(|k| own_rows(k).map(move |i| (kinds_ref[k].0[i].0, radius(k, i))));
    let (tiles, counts) = gather_all(&world, &tiles_sent(&Reach::of(mine, width)));
    let at = starts(&counts);
    let reaches: Vec<Reach> = (0..ranks)
        .map(|p| {
            let part = &tiles[at[p] as usize..(at[p] + counts[p]) as usize];
            reach_received(part, width)
        })
        .collect();

    // Each rank's halo from this one, then what this rank holds, in global order.
    let mut send = vec![Vec::new(); ranks];
    for (k, (x, h)) in kinds.iter().enumerate() {
        for i in own_rows(k) {
            let (x, h) = (x[i].0, h[i].0);
            for p in halo_ranks(x, radius(k, i), rank, &reaches) {
                send[p].extend([k as f64, i as f64, x.x, x.y, h]);
            }
        }
    }
    let sent_bytes = 8 * send.iter().map(Vec::len).sum::<usize>();
    let received = exchange(&world, &send);
    let mut held: [Vec<(usize, Position, SmoothingLength)>; 2] = [0, 1].map(|k| {
        own_rows(k)
            .map(|i| (i, kinds[k].0[i], kinds[k].1[i]))
            .collect()
    });
    for r in received.chunks_exact(ROW) {
        let x = Position(DVec2::new(r[2], r[3]));
        held[r[0] as usize].push((r[1] as usize, x, SmoothingLength(r[4])));
    }
    held.iter_mut()
        .for_each(|h| h.sort_unstable_by_key(|p| p.0));
    let column = |k: usize| {
        let rows: Vec<usize> = held[k].iter().map(|p| p.0).collect();
        let x: Vec<Position> = held[k].iter().map(|p| p.1).collect();
        let h: Vec<SmoothingLength> = held[k].iter().map(|p| p.2).collect();
        (rows, x, h)
    };
    let [(fluid_rows, fx, fh), (wall_rows, wx, wh)] = [column(0), column(1)];
    let mut grid = NeighbourGrid::new(skin);
    grid.rebuild_about(h_ref, &fx, &fh, &wx, &wh);
    let bad = differing(&grid, &whole, &[fluid_rows, wall_rows], &own);

    // What each rank owns, holds and sent, at rank 0.
    let owned = own[0].iter().filter(|&&o| o).count();
    let figures = [owned, fx.len() - owned, wx.len(), sent_bytes, bad].map(|v| v as f64);
    let (all, _) = gather_all(&world, &figures);
    let mut total_bad = 0u64;
    let operation = mpi::collective::SystemOperation::sum();
    world.all_reduce_into(&(bad as u64), &mut total_bad, operation);
    if rank == 0 {
        println!(
            "{path} at dx {dx} m, t = {until} s on {ranks} ranks: {} columns, {} wall particles",
            kinds[0].0.len(),
            kinds[1].0.len()
        );
        for (p, f) in all.chunks_exact(figures.len()).enumerate() {
            println!(
                "  rank {p}: owns {} columns, holds {} halo columns and {} wall particles, sent {} bytes; {} lists differ",
                f[0], f[1], f[2], f[3], f[4]
            );
        }
    }
    if total_bad > 0 {
        return Err(format!("{total_bad} lists differ from one process's"));
    }
    Ok(())
}
