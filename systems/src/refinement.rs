//! Adaptive resolution (method.md, E14), three systems:
//! - `split_columns`: a column coarser than its target spacing splits into 2^D daughters
//!   where a lattice of half its spacing would put them, each with a 2^-D share of its
//!   mass and its velocity, so mass and momentum are kept exactly and a region split
//!   whole is the finer lattice, which holds still water still;
//! - `merge_columns`: two neighbouring columns finer than their target merge into one
//!   with their mass and momentum, and one with no such neighbour merges into its
//!   nearest coarser one;
//! - `grade_smoothing_laws`: each column's h covers its coarser neighbours' spacing and
//!   stays within 1.25 of its neighbours' h, so h changes smoothly where spacing does.

use bevy_ecs::prelude::*;
use bevy_ecs::query::ROQueryItem;
use glam::DVec2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use swesph_engine::components::{
    Alpha, Density, DensityRate, FluidBundle, FluidColumn, Mass, Position, SmoothingLaw,
    SmoothingLength, SphState, WallParticle, fluid_column,
};
use swesph_engine::grid::NeighbourGrid;
use swesph_engine::kernel::{SUPPORT, Wendland};
use swesph_engine::parallel::MIN_PARALLEL_LEN;
use swesph_engine::resources::{Physics, WallGeometry};
use swesph_engine::scene::{
    Discretisation, Lattice, Resolution, Scene, Shape, spawn_fluid_columns,
};
use swesph_engine::tables::one_table;

use crate::distributed::Ranks;
use crate::distributed::rows::Renumbering;

/// The target spacing of a column by where it is, and when it splits or merges.
#[derive(Resource, Clone, Debug)]
pub struct TargetSpacing {
    zones: Vec<(Shape, f64)>,
    spacing: f64,
    h_over_dx: f64,
    split_above: f64,
    /// rho_w times `split_min_depth`: no column of lower density splits.
    split_density: f64,
    merge_below: Option<f64>,
    dimension: usize,
    /// The kernel sum S of the scene's lattice (E11).
    lattice_sum: f64,
    /// S of the scene's lattice at h/dx = eta 2^(k / SUM_STEPS), k from -SUM_STEPS to
    /// 3 SUM_STEPS: for [`TargetSpacing::sum_factor`].
    lattice_sums: Vec<f64>,
}

/// Table entries per doubling of h/dx in [`TargetSpacing`]'s lattice sums.
const SUM_STEPS: i32 = 64;

impl TargetSpacing {
    /// The scene's targets: its zones, and its particle spacing elsewhere.
    pub fn of(scene: &Scene, resolution: &Resolution) -> Self {
        let lattice = Lattice::new(scene.dimension, 1.0);
        let kernel = Wendland::new(scene.dimension);
        let lattice_sum = Discretisation::of(scene, &kernel).lattice_sum;
        Self {
            zones: (resolution.zones.iter())
                .map(|z| (z.region.clone(), z.spacing))
                .collect(),
            spacing: scene.numerics.particle_spacing,
            h_over_dx: scene.numerics.h_over_dx,
            split_above: resolution.split_above,
            split_density: Physics::new(scene.dimension, scene.gravity).water_density
                * resolution.split_min_depth,
            merge_below: resolution.merge_below,
            dimension: scene.dimension,
            lattice_sum,
            lattice_sums: (-SUM_STEPS..=3 * SUM_STEPS)
                .map(|k| {
                    let h_over_dx =
                        scene.numerics.h_over_dx * 2f64.powf(k as f64 / SUM_STEPS as f64);
                    lattice.kernel_sum(&kernel, h_over_dx)
                })
                .collect(),
        }
    }

    /// E14's factor on the kernel sum of a column whose h is `h_over_dx` times its own
    /// spacing: S at the scene's h/dx over S at that one, so that a column graded to a
    /// wider kernel reads the depth its lattice would at the scene's h/dx. Beyond the
    /// table (eta / 2 to 8 eta), its last entry.
    pub fn sum_factor(&self, h_over_dx: f64) -> f64 {
        let last = self.lattice_sums.len() - 1;
        let t = (SUM_STEPS as f64 * ((h_over_dx / self.h_over_dx).log2() + 1.0))
            .clamp(0.0, last as f64);
        let k = (t.floor() as usize).min(last - 1);
        let f = t - k as f64;
        let s = (1.0 - f) * self.lattice_sums[k] + f * self.lattice_sums[k + 1];
        self.lattice_sums[SUM_STEPS as usize] / s
    }

    /// The target spacing at x (m): the first zone holding x, else the scene's.
    pub fn spacing_at(&self, x: DVec2) -> f64 {
        (self.zones.iter())
            .find(|(shape, _)| shape.contains(x, self.dimension))
            .map_or(self.spacing, |&(_, s)| s)
    }

    /// The lattice spacing a column of mass m and density rho stands for,
    /// (m S / rho)^(1/D) (E11): on the scene's lattice, its dx.
    pub fn spacing(&self, m: f64, rho: f64) -> f64 {
        (m * self.lattice_sum / rho).powf(1.0 / self.dimension as f64)
    }

    /// Whether a column at x of that spacing and density splits (E14).
    pub fn splits(&self, x: DVec2, spacing: f64, rho: f64) -> bool {
        spacing > self.split_above * self.spacing_at(x) && rho >= self.split_density
    }

    /// Whether the scene merges columns at all.
    pub fn merging(&self) -> bool {
        self.merge_below.is_some()
    }

    /// Whether a column at x may take in others to make one of that spacing: up to the
    /// spacing at which columns split, and never past 1.5 times the target, so that a
    /// scene which splits nothing does not grow columns without end (E14).
    pub fn hosts(&self, x: DVec2, spacing: f64) -> bool {
        spacing <= self.split_above.min(HOST_SPACING) * self.spacing_at(x)
    }

    /// Whether a column at x of that spacing may merge (E14).
    pub fn merges(&self, x: DVec2, spacing: f64) -> bool {
        self.merge_below
            .is_some_and(|ratio| spacing < ratio * self.spacing_at(x))
    }
}

/// The most a column that takes in others may grow, as a multiple of its target spacing
/// (the default split ratio).
const HOST_SPACING: f64 = 1.5;

/// Splits and merges, all run long.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Refinements {
    /// Columns split.
    pub splits: u64,
    /// Daughters they made (2^D each).
    pub daughters: u64,
    /// Columns merged away: a merge of n columns into one counts n - 1.
    pub merges: u64,
}

/// Where the daughters of a column of spacing s sit, relative to it: the sites of a
/// lattice of spacing s/2 around it, 2^D of them (E14).
fn daughter_offsets(dimension: usize, spacing: f64) -> Vec<DVec2> {
    let d = spacing / 4.0;
    if dimension == 1 {
        vec![DVec2::new(-d, 0.0), DVec2::new(d, 0.0)]
    } else {
        let corners = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)];
        corners.map(|(a, b)| DVec2::new(a * d, b * d)).to_vec()
    }
}

/// A column's state as a split or a merge reads it.
type ColumnRow = (
    Entity,
    SphState,
    &'static SmoothingLaw,
    &'static DensityRate,
);

/// A [`ColumnRow`] read from the world.
type Row<'w> = ROQueryItem<'w, 'w, ColumnRow>;

/// Step stage `Refine`, after the merges: replaces each column that
/// [`TargetSpacing::splits`] by its 2^D daughters, in row order. A daughter has the
/// parent's velocity, density, h, smoothing law, alpha and warm start, and a 2^-D share
/// of its mass; [`grade_smoothing_laws`] then brings its h down to its own (E14).
pub fn split_columns(world: &mut World) {
    let rows = world.resource_scope(|world, target: Mut<TargetSpacing>| {
        let dimension = target.dimension;
        let share = 0.5f64.powi(dimension as i32);
        let mut q = world.query_filtered::<ColumnRow, With<FluidColumn>>();
        let (mut parents, mut daughters) = (Vec::new(), Vec::new());
        for (e, (x, v, m, rho, h, alpha), law, rate) in q.iter(world) {
            let spacing = target.spacing(m.0, rho.0);
            if !target.splits(x.0, spacing, rho.0) {
                continue;
            }
            parents.push((e, x.0, m.0));
            let made = daughter_offsets(dimension, spacing).into_iter();
            let made: Vec<_> = made
                .map(|offset| {
                    let column = fluid_column(x.0 + offset, v.0, share * m.0, rho.0, h.0, *law);
                    (column, (*alpha, *rate))
                })
                .collect();
            daughters.push(made);
        }
        // On several ranks, the global rows as one process's change (E15), where any rank
        // splits a column: most steps none does.
        let mut rows = match world.get_resource::<Ranks>() {
            Some(ranks) if ranks.any(!parents.is_empty()) => Renumbering::of(world),
            _ => None,
        };
        // Each daughter's global row on ranks: the parents of all ranks in global order,
        // each one's daughters in turn after the columns left; a halo copy's daughters are
        // its owner's to make.
        let placed: Vec<Option<(u64, bool)>> = match &mut rows {
            None => vec![Some((0, true)); parents.len()],
            Some(rows) => {
                let before: Vec<_> = parents.iter().map(|&(e, ..)| rows.row_of(e)).collect();
                let all = rows.leave(world, &parents);
                let base = rows.columns();
                rows.grow((all.len() << dimension) as u64);
                (before.into_iter())
                    .map(|(row, owned)| {
                        let k = all.binary_search_by_key(&row, |&(r, ..)| r).ok();
                        owned.then(|| (base + (k.expect("a parent") << dimension) as u64, true))
                    })
                    .collect()
            }
        };
        if parents.is_empty() {
            return rows;
        }
        for &(e, ..) in &parents {
            world.despawn(e);
        }
        let mut counts = world.resource::<Refinements>().to_owned();
        for (made, place) in daughters.into_iter().zip(placed) {
            let Some((first, _)) = place else {
                continue;
            };
            let (columns, inherited): (Vec<_>, Vec<_>) = made.into_iter().unzip();
            counts.splits += 1;
            counts.daughters += columns.len() as u64;
            let spawned = spawn_fluid_columns(world, columns);
            if let Some(rows) = &mut rows {
                for (d, &e) in spawned.iter().enumerate() {
                    rows.came_as(e, first + d as u64, true);
                }
            }
            world.insert_batch(spawned.into_iter().zip(inherited));
        }
        *world.resource_mut::<Refinements>() = counts;
        world.resource_mut::<NeighbourGrid>().invalidate();
        rows
    });
    if let Some(rows) = rows {
        rows.finish(world);
    }
}

/// Step stage `Refine`, before the splits: merges columns finer than their target
/// ([`TargetSpacing::merges`]) into others (E14), found from the lists of the last force
/// evaluation, on the steps after which the lists are rebuilt anyway (none where
/// particles came or went since):
/// - two such columns, each the other's nearest such neighbour, merge into one;
/// - one left without such a partner merges into its nearest neighbour not that fine (a
///   light column carried into deep water), which takes in those that chose it, in row
///   order, while [`TargetSpacing::hosts`] allows the merged column.
///
/// Only columns inside the first one's support and with no wall or gate on the segment
/// between them merge. The merged column sits at the group's centre of mass with its
/// total mass and momentum, the mass-weighted density, alpha and warm start, and the
/// nominal smoothing law of its mass (E3). On several ranks each column's owner finds
/// its choices from its lists, every rank takes all ranks' in global order and forms
/// the same groups, and the rows follow one process's (E15).
pub fn merge_columns(world: &mut World) {
    let skip = lists_kept(world) || world.resource::<NeighbourGrid>().is_stale();
    // On several ranks all merge or none (E15).
    if world.get_resource::<Ranks>().map_or(skip, |r| r.any(skip)) {
        return;
    }
    world.resource_scope(|world, target: Mut<TargetSpacing>| {
        let mut q = world.query_filtered::<ColumnRow, With<FluidColumn>>();
        let rows: Vec<_> = q.iter(world).collect();
        let ranks = world.get_resource::<Ranks>();
        let row_of = |i: usize| ranks.map_or(i as u64, |r| r.global_row(i));
        let mut candidates = candidates(world, &target, &rows, row_of);
        if let Some(ranks) = ranks {
            let mine = candidates.iter().map(|c| (c.row, c.encode())).collect();
            candidates = (ranks.all_by_row(mine).into_iter())
                .map(|(row, values)| Candidate::decode(row, &values))
                .collect();
        }
        let groups = groups_of(&target, &candidates);
        if groups.is_empty() {
            return;
        }
        let gone: Vec<u64> = groups.iter().flatten().map(|&(row, _)| row).collect();
        let local: Vec<Entity> = match ranks {
            None => gone.iter().map(|&row| rows[row as usize].0).collect(),
            Some(ranks) => (gone.iter())
                .filter_map(|&row| ranks.local_of(row).map(|i| rows[i].0))
                .collect(),
        };
        let mut renumbering = Renumbering::of(world);
        if let Some(r) = &mut renumbering {
            r.forget(&local);
            r.remove_rows(&gone);
        }
        for e in local {
            world.despawn(e);
        }
        let (merged, inherited): (Vec<_>, Vec<_>) =
            groups.iter().map(|g| merged_column(&target, g)).unzip();
        let spawned = spawn_fluid_columns(world, merged);
        world.insert_batch(spawned.iter().copied().zip(inherited));
        // Each group's merge is counted by the rank that owns what it makes.
        let counted = match &mut renumbering {
            None => vec![true; spawned.len()],
            Some(r) => r.came(world, &spawned),
        };
        let removed: usize = (groups.iter().zip(counted))
            .filter(|(_, counted)| *counted)
            .map(|(g, _)| g.len() - 1)
            .sum();
        world.resource_mut::<Refinements>().merges += removed as u64;
        world.resource_mut::<NeighbourGrid>().invalidate();
        if let Some(r) = renumbering {
            r.finish(world);
        }
    });
}

/// Whether the next step keeps the lists, as it does for most steps: [`merge_columns`]
/// then waits for one that rebuilds them anyway, since a merge makes the next step
/// rebuild them. (Wall particles a moving wall carries in between move from where this
/// reads them.) On several ranks, whether every rank's do (E15).
fn lists_kept(world: &mut World) -> bool {
    let mut fluid = world.query_filtered::<(&Position, &SmoothingLength), With<FluidColumn>>();
    let mut walls = world.query_filtered::<&Position, (With<WallParticle>, Without<FluidColumn>)>();
    let (x, h) = one_table(fluid.contiguous_iter(world).expect("dense query")).unwrap_or_default();
    let wall_x = one_table(walls.contiguous_iter(world).expect("dense query")).unwrap_or_default();
    let grid = world.resource::<NeighbourGrid>();
    match world.get_resource::<Ranks>() {
        None => grid.holds(x, h, wall_x),
        Some(ranks) => grid.holds_over(x, h, wall_x, |m| ranks.largest(m)),
    }
}

/// What a merge takes of a column.
#[derive(Clone, Copy, Debug)]
struct Member {
    x: DVec2,
    v: DVec2,
    m: f64,
    rho: f64,
    alpha: f64,
    rate: f64,
    law_max: f64,
}

impl Member {
    fn of(r: &Row) -> Self {
        let (_, (x, v, m, rho, _, alpha), law, rate) = r;
        Self {
            x: x.0,
            v: v.0,
            m: m.0,
            rho: rho.0,
            alpha: alpha.0,
            rate: rate.0,
            law_max: law.max,
        }
    }

    fn values(&self) -> [f64; 9] {
        let s = self;
        [
            s.x.x, s.x.y, s.v.x, s.v.y, s.m, s.rho, s.alpha, s.rate, s.law_max,
        ]
    }

    fn from_values(v: &[f64]) -> Self {
        Self {
            x: DVec2::new(v[0], v[1]),
            v: DVec2::new(v[2], v[3]),
            m: v[4],
            rho: v[5],
            alpha: v[6],
            rate: v[7],
            law_max: v[8],
        }
    }
}

/// A column finer than its target, by global row: the nearest such neighbour it may
/// merge with, the nearest coarser one with its state (where it finds no pair, its host),
/// and its own state.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    row: u64,
    partner: Option<u64>,
    host: Option<(u64, Member)>,
    me: Member,
}

impl Candidate {
    /// As sent between ranks: partner and host rows (-1 for none), its state, the host's.
    fn encode(&self) -> [f64; 20] {
        let row = |r: Option<u64>| r.map_or(-1.0, |r| r as f64);
        let mut v = [0.0; 20];
        v[0] = row(self.partner);
        v[1] = row(self.host.map(|(r, _)| r));
        v[2..11].copy_from_slice(&self.me.values());
        if let Some((_, host)) = self.host {
            v[11..20].copy_from_slice(&host.values());
        }
        v
    }

    fn decode(row: u64, v: &[f64; 20]) -> Self {
        let at = |x: f64| (x >= 0.0).then_some(x as u64);
        Self {
            row,
            partner: at(v[0]),
            host: at(v[1]).map(|r| (r, Member::from_values(&v[11..20]))),
            me: Member::from_values(&v[2..11]),
        }
    }
}

/// The candidates among the columns this rank owns (all of them in one process), in row
/// order, `row_of(i)` the global row of local column i; a column's choices come from
/// its lists, complete for the columns a rank owns.
fn candidates(
    world: &World,
    target: &TargetSpacing,
    rows: &[Row],
    row_of: impl Fn(usize) -> u64 + Sync,
) -> Vec<Candidate> {
    let lists = &world.resource::<NeighbourGrid>().fluid_fluid;
    let walls = world.get_resource::<WallGeometry>();
    let ranks = world.get_resource::<Ranks>();
    let at = |i: usize| rows[i].1.0.0;
    let fine: Vec<bool> = (rows.par_iter())
        .map(|(_, (x, _, m, rho, ..), ..)| target.merges(x.0, target.spacing(m.0, rho.0)))
        .collect();
    // The nearest neighbour j of i with fine[j] == fine_ones that i may merge with.
    let nearest = |i: usize, fine_ones: bool| {
        let (xi, reach) = (at(i), SUPPORT * rows[i].1.4.0);
        (lists.of(i).iter())
            .map(|&j| j as usize)
            .filter(|&j| fine[j] == fine_ones)
            .map(|j| (xi.distance(at(j)), j))
            .filter(|&(r, j)| {
                r < reach && walls.is_none_or(|w| w.first_inside(xi, at(j)).is_none())
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, j)| j)
    };
    (0..rows.len())
        .into_par_iter()
        .filter(|&i| fine[i] && Ranks::counts(ranks, i))
        .map(|i| Candidate {
            row: row_of(i),
            partner: nearest(i, true).map(&row_of),
            host: nearest(i, false).map(|j| (row_of(j), Member::of(&rows[j]))),
            me: Member::of(&rows[i]),
        })
        .collect()
}

/// The groups [`merge_columns`] merges, each the merging column first, as rows and
/// states: the pairs in row order of their first, then each host with the columns it
/// takes in. `candidates` are every candidate, in row order.
fn groups_of(target: &TargetSpacing, candidates: &[Candidate]) -> Vec<Vec<(u64, Member)>> {
    let find =
        |row: u64| (candidates.binary_search_by_key(&row, |c| c.row).ok()).map(|k| &candidates[k]);
    let paired = |c: &Candidate| {
        c.partner
            .and_then(find)
            .is_some_and(|p| p.partner == Some(c.row))
    };
    let mut groups: Vec<Vec<(u64, Member)>> = (candidates.iter())
        .filter(|c| paired(c))
        .filter_map(|c| {
            let p = find(c.partner?)?;
            (c.row < p.row).then(|| vec![(c.row, c.me), (p.row, p.me)])
        })
        .collect();
    let mut group_of = std::collections::HashMap::new();
    let mut mass = std::collections::HashMap::new();
    for c in candidates.iter().filter(|c| !paired(c)) {
        let Some((j, host)) = c.host else {
            continue;
        };
        let taken = mass.get(&j).copied().unwrap_or(0.0) + c.me.m;
        if !target.hosts(host.x, target.spacing(host.m + taken, host.rho)) {
            continue;
        }
        mass.insert(j, taken);
        let g = *group_of.entry(j).or_insert_with(|| {
            groups.push(vec![(j, host)]);
            groups.len() - 1
        });
        groups[g].push((c.row, c.me));
    }
    groups
}

/// The column a group merges into, with its alpha and warm start.
fn merged_column(
    target: &TargetSpacing,
    group: &[(u64, Member)],
) -> (FluidBundle, (Alpha, DensityRate)) {
    let members = || group.iter().map(|(_, member)| member);
    let m: f64 = members().map(|r| r.m).sum();
    let mean = |f: &dyn Fn(&Member) -> f64| members().map(|r| r.m * f(r)).sum::<f64>() / m;
    let x = members().map(|r| r.m * r.x).sum::<DVec2>() / m;
    let v = members().map(|r| r.m * r.v).sum::<DVec2>() / m;
    let rho = mean(&|r| r.rho);
    let law = SmoothingLaw::new(
        target.h_over_dx * (m * target.lattice_sum).powf(1.0 / target.dimension as f64),
        members().map(|r| r.law_max).fold(0.0, f64::max),
    );
    let h = (law.scale * rho.powf(-1.0 / target.dimension as f64)).min(law.max);
    let inherited = (Alpha(mean(&|r| r.alpha)), DensityRate(mean(&|r| r.rate)));
    (fluid_column(x, v, m, rho, h, law), inherited)
}

/// A neighbour is of a coarser generation, for [`grade_smoothing_laws`], when it is
/// more than this many times heavier: a split makes 2^D, and neighbours of one
/// generation differ by the few per cent their depths do.
const COARSER_MASS: f64 = 1.5;

/// At most this ratio between the h of a column and those of the neighbours inside its
/// support, where grading raises it (E14).
const H_GRADIENT: f64 = 1.25;

/// Force stage `Density`, before the solve: each column's smoothing law is the nominal
/// one of its mass, eta (m S)^(1/D) (E3), raised so that its h is at least eta times the
/// spacing (m S / rho)^(1/D) of any neighbour of a coarser generation inside its
/// support, and at least 1/1.25 of any neighbour's h there (E14): a column's kernel
/// samples its coarser neighbours as finely as the scene's h/dx does, and h falls back
/// to the fine columns' over a few of them rather than at one. The law's sum factor
/// ([`TargetSpacing::sum_factor`]) then corrects the density sum for the h/dx the
/// column has on its own lattice.
pub fn grade_smoothing_laws(
    target: Res<TargetSpacing>,
    grid: Res<NeighbourGrid>,
    mut fluid: Query<
        (
            &Position,
            &Mass,
            &Density,
            &SmoothingLength,
            &mut SmoothingLaw,
        ),
        With<FluidColumn>,
    >,
    mut spacing: Local<Vec<f64>>,
) {
    let Some((x, m, rho, h, mut law)) =
        one_table(fluid.contiguous_iter_mut().expect("dense query"))
    else {
        return;
    };
    let (inv_d, eta, sum) = (
        1.0 / target.dimension as f64,
        target.h_over_dx,
        target.lattice_sum,
    );
    let lists = &grid.fluid_fluid;
    // Each column's eta times its spacing, once rather than for every pair.
    spacing.clear();
    (m.par_iter().zip(rho))
        .with_min_len(MIN_PARALLEL_LEN)
        .map(|(m, rho)| eta * (m.0 * sum / rho.0).powf(inv_d))
        .collect_into_vec(&mut spacing);
    (law.bypass_change_detection().par_iter_mut())
        .with_min_len(MIN_PARALLEL_LEN)
        .enumerate()
        .for_each(|(i, law)| {
            let reach = (SUPPORT * h[i].0).powi(2);
            let inside = (lists.of(i).iter())
                .map(|&j| j as usize)
                .filter(|&j| x[i].0.distance_squared(x[j].0) < reach);
            let graded = inside.fold(0.0f64, |g, j| {
                let g = g.max(h[j].0 / H_GRADIENT);
                if m[j].0 > COARSER_MASS * m[i].0 {
                    g.max(spacing[j])
                } else {
                    g
                }
            });
            let own = (m[i].0 * sum).powf(inv_d);
            law.scale = (eta * own).max(graded * rho[i].0.powf(inv_d));
            law.sum_factor = target.sum_factor(law.scale / own);
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sum_factor_is_the_ratio_of_lattice_sums() {
        for dimension in [1, 2] {
            let scene = swesph_engine::scene::parse_scene(
                &format!(
                    "Scene(version: 1, name: \"s\", dimension: {dimension},
                    numerics: (particle_spacing: 0.01, h_over_dx: 1.0),
                    fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 1.0)), depth: 0.1)],
                    resolution: (), end_time: 1.0)"
                ),
                "s.ron",
            )
            .unwrap();
            let target = TargetSpacing::of(&scene, scene.resolution.as_ref().unwrap());
            let (lattice, kernel) = (Lattice::new(dimension, 1.0), Wendland::new(dimension));
            let sum = |e: f64| lattice.kernel_sum(&kernel, e);
            assert!((target.sum_factor(1.0) - 1.0).abs() < 1e-15);
            for e in [2.0, 1.37, 0.8, 5.1] {
                let exact = sum(1.0) / sum(e);
                let c = target.sum_factor(e);
                assert!(
                    (c - exact).abs() < 2e-4,
                    "D = {dimension}, h/dx {e}: {c} against {exact}"
                );
            }
            // In 1-D at h/dx 1 against 2: 1.031 / 1.002 (E14).
            if dimension == 1 {
                assert!((target.sum_factor(2.0) - 1.029).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn daughters_sit_on_the_lattice_of_half_the_spacing_around_their_parent() {
        for dimension in [1, 2] {
            let offsets = daughter_offsets(dimension, 0.4);
            assert_eq!(offsets.len(), 1 << dimension);
            let centre: DVec2 = offsets.iter().sum();
            assert!(centre.length() < 1e-15, "centre {centre}");
            for (i, a) in offsets.iter().enumerate() {
                for b in &offsets[i + 1..] {
                    let d = (*a - *b).abs();
                    assert!(
                        [d.x, d.y]
                            .iter()
                            .all(|&c| c == 0.0 || (c - 0.2).abs() < 1e-15),
                        "{a} {b}"
                    );
                }
            }
        }
    }
}
