//! A run split among ranks (E15): each rank builds its neighbour lists over the columns
//! and wall particles it owns and its halo, in global order, and they are the lists one
//! process builds, entry for entry and in the same order, so every sum over them rounds
//! as it does on one process. Checked on scene states with fronts, where h spans a
//! decade, and with walls.

mod common;

use glam::DVec2;
use swesph::simulation::Simulation;
use swesph_engine::components::{FluidColumn, Position, SmoothingLength, WallParticle};
use swesph_engine::decomposition::{Decomposition, halo_ranks, imbalance, reaches};
use swesph_engine::grid::{NeighbourGrid, NeighbourLists, list_radius, median, median_stride};
use swesph_engine::scene::Scene;
use swesph_engine::tables::one_table;

/// Positions and smoothing lengths of one archetype, in row order (the global order).
fn places<F: bevy_ecs::query::QueryFilter + bevy_ecs::query::ArchetypeFilter>(
    sim: &mut Simulation,
) -> (Vec<Position>, Vec<SmoothingLength>) {
    let mut q = sim
        .world
        .query_filtered::<(&Position, &SmoothingLength), F>();
    let tables = q.contiguous_iter(&sim.world).expect("dense query");
    one_table(tables)
        .map(|(x, h)| (x.to_vec(), h.to_vec()))
        .unwrap_or_default()
}

/// The scene's state at `until`.
fn state_at(scene: Scene) -> (Simulation, [Vec<Position>; 2], [Vec<SmoothingLength>; 2]) {
    let mut sim = Simulation::new(scene);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let (fx, fh) = places::<bevy_ecs::query::With<FluidColumn>>(&mut sim);
    let (wx, wh) = places::<(
        bevy_ecs::query::With<WallParticle>,
        bevy_ecs::query::Without<FluidColumn>,
    )>(&mut sim);
    (sim, [fx, wx], [fh, wh])
}

/// One rank's lists, with each entry turned back into the particle's global row.
fn global(lists: &NeighbourLists, local: usize, rows: &[usize]) -> Vec<usize> {
    lists.of(local).iter().map(|&j| rows[j as usize]).collect()
}

/// One process's list of particle `row`: its entries are global rows.
fn whole_list(lists: &NeighbourLists, row: usize) -> Vec<usize> {
    lists.of(row).iter().map(|&j| j as usize).collect()
}

/// Splits the state among 2, 3 and 4 ranks and checks every list of every rank's own
/// particles against one process's. Returns the halo share at 4 ranks.
fn lists_match_on_every_rank(name: &str, scene: Scene) -> f64 {
    let dimension = scene.dimension;
    let (sim, x, h) = state_at(scene);
    let skin = sim.world.resource::<NeighbourGrid>().skin();
    let reference = if h[0].is_empty() { &h[1] } else { &h[0] };
    let mut sample: Vec<f64> = (reference.iter().step_by(median_stride(reference.len())))
        .map(|h| h.0)
        .collect();
    let h_ref = median(&mut sample);
    let mut whole = NeighbourGrid::new(skin);
    whole.rebuild(&x[0], &h[0], &x[1], &h[1]);
    let radii = [whole.fluid_radii().to_vec(), whole.wall_radii().to_vec()];
    for (kind, r) in radii.iter().enumerate() {
        for (r, h) in r.iter().zip(&h[kind]) {
            assert_eq!(
                *r,
                list_radius(skin, h_ref, h.0),
                "{name}: radius of kind {kind}"
            );
        }
    }
    // Tiles as wide as the median list radius.
    let h_ref_radius = list_radius(skin, h_ref, h_ref);
    let mut share = 0.0;
    for ranks in 2..=4 {
        let points: Vec<DVec2> = x[0].iter().chain(&x[1]).map(|p| p.0).collect();
        let all_radii: Vec<f64> = radii[0].iter().chain(&radii[1]).copied().collect();
        let d = Decomposition::bisect(&points[..x[0].len()], ranks, dimension);
        let owners: Vec<usize> = points.iter().map(|&p| d.owner(p)).collect();
        let reach = reaches(&points, &all_radii, &owners, ranks, h_ref_radius);
        // The rows each rank holds, of each kind, in global order.
        let mut held = vec![[Vec::new(), Vec::new()]; ranks];
        let mut halo = 0;
        for (k, &p) in points.iter().enumerate() {
            let (kind, row) = if k < x[0].len() {
                (0, k)
            } else {
                (1, k - x[0].len())
            };
            held[owners[k]][kind].push(row);
            for q in halo_ranks(p, all_radii[k], owners[k], &reach) {
                held[q][kind].push(row);
                halo += usize::from(kind == 0);
            }
        }
        let mut own = vec![0; ranks];
        for (p, [fluid_rows, wall_rows]) in held.iter().enumerate() {
            let pick = |rows: &[usize], kind: usize| {
                (
                    rows.iter().map(|&i| x[kind][i]).collect::<Vec<_>>(),
                    rows.iter().map(|&i| h[kind][i]).collect::<Vec<_>>(),
                )
            };
            let ((fx, fh), (wx, wh)) = (pick(fluid_rows, 0), pick(wall_rows, 1));
            let mut grid = NeighbourGrid::new(skin);
            grid.rebuild_about(h_ref, &fx, &fh, &wx, &wh);
            let offset = x[0].len();
            for (local, &row) in fluid_rows.iter().enumerate() {
                if owners[row] != p {
                    continue;
                }
                own[p] += 1;
                let lists = [(&grid.fluid_fluid, &whole.fluid_fluid, fluid_rows)];
                let walls = [(&grid.fluid_wall, &whole.fluid_wall, wall_rows)];
                for (mine, one, rows) in lists.into_iter().chain(walls) {
                    assert_eq!(
                        global(mine, local, rows),
                        whole_list(one, row),
                        "{name}, {ranks} ranks: fluid column {row} on rank {p}"
                    );
                }
            }
            for (local, &row) in wall_rows.iter().enumerate() {
                if owners[offset + row] == p {
                    assert_eq!(
                        global(&grid.wall_fluid, local, fluid_rows),
                        whole_list(&whole.wall_fluid, row),
                        "{name}, {ranks} ranks: wall particle {row} on rank {p}"
                    );
                }
            }
        }
        share = halo as f64 / x[0].len() as f64;
        println!(
            "{name}, {} columns, {} wall particles, {ranks} ranks: columns per rank {own:?} (imbalance {:.3}), halo copies {:.1} % of the columns",
            x[0].len(),
            x[1].len(),
            imbalance(&own),
            100.0 * share
        );
        assert!(imbalance(&own) < 1.01, "{name}: {own:?}");
    }
    share
}

#[test]
fn each_rank_builds_the_lists_one_process_builds() {
    // The radial dam break at t = 0.1 s: the front has thinned, h up to several times
    // the bulk's.
    let radial = common::with(common::scene("radial_dam_break.ron"), Some(0.02), Some(0.1));
    let share = lists_match_on_every_rank("radial dam break", radial);
    // At 4 ranks, 42 % measured: each rank's two cuts through its ~500 columns 0.02 m
    // apart take bands some 3 spacings wide on the far side, wider at the front. With
    // one largest radius a rank (no tiles) it was 202 %.
    assert!(share < 0.6, "halo share {share}");
    let wet = common::with(common::scene("dam_break_wet_1d.ron"), Some(0.02), Some(1.0));
    lists_match_on_every_rank("wet dam break (walls)", wet);
    let slope = common::with(
        common::scene("solitary_wave_slope_2d.ron"),
        Some(0.2),
        Some(2.0),
    );
    lists_match_on_every_rank("solitary wave on a slope (walls, bed)", slope);
}
