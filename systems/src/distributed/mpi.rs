//! The ranks of an MPI job as a [`Transport`] (E15), over the `mpi` crate: a program
//! started by `mpirun -np N` joins them with [`join`].

use std::sync::Arc;

use mpi::Count;
use mpi::collective::SystemOperation;
use mpi::datatype::{Equivalence, Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use swesph_engine::decomposition::Collective;

use super::Transport;

/// MPI for this process, from [`join`] to the drop.
pub use mpi::environment::Universe;

/// The ranks of MPI's world communicator.
pub struct Mpi(SimpleCommunicator);

// SAFETY: a run calls MPI from one thread only, the one that runs the schedules (they
// run single-threaded; their systems' worker threads never reach the transport), as
// MPI's default thread level asks.
unsafe impl Send for Mpi {}
unsafe impl Sync for Mpi {}

/// MPI started for this process, and its world's ranks (one where it was not started by
/// `mpirun`). A panic on any rank then ends every rank of the job (`MPI_Abort`) after
/// its message, so that none is left waiting on it. The universe ends MPI when dropped.
pub fn join() -> Result<(Universe, Arc<dyn Transport>), String> {
    let universe = mpi::initialize().ok_or("MPI was started already")?;
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        report(info);
        SimpleCommunicator::world().abort(101)
    }));
    let world = universe.world();
    Ok((universe, Arc::new(Mpi(world))))
}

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

    /// Point to point, with the ranks that have something to send or to get only.
    fn exchange_known(&self, mut send: Vec<Vec<f64>>, sizes: &[usize]) -> Vec<Vec<f64>> {
        let me = self.rank();
        let mut received: Vec<Vec<f64>> = sizes.iter().map(|&n| vec![0.0; n]).collect();
        received[me] = std::mem::take(&mut send[me]);
        mpi::request::scope(|scope| {
            let mut requests = Vec::new();
            for (q, buffer) in received.iter_mut().enumerate() {
                if q != me && !buffer.is_empty() {
                    let from = self.0.process_at_rank(q as i32);
                    requests.push(from.immediate_receive_into(scope, &mut buffer[..]));
                }
            }
            for (q, buffer) in send.iter().enumerate() {
                if q != me && !buffer.is_empty() {
                    let to = self.0.process_at_rank(q as i32);
                    requests.push(to.immediate_send(scope, &buffer[..]));
                }
            }
            requests.into_iter().for_each(|r| {
                r.wait();
            });
        });
        received
    }
}
