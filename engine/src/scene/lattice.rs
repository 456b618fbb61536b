//! The initial particle lattice. In 1-D, points dx apart. In 2-D, a hexagonal
//! (triangular) lattice with the same area per particle, dx^2: a square lattice under
//! positive pressure is an unstable equilibrium of SPH, and still water placed on one
//! drifts off it from round-off (measured here: 3 cm/s in a 0.1 m tank within 2 s),
//! while the hexagonal lattice is the stable arrangement.

use bevy_ecs::resource::Resource;
use glam::DVec2;

use super::schema::Scene;
use crate::geometry::Shape;
use crate::kernel::{SUPPORT, Wendland};

/// A lattice spacing resolved once, with what follows from it: h0 and the lattice's
/// kernel sum, by which the masses are calibrated (docs/method.md, "The initial lattice
/// and its masses"). The scene's own ([`Discretisation::of`]) is a resource of the
/// world from spawning on, which every part that needs the spacing reads.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Discretisation {
    /// The lattice.
    pub lattice: Lattice,
    /// dx (m).
    pub spacing: f64,
    /// h0 / dx.
    pub h_over_dx: f64,
    /// h0 (m).
    pub h0: f64,
    /// The kernel sum of the lattice at h0.
    pub lattice_sum: f64,
}

impl Discretisation {
    /// The scene's particle spacing and h/dx.
    pub fn of(scene: &Scene, kernel: &Wendland) -> Self {
        let n = &scene.numerics;
        Self::at(scene.dimension, n.particle_spacing, n.h_over_dx, kernel)
    }

    /// Spacing `dx` at `h_over_dx` (a fluid region's own spacing).
    pub fn at(dimension: usize, dx: f64, h_over_dx: f64, kernel: &Wendland) -> Self {
        let lattice = Lattice::new(dimension, dx);
        let h0 = h_over_dx * dx;
        Self {
            lattice,
            spacing: dx,
            h_over_dx,
            h0,
            lattice_sum: lattice.kernel_sum(kernel, h0),
        }
    }

    /// The area (length in 1-D) a particle stands for, over the lattice's kernel sum:
    /// a column of areal density rho0 weighs rho0 times this.
    pub fn calibrated_cell(&self) -> f64 {
        self.lattice.cell() / self.lattice_sum
    }

    /// The water a fluid mass stands for by the depths its columns read (m^3; m^2 in
    /// 1-D): the mass over rho_w, times the lattice sum that the masses were divided by
    /// (E11).
    pub fn water_volume(&self, mass: f64, water_density: f64) -> f64 {
        mass * self.lattice_sum / water_density
    }
}

/// A lattice with one particle per area dx^D; sites are placed on a global grid, so that
/// fluid and walls continue one another.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    dimension: usize,
    dx: f64,
    /// Distance between neighbours along a row.
    pitch: f64,
    /// Distance between rows.
    row: f64,
}

impl Lattice {
    /// The lattice of spacing dx in `dimension` dimensions.
    pub fn new(dimension: usize, dx: f64) -> Self {
        let pitch = if dimension == 1 {
            dx
        } else {
            dx * (2.0 / 3f64.sqrt()).sqrt()
        };
        Self {
            dimension,
            dx,
            pitch,
            row: pitch * 3f64.sqrt() / 2.0,
        }
    }

    /// Area (2-D) or length (1-D) per particle, dx^D.
    pub fn cell(&self) -> f64 {
        self.dx.powi(self.dimension as i32)
    }

    /// Distance between neighbours (dx in 1-D).
    pub fn pitch(&self) -> f64 {
        self.pitch
    }

    /// Site (i, j): rows j are offset by half a pitch on odd rows.
    pub fn site(&self, i: i64, j: i64) -> DVec2 {
        if self.dimension == 1 {
            return DVec2::new((i as f64 + 0.5) * self.dx, 0.0);
        }
        let shift = if j.rem_euclid(2) == 1 { 0.5 } else { 0.0 };
        DVec2::new(
            (i as f64 + 0.5 + shift) * self.pitch,
            (j as f64 + 0.5) * self.row,
        )
    }

    /// The sites inside `shape`, row by row.
    pub fn points_in<'a>(&self, shape: &'a Shape) -> impl Iterator<Item = DVec2> + 'a {
        let lattice = *self;
        let (lo, hi) = shape.bounds();
        let span =
            |a: f64, b: f64, step: f64| (a / step).floor() as i64 - 1..=(b / step).ceil() as i64;
        let rows = if self.dimension == 1 {
            0..=0
        } else {
            span(lo.y, hi.y, self.row)
        };
        rows.flat_map(move |j| {
            span(lo.x, hi.x, lattice.pitch)
                .map(move |i| lattice.site(i, j))
                .filter(move |p| shape.contains(*p, lattice.dimension))
        })
    }

    /// The kernel sum of the infinite lattice at a site, sum_j W(|x_j - x_0|, h) dx^D:
    /// 1 for an exact quadrature, 1.0151 (1-D) and 1.0149 (2-D, hexagonal) for Wendland at
    /// h/dx = 1.2. Masses divided by it make the lattice's SPH density exact.
    pub fn kernel_sum(&self, kernel: &Wendland, h: f64) -> f64 {
        let origin = self.site(0, 0);
        let n = (SUPPORT * h / self.row.min(self.pitch)).ceil() as i64 + 1;
        let rows = if self.dimension == 1 { 0..=0 } else { -n..=n };
        let sum: f64 = rows
            .flat_map(|j| (-n..=n).map(move |i| (i, j)))
            .map(|(i, j)| kernel.w((self.site(i, j) - origin).length(), h))
            .sum();
        sum * self.cell()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_particle_per_cell() {
        let lattice = Lattice::new(2, 0.01);
        let (a, b, c) = (lattice.site(0, 0), lattice.site(1, 0), lattice.site(0, 1));
        // Nearest neighbours are equidistant: a triangular lattice.
        assert!(((b - a).length() - (c - a).length()).abs() < 1e-15);
        let shape = Shape::Box {
            min: DVec2::ZERO,
            max: DVec2::new(2.0, 1.0),
        };
        let n = lattice.points_in(&shape).count() as f64;
        assert!((n * lattice.cell() / 2.0 - 1.0).abs() < 0.01, "{n} sites");
        let disc = Shape::Circle {
            centre: DVec2::ZERO,
            radius: 0.5,
        };
        let area = lattice.points_in(&disc).count() as f64 * lattice.cell();
        assert!(
            (area / (std::f64::consts::PI * 0.25) - 1.0).abs() < 0.01,
            "{area}"
        );
    }

    #[test]
    fn kernel_sums_show_the_known_bias() {
        let s1 = Lattice::new(1, 1.0).kernel_sum(&Wendland::new(1), 1.2);
        assert!((s1 - 1.0151).abs() < 1e-3, "1-D {s1}");
        let s2 = Lattice::new(2, 0.01).kernel_sum(&Wendland::new(2), 0.012);
        assert!((s2 - 1.0149).abs() < 1e-3, "2-D {s2}");
        println!("kernel sums at h/dx = 1.2: 1-D {s1:.5}, 2-D hexagonal {s2:.5}");
    }
}
