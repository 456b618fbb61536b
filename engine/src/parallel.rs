//! How finely the parallel loops split their work, and how the workers wait between
//! loops.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The fewest particles a parallel loop hands to one task. Handing a task to the other
/// thread costs microseconds, about what a step of a small 1-D scene spends on a few
/// hundred particles: split finer, the 400-column Thacker basin ran 2x slower on
/// 2 threads than on 1; at 1,024 the 2,000-column lake at rest lost its gain from a
/// second thread. Results do not depend on it: no parallel loop sums floats across
/// particles.
pub const MIN_PARALLEL_LEN: usize = 256;

/// Keeps the pool's other workers looking for work while it lives, so that they never
/// fall asleep between the loops of a step.
///
/// An idle rayon worker yields about 30 times, some tens of microseconds, then sleeps,
/// and waking it costs about 40 us more on a virtual machine: longer than a 1-D loop.
/// A step runs 20 or more loops, some a few tens of microseconds apart, so without
/// this the second worker slept about 4 times a step in the 1-D dam break, and the
/// main thread, waiting for the late half, once more. Each other worker runs one
/// polling task (a broadcast, so never two on one thread and none on the thread that
/// made the guard), which executes whatever work appears and otherwise yields its
/// core to the operating system, so an oversubscribed pool still makes progress. The
/// cost is that the workers keep their cores busy while the main thread writes output.
pub struct BusyWorkers {
    stop: Arc<AtomicBool>,
}

impl BusyWorkers {
    /// Starts polling on the other workers of the current pool; outside a pool, or in a
    /// pool of one thread, it does nothing.
    pub fn start() -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        if let Some(me) = rayon::current_thread_index()
            && rayon::current_num_threads() > 1
        {
            let stop = Arc::clone(&stop);
            rayon::spawn_broadcast(move |worker| {
                if worker.index() == me {
                    return;
                }
                while !stop.load(Ordering::Relaxed) {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        std::thread::yield_now();
                    }
                }
            });
        }
        Self { stop }
    }
}

impl Drop for BusyWorkers {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Threads per core beyond which a worker pool is refused: each worker polls while a
/// run lasts ([`BusyWorkers`]), so a pool far beyond the cores spends its time yielding
/// (100,000 threads on 2 cores never finished starting).
pub const MAX_THREADS_PER_CORE: usize = 8;

/// A worker count that this machine can serve: 1 to [`MAX_THREADS_PER_CORE`] per core;
/// the error says what it allows.
pub fn check_threads(n: usize) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let most = MAX_THREADS_PER_CORE * cores;
    if (1..=most).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{n} threads: this machine has {cores} cores; give 1 to {most} ({MAX_THREADS_PER_CORE} per core)"
        ))
    }
}

/// Runs `f` in a worker pool of `threads` threads (default one per core), with the other
/// workers kept polling for work while it runs ([`BusyWorkers`]): every parallel loop of
/// a run executes inside it.
pub fn in_worker_pool<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, rayon::ThreadPoolBuildError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build()?;
    Ok(pool.install(|| {
        let _busy = BusyWorkers::start();
        f()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::sync::mpsc;
    use std::time::Duration;

    /// Runs `f` on its own thread and fails the test if it has not finished in 30 s.
    fn within_30_s<R: Send + 'static>(f: impl FnOnce() -> R + Send + 'static) -> R {
        let (done, result) = mpsc::channel();
        std::thread::spawn(move || done.send(f()));
        result
            .recv_timeout(Duration::from_secs(30))
            .expect("did not finish: a polling task never stopped")
    }

    #[test]
    fn loops_complete_while_polling_and_the_polling_stops_with_the_guard() {
        let (squares, stop) = within_30_s(|| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(3)
                .build()
                .unwrap();
            pool.install(|| {
                let busy = BusyWorkers::start();
                let mut squares = vec![0u64; 4096];
                for _ in 0..200 {
                    squares
                        .par_iter_mut()
                        .with_min_len(64)
                        .enumerate()
                        .for_each(|(i, s)| *s = (i * i) as u64);
                }
                (squares, Arc::clone(&busy.stop))
            })
        });
        assert!(
            squares
                .iter()
                .enumerate()
                .all(|(i, &s)| s == (i * i) as u64)
        );
        // The polling tasks hold the flag until every one of them has returned.
        let waited = std::time::Instant::now();
        while Arc::strong_count(&stop) > 1 {
            assert!(waited.elapsed() < Duration::from_secs(30), "still polling");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn does_nothing_outside_a_pool() {
        assert_eq!(rayon::current_thread_index(), None);
        let busy = BusyWorkers::start();
        assert_eq!(Arc::strong_count(&busy.stop), 1);
    }
}
