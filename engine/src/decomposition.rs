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
    /// allow: each cut divides a set of points and ranks in the ratio of the ranks on
    /// either side (3 ranks: 1 to 2), across the longer side of the points' extent (along
    /// x in 1-D). The cut lies at a point's coordinate, so points on one coordinate stay
    /// together and the counts can differ from the ratio by their number. The result
    /// depends on the points alone, not on their order or the thread count.
    pub fn bisect(points: &[DVec2], ranks: usize, dimension: usize) -> Self {
        assert!(ranks > 0, "a decomposition needs at least one rank");
        let mut decomposition = Self {
            regions: vec![Region::ALL; ranks],
            nodes: Vec::new(),
        };
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        decomposition.split(points, &mut order, Region::ALL, 0, ranks, dimension);
        decomposition
    }

    /// Adds the node of ranks `first..first + ranks` over the points `order` (indices into
    /// `points`) in `region`, returning its index.
    fn split(
        &mut self,
        points: &[DVec2],
        order: &mut [u32],
        region: Region,
        first: usize,
        ranks: usize,
        dimension: usize,
    ) -> usize {
        let node = self.nodes.len();
        self.nodes.push(Node::Rank(first));
        if ranks == 1 {
            self.regions[first] = region;
            return node;
        }
        let axis = if dimension == 1 {
            0
        } else {
            longer_axis(points, order)
        };
        let ranks_below = ranks / 2;
        let wanted = order.len() * ranks_below / ranks;
        let coordinate = |i: u32| points[i as usize][axis];
        // The cut at the coordinate of the point that has `wanted` below it; ties broken
        // by index so the choice does not depend on the order given.
        let at = if wanted < order.len() {
            let (_, &mut nth, _) = order.select_nth_unstable_by(wanted, |&a, &b| {
                coordinate(a).total_cmp(&coordinate(b)).then(a.cmp(&b))
            });
            coordinate(nth)
        } else {
            order
                .iter()
                .map(|&i| coordinate(i))
                .fold(f64::NEG_INFINITY, f64::max)
                .next_up()
        };
        let below_count = partition(order, |i| coordinate(i) < at);
        let (below_points, above_points) = order.split_at_mut(below_count);
        let (mut below_region, mut above_region) = (region, region);
        below_region.max[axis] = at;
        above_region.min[axis] = at;
        let below = self.split(
            points,
            below_points,
            below_region,
            first,
            ranks_below,
            dimension,
        );
        let above = self.split(
            points,
            above_points,
            above_region,
            first + ranks_below,
            ranks - ranks_below,
            dimension,
        );
        self.nodes[node] = Node::Cut {
            axis,
            at,
            below,
            above,
        };
        node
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

/// Moves the entries for which `below` holds to the front, keeping the order within each
/// side; returns how many there are.
fn partition(order: &mut [u32], below: impl Fn(u32) -> bool) -> usize {
    let (low, high): (Vec<u32>, Vec<u32>) = order.iter().partition(|&&i| below(i));
    order[..low.len()].copy_from_slice(&low);
    order[low.len()..].copy_from_slice(&high);
    low.len()
}

/// The axis along which the points spread further (x where they tie or there are none).
fn longer_axis(points: &[DVec2], order: &[u32]) -> usize {
    let (lo, hi) = order.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(points[i as usize]), hi.max(points[i as usize])),
    );
    let extent = hi - lo;
    usize::from(extent.y > extent.x)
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
