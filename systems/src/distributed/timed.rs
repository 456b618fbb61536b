//! A transport that times another: the wall time a rank spends in its exchanges and
//! reductions, waiting for the slowest rank included, for the share of a step the
//! communication takes (docs/scaling.md).

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use swesph_engine::decomposition::Collective;

use super::Transport;

/// `inner`, with the time spent in its calls summed.
pub struct Timed {
    inner: Arc<dyn Transport>,
    nanos: AtomicU64,
}

impl Timed {
    /// Times the calls to `inner`.
    pub fn new(inner: Arc<dyn Transport>) -> Self {
        Self {
            inner,
            nanos: AtomicU64::new(0),
        }
    }

    /// The wall time spent in the calls so far (s).
    pub fn seconds(&self) -> f64 {
        self.nanos.load(Ordering::Relaxed) as f64 * 1e-9
    }

    fn timed<T>(&self, call: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let result = call();
        let nanos = started.elapsed().as_nanos() as u64;
        self.nanos.fetch_add(nanos, Ordering::Relaxed);
        result
    }
}

impl Collective for Timed {
    fn sum(&self, values: &mut [u64]) {
        self.timed(|| self.inner.sum(values));
    }
    fn min(&self, values: &mut [f64]) {
        self.timed(|| self.inner.min(values));
    }
    fn max(&self, values: &mut [f64]) {
        self.timed(|| self.inner.max(values));
    }
}

impl Transport for Timed {
    fn rank(&self) -> usize {
        self.inner.rank()
    }
    fn ranks(&self) -> usize {
        self.inner.ranks()
    }
    fn exchange(&self, send: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        self.timed(|| self.inner.exchange(send))
    }
    fn exchange_known(&self, send: Vec<Vec<f64>>, sizes: &[usize]) -> Vec<Vec<f64>> {
        self.timed(|| self.inner.exchange_known(send, sizes))
    }
}
