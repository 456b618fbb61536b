//! How finely the parallel loops split their work.

/// The fewest particles a parallel loop hands to one task. Handing a task to the other
/// thread costs microseconds, about what a step of a small 1-D scene spends on a few
/// hundred particles: split finer, the 400-column Thacker basin ran 2x slower on
/// 2 threads than on 1; at 1,024 the 2,000-column lake at rest lost its gain from a
/// second thread. Results do not depend on it: no parallel loop sums floats across
/// particles.
pub const MIN_PARALLEL_LEN: usize = 256;
