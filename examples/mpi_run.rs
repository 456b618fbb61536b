//! A scene run on several ranks over MPI (method E15): each rank steps the columns of its
//! region with its halo, and rank 0 then runs the scene as one process and checks that
//! the final states are the same bytes. It prints what each rank owned, held and sent;
//! a final state that differs fails the run.
//!
//!     cargo build --release --features mpi --example mpi_run
//!     mpirun -np 3 target/release/examples/mpi_run scenes/radial_dam_break.ron 0.02
//!
//! (arguments: the scene, its particle spacing in m and, if given, the time to run to in
//! s).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use mpi::Count;
use mpi::collective::SystemOperation;
use mpi::datatype::{Equivalence, Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use swesph::distributed::{Transport, run_on_ranks, supported};
use swesph::run::apply_overrides;
use swesph::simulation::Simulation;
use swesph_engine::decomposition::Collective;
use swesph_engine::scene::load_scene;

/// The ranks of an MPI communicator.
struct Mpi(SimpleCommunicator);

// SAFETY: the run calls MPI from one thread only, the one that runs the schedules (they
// run single-threaded; their systems' worker threads never reach the transport), as
// MPI's default thread level asks.
unsafe impl Send for Mpi {}
unsafe impl Sync for Mpi {}

impl Mpi {
    fn reduce<T: Equivalence + Copy>(&self, values: &mut [T], operation: SystemOperation) {
        let mine = values.to_vec();
        self.0.all_reduce_into(&mine[..], values, operation);
    }
}

impl Collective for Mpi {
    fn sum(&self, values: &mut [u64]) {
        self.reduce(values, SystemOperation::sum());
    }
    fn min(&self, values: &mut [f64]) {
        self.reduce(values, SystemOperation::min());
    }
    fn max(&self, values: &mut [f64]) {
        self.reduce(values, SystemOperation::max());
    }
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

impl Transport for Mpi {
    fn rank(&self) -> usize {
        self.0.rank() as usize
    }

    fn ranks(&self) -> usize {
        self.0.size() as usize
    }

    fn exchange(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        let counts: Vec<Count> = send.iter().map(|s| s.len() as Count).collect();
        let mut incoming = vec![0 as Count; send.len()];
        self.0.all_to_all_into(&counts[..], &mut incoming[..]);
        let flat = send.concat();
        let mut received = vec![0.0; incoming.iter().sum::<Count>() as usize];
        let (out_at, in_at) = (starts(&counts), starts(&incoming));
        self.0.all_to_all_varcount_into(
            &Partition::new(&flat[..], &counts[..], &out_at[..]),
            &mut PartitionMut::new(&mut received[..], &incoming[..], &in_at[..]),
        );
        (in_at.iter().zip(&incoming))
            .map(|(&at, &n)| received[at as usize..(at + n) as usize].to_vec())
            .collect()
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("mpi_run: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let universe = mpi::initialize().ok_or("MPI was initialised already")?;
    let world = universe.world();
    let (rank, ranks) = (world.rank(), world.size());
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (path, dx, until) = match args.as_slice() {
        [path, dx] => (path, dx, None),
        [path, dx, until] => (path, dx, Some(until)),
        _ => return Err("usage: mpi_run SCENE DX [UNTIL]".into()),
    };
    let number = |s: &str| s.parse::<f64>().map_err(|e| format!("{s:?}: {e}"));
    let (dx, until) = (number(dx)?, until.map(|t| number(t)).transpose()?);
    let (scene, _) = load_scene(Path::new(path)).map_err(|e| e.to_string())?;
    let scene = apply_overrides(scene, Some(dx), until).map_err(|e| e.to_string())?;
    supported(&scene)?;
    let started = Instant::now();
    let run = run_on_ranks(scene.clone(), Arc::new(Mpi(universe.world())))?;
    let seconds = started.elapsed().as_secs_f64();
    let traffic = &run.traffic;
    let figures = [
        run.own_columns as f64,
        run.halo_copies as f64,
        traffic.redistributions as f64,
        traffic.rebalances as f64,
        traffic.halo_bytes.load(Ordering::Relaxed) as f64 / run.steps as f64,
        traffic.redistribution_bytes.load(Ordering::Relaxed) as f64 / run.steps as f64,
    ];
    let root = world.process_at_rank(0);
    if rank != 0 {
        root.gather_into(&figures[..]);
        return Ok(());
    }
    let mut all = vec![0.0; figures.len() * ranks as usize];
    root.gather_into_root(&figures[..], &mut all[..]);
    let particle_steps = (run.frame.x.len() as u64 * run.steps) as f64;
    println!(
        "{path} at dx {dx} m on {ranks} ranks: {} columns, {} steps in {:.2} s ({:.3e} particle-steps/s), {seconds:.2} s with the set-up and the split",
        run.frame.x.len(),
        run.steps,
        run.step_seconds,
        particle_steps / run.step_seconds
    );
    for (p, f) in all.chunks_exact(figures.len()).enumerate() {
        println!(
            "  rank {p}: owns {} columns, holds {} halo copies; {} redistributions, {} rebalances; sent {:.0} bytes a step keeping the halo, {:.0} handing on and sending halos",
            f[0], f[1], f[2], f[3], f[4], f[5]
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
