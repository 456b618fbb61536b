//! The lists rebuilt mid-solve on several ranks (E15): a rebuild the density solve forces
//! at larger h, after the columns have moved since the halo was sent, may pair a rank's
//! columns with others' beyond it. The owners then send the copies each rank lacks, every
//! rank holds them in global order among its own, and the lists are rebuilt there as one
//! process rebuilds them, so the halo is sent for the lists' radii and no more.

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::sync::atomic::Ordering;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength};
use swesph_engine::grid::{NeighbourGrid, list_radius};

use super::{ROW, Ranks, local_rows, respawn, wall_places};
use crate::density::{DensitySolve, solve_density};

/// A copy sent anew: its row, then what its owner's solve keeps
/// ([`DensitySolve::copy_of`]).
const WIDENED: usize = ROW + 4;

/// Where the density solve stopped for a rebuild of the lists: widens the halo where
/// they need copies beyond it, rebuilds them over what the rank then holds and resumes
/// the solve, as often as the solve stops.
pub fn widen_halo_for_density(world: &mut World) {
    while world.resource::<DensitySolve>().rebuild_on_ranks {
        world.resource_scope(|world, mut ranks: Mut<Ranks>| {
            world.resource_scope(|world, mut solve: Mut<DensitySolve>| {
                rebuild_lists(world, &mut ranks, &mut solve);
            });
        });
        world
            .run_system_cached(solve_density)
            .expect("the density solve's resources are there");
    }
}

/// Rebuilds the lists for the solve's reach, the halo widened first where any rank's
/// lists need copies it lacks.
fn rebuild_lists(world: &mut World, ranks: &mut Ranks, solve: &mut DensitySolve) {
    let rows = local_rows(world, &ranks.global);
    let x: Vec<DVec2> = rows.iter().map(|r| DVec2::new(r[1], r[2])).collect();
    let reach = solve.reach();
    let h_ref = ranks.median_h(|i| reach[i].0);
    let skin = ranks.skin;
    let walls = wall_places(world);
    let radius = |i: usize| list_radius(skin, h_ref, reach[i].0);
    let missing = ranks.missing_from_halos(&x, radius, &walls, h_ref);
    if ranks.any(missing.iter().any(|rows| !rows.is_empty())) {
        widen_halo(world, ranks, solve, rows, &missing);
    } else {
        solve.resume_with((0..rows.len()).map(Ok));
    }
    let mut fluid = world.query_filtered::<&Position, With<FluidColumn>>();
    let x: Vec<Position> = fluid.iter(world).copied().collect();
    let (wall_x, wall_h): (Vec<Position>, Vec<SmoothingLength>) = (walls.iter())
        .map(|&(x, h)| (Position(x), SmoothingLength(h)))
        .unzip();
    let mut grid = world.resource_mut::<NeighbourGrid>();
    grid.rebuild_about(h_ref, &x, solve.reach(), &wall_x, &wall_h);
}

/// Sends every rank the copies it lacks (`missing`, by rank: this rank's local `rows`
/// each lacks) and places them among its columns by global row.
fn widen_halo(
    world: &mut World,
    ranks: &mut Ranks,
    solve: &mut DensitySolve,
    rows: Vec<[f64; ROW]>,
    missing: &[Vec<u32>],
) {
    let send: Vec<Vec<f64>> = (missing.iter())
        .map(|sent| {
            (sent.iter())
                .flat_map(|&i| {
                    rows[i as usize]
                        .into_iter()
                        .chain(solve.copy_of(i as usize))
                })
                .collect()
        })
        .collect();
    let bytes = send.iter().map(|b| 8 * b.len() as u64).sum();
    ranks.traffic.halo_bytes.fetch_add(bytes, Ordering::Relaxed);
    ranks.traffic.widenings += 1;
    let received = ranks.transport.exchange(send);
    let copy = |q: usize, k: usize| &received[q][k * WIDENED..(k + 1) * WIDENED];
    // What the rank holds, in global order: its earlier columns (from usize::MAX) and
    // the copies sent anew, by global row.
    let mut held: Vec<(u64, usize, usize)> = (0..rows.len())
        .map(|i| (ranks.global[i], usize::MAX, i))
        .collect();
    for (q, values) in received.iter().enumerate() {
        let rows = values.chunks_exact(WIDENED).enumerate();
        held.extend(rows.map(|(k, r)| (r[0] as u64, q, k)));
    }
    held.sort_unstable_by_key(|&(g, _, _)| g);
    let mut local_of = vec![0u32; rows.len()];
    let mut state = Vec::with_capacity(held.len());
    let mut receive_anew = vec![Vec::new(); ranks.receive.len()];
    for (local, &(_, q, k)) in held.iter().enumerate() {
        if q == usize::MAX {
            local_of[k] = local as u32;
            state.push(rows[k]);
        } else {
            receive_anew[q].push(local as u32);
            state.push(copy(q, k)[..ROW].try_into().expect("a row"));
        }
    }
    // The halo exchanges go on in the order they had, the copies sent anew after.
    let renumbered = |rows: &[u32]| {
        rows.iter()
            .map(|&i| local_of[i as usize])
            .collect::<Vec<_>>()
    };
    for ((receive, send), (anew, sent)) in
        (ranks.receive.iter_mut().zip(&mut ranks.send)).zip(receive_anew.into_iter().zip(missing))
    {
        *receive = renumbered(receive);
        receive.extend(anew);
        *send = renumbered(send);
        send.extend(renumbered(sent));
    }
    ranks.global = held.iter().map(|&(g, _, _)| g).collect();
    ranks.owned = (held.iter())
        .map(|&(_, q, k)| q == usize::MAX && ranks.owned[k])
        .collect();
    solve.resume_with(held.iter().map(|&(_, q, k)| match q {
        usize::MAX => Ok(k),
        _ => Err(copy(q, k)[ROW..].try_into().expect("what the solve keeps")),
    }));
    respawn(world, &state);
}
