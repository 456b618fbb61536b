//! Ranks as threads of one process: the distributed run without MPI, for tests and for
//! trying a decomposition on one machine.

use std::sync::{Arc, Barrier, Mutex};

use swesph_engine::decomposition::Collective;

use super::Transport;

/// What the threads share: a barrier and one mailbox a rank pair.
struct Shared {
    barrier: Barrier,
    counts: Mutex<Option<Vec<u64>>>,
    values: Mutex<Option<Vec<f64>>>,
    /// mail[from][to].
    mail: Mutex<Vec<Vec<Vec<f64>>>>,
}

/// One rank of a set of ranks that are threads of this process.
pub struct Threads {
    rank: usize,
    shared: Arc<Shared>,
}

impl Threads {
    /// The `ranks` ranks of one set, to hand one to each thread.
    pub fn set(ranks: usize) -> Vec<Threads> {
        let shared = Arc::new(Shared {
            barrier: Barrier::new(ranks),
            counts: Mutex::new(None),
            values: Mutex::new(None),
            mail: Mutex::new(vec![vec![Vec::new(); ranks]; ranks]),
        });
        (0..ranks)
            .map(|rank| Threads {
                rank,
                shared: Arc::clone(&shared),
            })
            .collect()
    }

    /// Combines `values` over the ranks with `op`, through `shared`.
    fn combine<T: Copy>(
        &self,
        values: &mut [T],
        shared: &Mutex<Option<Vec<T>>>,
        op: fn(T, T) -> T,
    ) {
        match &mut *shared.lock().expect("no rank panicked") {
            Some(acc) => acc
                .iter_mut()
                .zip(&*values)
                .for_each(|(a, &v)| *a = op(*a, v)),
            none => *none = Some(values.to_vec()),
        }
        self.shared.barrier.wait();
        values.copy_from_slice(
            shared
                .lock()
                .expect("no rank panicked")
                .as_ref()
                .expect("combined"),
        );
        if self.shared.barrier.wait().is_leader() {
            *shared.lock().expect("no rank panicked") = None;
        }
        self.shared.barrier.wait();
    }
}

impl Collective for Threads {
    fn sum(&self, values: &mut [u64]) {
        self.combine(values, &self.shared.counts, |a, b| a + b);
    }
    fn min(&self, values: &mut [f64]) {
        self.combine(values, &self.shared.values, f64::min);
    }
    fn max(&self, values: &mut [f64]) {
        self.combine(values, &self.shared.values, f64::max);
    }
}

impl Transport for Threads {
    fn rank(&self) -> usize {
        self.rank
    }

    fn ranks(&self) -> usize {
        self.shared.mail.lock().expect("no rank panicked").len()
    }

    fn exchange(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        self.shared.mail.lock().expect("no rank panicked")[self.rank] = send;
        self.shared.barrier.wait();
        let received = {
            let mut mail = self.shared.mail.lock().expect("no rank panicked");
            (0..mail.len())
                .map(|from| std::mem::take(&mut mail[from][self.rank]))
                .collect()
        };
        self.shared.barrier.wait();
        received
    }
}
