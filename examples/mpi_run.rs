//! A scene run on several ranks over MPI (method E15): each rank steps the columns of its
//! region with its halo, and rank 0 then runs the scene as one process and checks that
//! the final states are the same bytes. It prints what each rank owned, held and sent;
//! a final state that differs fails the run.
//!
//!     cargo build --release --features mpi --example mpi_run
//!     mpirun -np 3 target/release/examples/mpi_run scenes/radial_dam_break.ron 0.02
//!
//! (arguments: the scene, its particle spacing in m and, if given, the time to run to in
//! s and the load past which the regions are cut anew, `inf` for never; 1.1 by default).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use swesph::distributed::{REBALANCE_ABOVE, Timed, run_on_ranks_rebalanced};
use swesph::run::apply_overrides;
use swesph::simulation::Simulation;
use swesph_engine::scene::load_scene;

fn main() {
    if let Err(e) = run() {
        eprintln!("mpi_run: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let (_universe, transport) = swesph::distributed::mpi::join()?;
    let (rank, ranks) = (transport.rank(), transport.ranks());
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (path, dx, until, above) = match args.as_slice() {
        [path, dx] => (path, dx, None, None),
        [path, dx, until] => (path, dx, Some(until), None),
        [path, dx, until, above] => (path, dx, Some(until), Some(above)),
        _ => return Err("usage: mpi_run SCENE DX [UNTIL [REBALANCE_ABOVE]]".into()),
    };
    let number = |s: &str| s.parse::<f64>().map_err(|e| format!("{s:?}: {e}"));
    let (dx, until) = (number(dx)?, until.map(|t| number(t)).transpose()?);
    let above = above.map_or(Ok(REBALANCE_ABOVE), |a| number(a))?;
    let (scene, _) = load_scene(Path::new(path)).map_err(|e| e.to_string())?;
    let scene = apply_overrides(scene, Some(dx), until).map_err(|e| e.to_string())?;
    let started = Instant::now();
    let timed = Arc::new(Timed::new(transport.clone()));
    let run = run_on_ranks_rebalanced(scene.clone(), timed.clone(), above)?;
    let seconds = started.elapsed().as_secs_f64();
    let traffic = &run.traffic;
    let figures = vec![
        run.own_columns as f64,
        run.halo_copies as f64,
        traffic.redistributions as f64,
        traffic.rebalances as f64,
        traffic.widenings as f64,
        traffic.halo_bytes.load(Ordering::Relaxed) as f64 / run.steps as f64,
        traffic.redistribution_bytes.load(Ordering::Relaxed) as f64 / run.steps as f64,
        timed.seconds(),
        run.step_seconds,
    ];
    let mut send = vec![Vec::new(); ranks];
    send[0] = figures;
    let all = transport.exchange(send);
    if rank != 0 {
        return Ok(());
    }
    let particle_steps = (run.frame.x.len() as u64 * run.steps) as f64;
    println!(
        "{path} at dx {dx} m on {ranks} ranks: {} columns, {} steps in {:.2} s ({:.3e} particle-steps/s), {seconds:.2} s with the set-up and the split",
        run.frame.x.len(),
        run.steps,
        run.step_seconds,
        particle_steps / run.step_seconds
    );
    for (p, f) in all.iter().enumerate() {
        println!(
            "  rank {p}: owns {} columns, holds {} halo copies; {} redistributions, {} rebalances, {} widenings; sent {:.0} bytes a step keeping the halo, {:.0} handing on and sending halos; {:.3} s of its {:.3} s of steps in exchanges and reductions ({:.1} %, the split's included)",
            f[0],
            f[1],
            f[2],
            f[3],
            f[4],
            f[5],
            f[6],
            f[7],
            f[8],
            100.0 * f[7] / f[8]
        );
    }
    let mut one = Simulation::new(scene);
    while !one.finished() {
        one.due_outputs();
        one.step()?;
    }
    if !one.frame().same_bytes(&run.frame) {
        return Err(format!(
            "the final state on {ranks} ranks differs from one process's"
        ));
    }
    println!("  the same bytes as one process");
    Ok(())
}
