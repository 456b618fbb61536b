//! Neighbour lists in fixed chunks, built in parallel in an order that does not depend on
//! the thread count, and merged where only one side of a pair found it.

use crate::parallel::MIN_PARALLEL_LEN;
use rayon::prelude::*;

use glam::DVec2;

use super::PointGrid;
use super::cells::Level;

/// Particles per chunk of a neighbour list: the unit of parallel work.
const CHUNK: usize = 256;

/// Neighbour lists of a set of particles, stored in fixed chunks so that they are built
/// in parallel, in an order that does not depend on the thread count, and without
/// allocating once warm.
#[derive(Default, Debug)]
pub struct NeighbourLists {
    chunks: Vec<ListChunk>,
    len: usize,
    /// For [`NeighbourLists::rebuild_within`]: the points i whose query found point j
    /// where j's own query does not find i are entries
    /// found_by[found_by_start[j]..found_by_start[j + 1]].
    found_by_start: Vec<u32>,
    found_by: Vec<u32>,
}

#[derive(Default, Debug)]
struct ListChunk {
    offsets: Vec<u32>,
    items: Vec<u32>,
    /// Pairs (j, i) the chunk's points i found where j's own query does not find i.
    one_sided: Vec<(u32, u32)>,
    /// The merged lists, swapped with `items`.
    merged: Vec<u32>,
}

/// Lists longer than this are sorted by `sort_unstable`: insertion sort is quadratic,
/// and where a thin film spreads h to its cap a list holds every particle (1,200 of
/// them in a random scene, whose 300 steps took minutes, nearly all in this sort).
const INSERTION_SORT_MAX: usize = 128;

/// Insertion sort: a list comes out of the grid in runs sorted by index (each cell's
/// points), so an entry moves a few places (a list build 3 % faster than with
/// `sort_unstable`); a long list by `sort_unstable`.
fn sort_nearly_sorted(items: &mut [u32]) {
    if items.len() > INSERTION_SORT_MAX {
        items.sort_unstable();
        return;
    }
    for k in 1..items.len() {
        let item = items[k];
        let mut at = k;
        while at > 0 && items[at - 1] > item {
            items[at] = items[at - 1];
            at -= 1;
        }
        items[at] = item;
    }
}

/// Appends the merge of sorted `a` and sorted `b`, which share no entry, to `out`. `b` is
/// short (a list's few one-sided finders), so each of its entries finds its place in `a`
/// by bisection and the runs of `a` between are copied whole.
fn merge_sorted(a: &[u32], b: &[u32], out: &mut Vec<u32>) {
    let mut from = 0;
    for &item in b {
        let at = from + a[from..].partition_point(|&x| x < item);
        out.extend_from_slice(&a[from..at]);
        out.push(item);
        from = at;
    }
    out.extend_from_slice(&a[from..]);
}

impl NeighbourLists {
    /// Rebuilds the lists of particles 0..n; `fill(i, list)` pushes the neighbours of i,
    /// which are then sorted by index.
    pub fn rebuild(&mut self, n: usize, fill: impl Fn(usize, &mut Vec<u32>) + Sync) {
        self.fill_chunks(n, |i, list, _| fill(i, list));
    }

    /// The lists of particles 0..n as `fill(i, list, one_sided)` pushes them, sorted;
    /// `one_sided` collects each chunk's pairs for [`NeighbourLists::rebuild_within`].
    fn fill_chunks(
        &mut self,
        n: usize,
        fill: impl Fn(usize, &mut Vec<u32>, &mut Vec<(u32, u32)>) + Sync,
    ) {
        self.len = n;
        self.chunks
            .resize_with(n.div_ceil(CHUNK), ListChunk::default);
        self.chunks
            .par_iter_mut()
            .with_min_len(MIN_PARALLEL_LEN.div_ceil(CHUNK))
            .enumerate()
            .for_each(|(c, chunk)| {
                chunk.offsets.clear();
                chunk.items.clear();
                chunk.one_sided.clear();
                chunk.offsets.push(0);
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let start = chunk.items.len();
                    fill(i, &mut chunk.items, &mut chunk.one_sided);
                    sort_nearly_sorted(&mut chunk.items[start..]);
                    chunk.offsets.push(chunk.items.len() as u32);
                }
            });
    }

    /// Rebuilds the lists of the points of `grid` among themselves, each without itself.
    /// The pair relation is symmetric, so a point i looks only for the points within its
    /// own radius R_i, and only in the levels up to its own (their radii are below R_i): a
    /// pair at R_i <= r < R_j, or across levels, is found by j alone and added to i's list
    /// after. A query then covers its own radius, not the largest of each level it
    /// visits, and a point of the bulk visits one level, not each one a front spreads
    /// over (radial dam break on 2-10 levels: 92 -> 66 candidates a particle; 59 on one).
    pub fn rebuild_within(
        &mut self,
        grid: &PointGrid,
        points: impl Fn(usize) -> DVec2 + Sync,
        radii: &[f64],
    ) {
        let n = radii.len();
        self.fill_chunks(n, |i, list, one_sided| {
            let own = grid.level_of[i] as usize;
            let (radius, radius_sq) = (radii[i], radii[i] * radii[i]);
            let reach = |_: &Level| radius;
            grid.for_each_candidate(points(i), own + 1, reach, |j, l, r_sq, r_sq_j| {
                if r_sq < radius_sq && j as usize != i {
                    list.push(j);
                    // j's own query reaches i's level only if it is not below it, and finds i
                    // there only at r < R_j.
                    if l < own || r_sq >= r_sq_j {
                        one_sided.push((j, i as u32));
                    }
                }
            });
        });
        // Each point's one-sided finders, by a counting sort over the chunks in order: a
        // point's finders then come in index order.
        self.found_by_start.clear();
        self.found_by_start.resize(n + 2, 0);
        for &(j, _) in self.chunks.iter().flat_map(|c| &c.one_sided) {
            self.found_by_start[j as usize + 2] += 1;
        }
        for k in 2..self.found_by_start.len() {
            self.found_by_start[k] += self.found_by_start[k - 1];
        }
        let found = self.found_by_start[n + 1] as usize;
        self.found_by.resize(found, 0);
        for &(j, i) in self.chunks.iter().flat_map(|c| &c.one_sided) {
            let slot = &mut self.found_by_start[j as usize + 1];
            self.found_by[*slot as usize] = i;
            *slot += 1;
        }
        self.found_by_start.truncate(n + 1);
        let (start, found_by) = (&self.found_by_start, &self.found_by);
        self.chunks
            .par_iter_mut()
            .with_min_len(MIN_PARALLEL_LEN.div_ceil(CHUNK))
            .enumerate()
            .filter(|(c, _)| start[c * CHUNK] < start[((c + 1) * CHUNK).min(n)])
            .for_each(|(c, chunk)| {
                chunk.merged.clear();
                let last = chunk.offsets.len() - 1;
                for k in 0..last {
                    let i = c * CHUNK + k;
                    let own = chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize;
                    // List k's start moves to where its merge begins; list k + 1's is read
                    // before it is moved.
                    chunk.offsets[k] = chunk.merged.len() as u32;
                    let finders = &found_by[start[i] as usize..start[i + 1] as usize];
                    merge_sorted(&chunk.items[own], finders, &mut chunk.merged);
                }
                chunk.offsets[last] = chunk.merged.len() as u32;
                std::mem::swap(&mut chunk.items, &mut chunk.merged);
            });
    }

    /// The neighbours of particle i.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        let chunk = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        &chunk.items[chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize]
    }

    /// Particles with a list.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True where no particle has a list.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Total number of entries.
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.items.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_and_long_lists_come_out_sorted() {
        for n in [0, 1, 7, INSERTION_SORT_MAX, INSERTION_SORT_MAX + 1, 5000] {
            // Runs sorted within, in descending order of runs: the worst case of the
            // insertion sort.
            let mut items: Vec<u32> = (0..n as u32).map(|k| (k % 16) * 1000 + k / 16).collect();
            items.reverse();
            let mut expected = items.clone();
            expected.sort();
            sort_nearly_sorted(&mut items);
            assert_eq!(items, expected, "{n} entries");
        }
    }
}
