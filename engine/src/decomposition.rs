//! Domain decomposition for a run on several ranks (method E15): recursive coordinate
//! bisection by particle count, the rank that owns a point, and the ranks whose halo a
//! point belongs to.
//!
//! Regions tile the plane: the outer ones reach to infinity, so a point anywhere has one
//! owner. A rank's halo holds every particle another rank owns that may pair with one of
//! its own before the lists are next rebuilt. A pair (i, j) is in the lists when
//! r_ij < max(R_i, R_j), R the list radii (`grid`). The rank's own particles are binned
//! into square tiles ([`Reach`]), each keeping its particles' bounding box B_t and largest
//! radius R_t, and particle j is in the halo when some tile has dist(x_j, B_t) <
//! max(R_j, R_t). For i in tile t, dist(x_j, B_t) <= r_ij, so every list partner of the
//! rank's particles is its own or in its halo. One largest radius for the whole rank
//! would do too, but a front's columns, whose h is ten times the bulk's, would then widen
//! the halo along every cut (the radial dam break at 2,000 columns on 4 ranks: halo
//! copies 202 % of the columns with one radius a rank, 42 % with tiles).

use glam::DVec2;

/// An axis-aligned box, closed below and open above; its sides may be infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// The lower corner (m).
    pub min: DVec2,
    /// The upper corner (m).
    pub max: DVec2,
}

impl Region {
    /// The whole plane.
    pub const ALL: Region = Region {
        min: DVec2::splat(f64::NEG_INFINITY),
        max: DVec2::splat(f64::INFINITY),
    };

    /// Whether `x` is inside: min <= x < max on both axes.
    pub fn contains(&self, x: DVec2) -> bool {
        x.cmpge(self.min).all() && x.cmplt(self.max).all()
    }

    /// The distance from `x` to the region (m): zero inside.
    pub fn distance(&self, x: DVec2) -> f64 {
        (self.min - x).max(x - self.max).max(DVec2::ZERO).length()
    }
}

/// One node of the bisection: a cut on one axis, or the region of one rank.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Node {
    /// Points with coordinate `axis` below `at` go to node `below`, the rest to `above`.
    Cut {
        axis: usize,
        at: f64,
        below: usize,
        above: usize,
    },
    /// The region of this rank.
    Rank(usize),
}

/// The regions of the ranks, from a recursive coordinate bisection of the particles.
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition {
    /// The region of each rank.
    pub regions: Vec<Region>,
    nodes: Vec<Node>,
}

impl Decomposition {
    /// Splits `points` among `ranks` regions of as nearly equal counts as the points
    /// allow ([`Decomposition::bisect_among`] on one process).
    pub fn bisect(points: &[DVec2], ranks: usize, dimension: usize) -> Self {
        Self::bisect_among(points, ranks, dimension, &OneProcess)
    }

    /// Splits the points among `ranks` regions where each rank holds some of them
    /// (`points`, this rank's), with sums and extremes over the ranks taken by
    /// `collective`: every rank gets the regions [`Decomposition::bisect`] gives for all
    /// the points. Each cut divides a set of points and ranks in the ratio of the ranks
    /// on either side (3 ranks: 1 to 2), across the longer side of the points' extent
    /// (along x in 1-D), at the coordinate of the point with the wanted count below it,
    /// found by bisecting the coordinates' bit patterns (at most 64 sums of counts). The
    /// points on one coordinate stay together, so the counts can differ from the ratio by
    /// their number. The result depends on the points alone, not on their order, their
    /// spread among the ranks or the thread count. The cuts of one level of the tree are
    /// found together, so a bisection among P ranks takes about 64 log2(P) sums.
    pub fn bisect_among(
        points: &[DVec2],
        ranks: usize,
        dimension: usize,
        collective: &(impl Collective + ?Sized),
    ) -> Self {
        assert!(ranks > 0, "a decomposition needs at least one rank");
        let mut d = Self {
            regions: vec![Region::ALL; ranks],
            nodes: vec![Node::Rank(0)],
        };
        // The nodes still to cut: (node, region, first rank, ranks), and each point's
        // entry among them (usize::MAX once its node is one rank's).
        let mut open = if ranks > 1 {
            vec![(0, Region::ALL, 0, ranks)]
        } else {
            Vec::new()
        };
        let mut entry = vec![0; points.len()];
        while !open.is_empty() {
            let n = open.len();
            // Counts and extents of the points of each open node.
            let mut counts = vec![0u64; n];
            let mut lo = vec![f64::INFINITY; 2 * n];
            let mut hi = vec![f64::NEG_INFINITY; 2 * n];
            for (x, &k) in points.iter().zip(&entry) {
                if k != usize::MAX {
                    counts[k] += 1;
                    for a in 0..2 {
                        lo[2 * k + a] = lo[2 * k + a].min(x[a]);
                        hi[2 * k + a] = hi[2 * k + a].max(x[a]);
                    }
                }
            }
            collective.sum(&mut counts);
            collective.min(&mut lo);
            collective.max(&mut hi);
            let axes: Vec<usize> = (0..n)
                .map(|k| {
                    usize::from(
                        dimension > 1 && hi[2 * k + 1] - lo[2 * k + 1] > hi[2 * k] - lo[2 * k],
                    )
                })
                .collect();
            // The wanted count below each cut, and the cut at the coordinate with that
            // many below it: the least key v with more than `wanted` points at or below.
            let wanted: Vec<u64> = (open.iter().zip(&counts))
                .map(|(&(_, _, _, r), &c)| c * (r / 2) as u64 / r as u64)
                .collect();
            let mut low: Vec<u64> = (0..n).map(|k| key(lo[2 * k + axes[k]])).collect();
            let mut high: Vec<u64> = (0..n).map(|k| key(hi[2 * k + axes[k]])).collect();
            while (0..n).any(|k| counts[k] > 0 && low[k] < high[k]) {
                let mid: Vec<u64> = (0..n).map(|k| low[k] + (high[k] - low[k]) / 2).collect();
                let mut at_or_below = vec![0u64; n];
                for (x, &k) in points.iter().zip(&entry) {
                    if k != usize::MAX && key(x[axes[k]]) <= mid[k] {
                        at_or_below[k] += 1;
                    }
                }
                collective.sum(&mut at_or_below);
                for k in 0..n {
                    if at_or_below[k] > wanted[k] {
                        high[k] = mid[k];
                    } else {
                        low[k] = (mid[k] + 1).min(high[k]);
                    }
                }
            }
            // An empty node is cut below everything.
            let cuts: Vec<f64> = (0..n)
                .map(|k| {
                    if counts[k] > 0 {
                        from_key(low[k])
                    } else {
                        f64::NEG_INFINITY.next_up()
                    }
                })
                .collect();
            let mut next = Vec::new();
            let mut child = vec![[usize::MAX; 2]; n];
            for (k, &(node, region, first, r)) in open.iter().enumerate() {
                let (axis, at, r_below) = (axes[k], cuts[k], r / 2);
                let (mut below, mut above) = (region, region);
                below.max[axis] = at;
                above.min[axis] = at;
                let mut sides = [0; 2];
                for (side, (region, first, r)) in [
                    (below, first, r_below),
                    (above, first + r_below, r - r_below),
                ]
                .into_iter()
                .enumerate()
                {
                    sides[side] = d.nodes.len();
                    d.nodes.push(Node::Rank(first));
                    if r == 1 {
                        d.regions[first] = region;
                    } else {
                        child[k][side] = next.len();
                        next.push((sides[side], region, first, r));
                    }
                }
                d.nodes[node] = Node::Cut {
                    axis,
                    at,
                    below: sides[0],
                    above: sides[1],
                };
            }
            for (x, k) in points.iter().zip(&mut entry) {
                if *k != usize::MAX {
                    *k = child[*k][usize::from(x[axes[*k]] >= cuts[*k])];
                }
            }
            open = next;
        }
        d
    }

    /// The number of ranks.
    pub fn ranks(&self) -> usize {
        self.regions.len()
    }

    /// The rank whose region holds `x`.
    pub fn owner(&self, x: DVec2) -> usize {
        let mut node = 0;
        loop {
            match self.nodes[node] {
                Node::Rank(rank) => return rank,
                Node::Cut {
                    axis,
                    at,
                    below,
                    above,
                } => node = if x[axis] < at { below } else { above },
            }
        }
    }
}

/// The ranks other than `owner` whose halo holds a particle at `x` of list radius
/// `radius`, given where each rank's own particles reach.
pub fn halo_ranks(
    x: DVec2,
    radius: f64,
    owner: usize,
    reach: &[Reach],
) -> impl Iterator<Item = usize> + '_ {
    (reach.iter().enumerate())
        .filter(move |&(p, r)| p != owner && r.pairs_with(x, radius))
        .map(|(p, _)| p)
}

/// One tile of a rank's particles: their bounding box and largest list radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tile {
    /// The tile's cell, (floor(x / w), floor(y / w)) for tile width w.
    pub cell: (i64, i64),
    /// The bounding box of the tile's particles.
    pub bounds: Region,
    /// Their largest list radius (m).
    pub radius: f64,
}

/// Where one rank's own particles reach: the tiles they occupy, in cell order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reach {
    /// The tile width (m).
    pub width: f64,
    /// The occupied tiles, sorted by cell.
    pub tiles: Vec<Tile>,
    /// The bounding box of all the particles.
    pub bounds: Option<Region>,
    /// The largest list radius of all (m).
    pub radius: f64,
}

impl Reach {
    /// Bins particles at `points` with list radii `radii` into tiles of width `width`
    /// (the median list radius puts some ten columns in a tile of a 2-D lattice).
    pub fn of(points: impl IntoIterator<Item = (DVec2, f64)>, width: f64) -> Self {
        let tiles: Vec<Tile> = points
            .into_iter()
            .map(|(x, radius)| Tile {
                cell: cell_of(x, width),
                bounds: Region { min: x, max: x },
                radius,
            })
            .collect();
        Self::from_tiles(tiles, width)
    }

    /// The reach of these tiles of width `width`, as another rank sent them; tiles of
    /// one cell are merged.
    pub fn from_tiles(mut tiles: Vec<Tile>, width: f64) -> Self {
        tiles.sort_unstable_by_key(|t| t.cell);
        tiles.dedup_by(|t, kept| {
            let same = t.cell == kept.cell;
            if same {
                kept.bounds.min = kept.bounds.min.min(t.bounds.min);
                kept.bounds.max = kept.bounds.max.max(t.bounds.max);
                kept.radius = kept.radius.max(t.radius);
            }
            same
        });
        let bounds = tiles.iter().map(|t| t.bounds).reduce(|a, b| Region {
            min: a.min.min(b.min),
            max: a.max.max(b.max),
        });
        let radius = tiles.iter().map(|t| t.radius).fold(0.0, f64::max);
        Self {
            width,
            tiles,
            bounds,
            radius,
        }
    }

    /// Whether a particle at `x` of list radius `radius` may pair with one of these:
    /// some tile has dist(x, B_t) < max(radius, R_t). The tiles searched are those whose
    /// cells lie within max(radius, the largest R_t) of x, or all where they are fewer.
    pub fn pairs_with(&self, x: DVec2, radius: f64) -> bool {
        let Some(bounds) = self.bounds else {
            return false;
        };
        let reach = radius.max(self.radius);
        if bounds.distance(x) >= reach {
            return false;
        }
        let near = |t: &Tile| t.bounds.distance(x) < radius.max(t.radius);
        let (lo, hi) = (
            cell_of(x - DVec2::splat(reach), self.width),
            cell_of(x + DVec2::splat(reach), self.width),
        );
        let cells = (hi.0 - lo.0 + 1).saturating_mul(hi.1 - lo.1 + 1);
        if cells as usize >= self.tiles.len() {
            return self.tiles.iter().any(near);
        }
        (lo.0..=hi.0).any(|cx| {
            let first = self.tiles.partition_point(|t| t.cell < (cx, lo.1));
            self.tiles[first..]
                .iter()
                .take_while(|t| t.cell <= (cx, hi.1))
                .any(near)
        })
    }
}

/// The tile cell of `x` for tiles of width `width`, saturating far out.
fn cell_of(x: DVec2, width: f64) -> (i64, i64) {
    let c = (x / width).floor();
    (c.x as i64, c.y as i64)
}

/// What a computation over several ranks needs of them: each value summed, or its least
/// or largest taken, over all ranks, in place. On one process each is itself.
pub trait Collective {
    /// Sums each value over the ranks.
    fn sum(&self, values: &mut [u64]);
    /// The least of each value over the ranks.
    fn min(&self, values: &mut [f64]);
    /// The largest of each value over the ranks.
    fn max(&self, values: &mut [f64]);

    /// Whether any rank says so.
    fn any(&self, yes: bool) -> bool {
        let mut count = [u64::from(yes)];
        self.sum(&mut count);
        count[0] > 0
    }
}

/// One process: nothing to combine.
pub struct OneProcess;

impl Collective for OneProcess {
    fn sum(&self, _: &mut [u64]) {}
    fn min(&self, _: &mut [f64]) {}
    fn max(&self, _: &mut [f64]) {}
}

/// A key whose unsigned order is `f64::total_cmp`'s.
fn key(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The f64 of a [`key`].
fn from_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// Where each rank's own particles reach, for particles at `points` of list radii
/// `radii` owned by `owners`, in tiles of width `width`.
pub fn reaches(
    points: &[DVec2],
    radii: &[f64],
    owners: &[usize],
    ranks: usize,
    width: f64,
) -> Vec<Reach> {
    (0..ranks)
        .map(|p| {
            let own = (points.iter().zip(radii).zip(owners)).filter(|&(_, &o)| o == p);
            Reach::of(own.map(|((&x, &r), _)| (x, r)), width)
        })
        .collect()
}

/// The largest count of a rank over the mean count: 1 when balanced.
pub fn imbalance(counts: &[usize]) -> f64 {
    let total: usize = counts.iter().sum();
    let most = counts.iter().copied().max().unwrap_or(0);
    if total == 0 {
        1.0
    } else {
        most as f64 * counts.len() as f64 / total as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic scatter of points, clustered towards one corner, with radii over
    /// two decades.
    fn cloud(n: usize) -> (Vec<DVec2>, Vec<f64>) {
        let mut s = 99u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let points = (0..n)
            .map(|_| DVec2::new(3.0 * next().powi(2), next()))
            .collect();
        let radii = (0..n).map(|_| 0.005 * 100f64.powf(next())).collect();
        (points, radii)
    }

    #[test]
    fn bisection_shares_the_points_in_the_ratio_of_the_ranks() {
        let (points, _) = cloud(1001);
        for ranks in 1..=7 {
            let d = Decomposition::bisect(&points, ranks, 2);
            let mut counts = vec![0usize; ranks];
            for &x in &points {
                let p = d.owner(x);
                assert!(
                    d.regions[p].contains(x),
                    "{ranks} ranks: {x} outside rank {p}"
                );
                assert_eq!(
                    d.regions.iter().filter(|r| r.contains(x)).count(),
                    1,
                    "{ranks} ranks: {x} in more than one region"
                );
                counts[p] += 1;
            }
            // Each cut rounds down once, so a rank is at most one point per level of
            // the bisection from its share.
            let levels = (ranks as f64).log2().ceil() as usize;
            for (p, &c) in counts.iter().enumerate() {
                let share = points.len() / ranks;
                assert!(
                    c.abs_diff(share) <= levels + 1,
                    "{ranks} ranks: rank {p} has {c}, share {share}"
                );
            }
            println!("{ranks} ranks: imbalance {:.4}", imbalance(&counts));
            assert!(imbalance(&counts) < 1.01);
        }
    }

    #[test]
    fn bisection_does_not_depend_on_the_order_of_the_points() {
        let (points, _) = cloud(500);
        let mut reversed = points.clone();
        reversed.reverse();
        for ranks in [2, 3, 4] {
            let (a, b) = (
                Decomposition::bisect(&points, ranks, 2),
                Decomposition::bisect(&reversed, ranks, 2),
            );
            assert_eq!(a.regions, b.regions);
        }
    }

    /// Ranks as threads of one process, combining through shared accumulators.
    struct Threads {
        barrier: std::sync::Barrier,
        counts: std::sync::Mutex<Option<Vec<u64>>>,
        values: std::sync::Mutex<Option<Vec<f64>>>,
    }

    impl Threads {
        fn combine<T: Copy>(
            &self,
            values: &mut [T],
            shared: &std::sync::Mutex<Option<Vec<T>>>,
            op: fn(T, T) -> T,
        ) {
            match &mut *shared.lock().unwrap() {
                Some(acc) => acc
                    .iter_mut()
                    .zip(&*values)
                    .for_each(|(a, &v)| *a = op(*a, v)),
                none => *none = Some(values.to_vec()),
            }
            self.barrier.wait();
            values.copy_from_slice(shared.lock().unwrap().as_ref().unwrap());
            if self.barrier.wait().is_leader() {
                *shared.lock().unwrap() = None;
            }
            self.barrier.wait();
        }
    }

    impl Collective for Threads {
        fn sum(&self, values: &mut [u64]) {
            self.combine(values, &self.counts, |a, b| a + b);
        }
        fn min(&self, values: &mut [f64]) {
            self.combine(values, &self.values, f64::min);
        }
        fn max(&self, values: &mut [f64]) {
            self.combine(values, &self.values, f64::max);
        }
    }

    #[test]
    fn ranks_holding_parts_of_the_points_find_the_regions_of_all_of_them() {
        let (points, _) = cloud(1001);
        for ranks in 1..=7 {
            let whole = Decomposition::bisect(&points, ranks, 2);
            let threads = Threads {
                barrier: std::sync::Barrier::new(ranks),
                counts: Default::default(),
                values: Default::default(),
            };
            let found: Vec<Decomposition> = std::thread::scope(|scope| {
                let (threads, points) = (&threads, &points);
                let handles: Vec<_> = (0..ranks)
                    .map(|r| {
                        scope.spawn(move || {
                            // Every ranks-th point: each rank's spread over the whole cloud.
                            let mine: Vec<DVec2> =
                                points.iter().skip(r).step_by(ranks).copied().collect();
                            Decomposition::bisect_among(&mine, ranks, 2, threads)
                        })
                    })
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap()).collect()
            });
            for (r, d) in found.iter().enumerate() {
                assert_eq!(d.regions, whole.regions, "{ranks} ranks: rank {r}");
                assert!(points.iter().all(|&x| d.owner(x) == whole.owner(x)));
            }
        }
    }

    #[test]
    fn one_dimensional_runs_are_cut_along_x_only() {
        let points: Vec<DVec2> = (0..100).map(|i| DVec2::new(i as f64, 0.0)).collect();
        let d = Decomposition::bisect(&points, 4, 1);
        let cuts: Vec<f64> = d.regions.iter().skip(1).map(|r| r.min.x).collect();
        assert_eq!(cuts, [25.0, 50.0, 75.0]);
        assert!(d.regions.iter().all(|r| r.min.y == f64::NEG_INFINITY));
    }

    #[test]
    fn every_list_partner_of_a_ranks_particles_is_its_own_or_in_its_halo() {
        let (points, radii) = cloud(1500);
        for ranks in 2..=5 {
            let d = Decomposition::bisect(&points, ranks, 2);
            let owners: Vec<usize> = points.iter().map(|&x| d.owner(x)).collect();
            let reach = reaches(&points, &radii, &owners, ranks, 0.05);
            let mut local = vec![vec![false; points.len()]; ranks];
            for (j, &x) in points.iter().enumerate() {
                local[owners[j]][j] = true;
                for p in halo_ranks(x, radii[j], owners[j], &reach) {
                    local[p][j] = true;
                }
            }
            let mut halo = 0;
            for (i, &xi) in points.iter().enumerate() {
                let p = owners[i];
                for (j, &xj) in points.iter().enumerate() {
                    if (xi - xj).length() < radii[i].max(radii[j]) {
                        assert!(local[p][j], "{ranks} ranks: {j} missing on rank {p}");
                    }
                }
            }
            for (p, l) in local.iter().enumerate() {
                halo += l
                    .iter()
                    .enumerate()
                    .filter(|&(j, &h)| h && owners[j] != p)
                    .count();
            }
            println!(
                "{ranks} ranks: {halo} halo copies of {} points",
                points.len()
            );
            // With radii up to 0.5 m in a 3 x 1 m cloud a halo is wide (425 copies at 2
            // ranks, 1,740 at 5), but ranks far apart share nothing.
            assert!(halo < (ranks - 1) * points.len() / 2);
        }
    }
}
