//! A run on several ranks (E15), ranks as threads: the radial dam break on 2, 3 and 4
//! ranks ends in the same bytes as on one process, every column owned by one rank.

mod common;

use std::sync::Arc;

use std::sync::atomic::{AtomicU64, Ordering};
use swesph::distributed::in_process::Threads;

use swesph::distributed::{RankRun, Transport, run_on_ranks, supported};
use swesph_engine::decomposition::imbalance;
use swesph_engine::record::ParticleFrame;

/// Every value of a frame as bits.
fn bits(frame: &ParticleFrame) -> Vec<u64> {
    [
        &frame.x,
        &frame.y,
        &frame.depth,
        &frame.vx,
        &frame.vy,
        &frame.h,
        &frame.mass,
    ]
    .iter()
    .flat_map(|v| v.iter().map(|x| x.to_bits()))
    .collect()
}

#[test]
fn the_radial_dam_break_ends_in_the_same_bytes_on_any_number_of_ranks() {
    let scene = common::with(common::scene("radial_dam_break.ron"), Some(0.02), None);
    let (sim, one) = common::run_to_end(scene.clone());
    let steps = sim.clock().step;
    for ranks in 2..=4 {
        let runs: Vec<RankRun> = std::thread::scope(|scope| {
            let handles: Vec<_> = (Threads::set(ranks).into_iter())
                .map(|rank| {
                    let scene = scene.clone();
                    scope.spawn(move || {
                        let transport: Arc<dyn Transport> = Arc::new(rank);
                        run_on_ranks(scene, transport).unwrap_or_else(|e| panic!("{e}"))
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let frame = &runs[0].frame;
        let per_step = |bytes: &AtomicU64| bytes.load(Ordering::Relaxed) as f64 / steps as f64;
        println!(
            "radial dam break, dx 0.02 m, to 0.3 s ({steps} steps, {} columns) on {ranks} ranks:",
            frame.x.len(),
        );
        for (r, run) in runs.iter().enumerate() {
            println!(
                "  rank {r}: owns {} columns, holds {} halo copies; {} redistributions, {} rebalances; sent {:.0} bytes a step keeping the halo, {:.0} handing on and sending halos",
                run.own_columns,
                run.halo_copies,
                run.traffic.redistributions,
                run.traffic.rebalances,
                per_step(&run.traffic.halo_bytes),
                per_step(&run.traffic.redistribution_bytes),
            );
            assert_eq!(run.steps, steps);
        }
        assert_eq!(frame.x.len(), one.x.len());
        assert!(
            bits(frame) == bits(&one),
            "{ranks} ranks: the final state differs"
        );
        assert!(runs[1..].iter().all(|r| r.frame.x.is_empty()));
        let counts: Vec<usize> = runs.iter().map(|r| r.own_columns).collect();
        assert_eq!(
            counts.iter().sum::<usize>(),
            one.x.len(),
            "every column owned once"
        );
        // The regions are cut anew past 1.1 (3 ranks drifted to 1.30 without).
        assert!(imbalance(&counts) < 1.15, "{ranks} ranks: {counts:?}");
    }
}

#[test]
fn scenes_with_walls_are_refused_in_one_line() {
    let scene = common::scene("dam_break_wet_1d.ron");
    let error = supported(&scene).unwrap_err();
    println!("{error}");
    assert!(error.contains("walls") && !error.contains('\n'));
}
