//! Open boundaries (Vacondio et al. 2012, method.md "Open boundaries"): a straight
//! segment of the domain's edge with a buffer of particles behind it that carries the
//! imposed state. What a scene says about them, and their geometry.

use std::sync::Arc;

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A segment of the domain's edge where water enters or leaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenBoundary {
    /// The segment's ends (m); in 1-D one point, `from` (give `to` equal or leave it out).
    pub from: DVec2,
    /// The segment's other end (m); none in 1-D.
    #[serde(default)]
    pub to: Option<DVec2>,
    /// Towards the domain: the side of the segment the water is on. In 2-D only its part
    /// across the segment counts; in 1-D it is (1, 0) or (-1, 0).
    pub inward: DVec2,
    /// What it imposes.
    pub condition: BoundaryCondition,
    /// A change of condition during the run, e.g. from an imposed level to a
    /// non-reflecting boundary once the incident record ends.
    #[serde(default)]
    pub switch: Option<Switch>,
}

/// What an open boundary imposes on its buffer particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BoundaryCondition {
    /// The water surface elevation z(t) (m, the bed's datum); the velocity follows from
    /// the outgoing Riemann invariant.
    Level(Series),
    /// The discharge Q(t) through the segment (m^3/s; m^2/s in 1-D), positive into the
    /// domain, at the interior's depth (at least the critical depth of Q).
    Discharge(Series),
    /// Free outflow: the buffer takes the interior's depth and velocity.
    Outflow,
    /// Non-reflecting: the incoming invariant is that of still water at `level` outside,
    /// the outgoing one comes from the interior.
    NonReflecting {
        /// The still water level outside (m).
        level: f64,
    },
}

/// From time `at` (s) on, the boundary imposes `to`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Switch {
    /// When (s).
    pub at: f64,
    /// The condition from then on.
    pub to: BoundaryCondition,
}

/// A value in time: linear between points, held before the first and after the last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Series {
    /// Points (t, value), times in order.
    Table(Vec<(f64, f64)>),
    /// A text file of rows `t value ...` (spaces, tabs or commas; a header line and blank
    /// lines are skipped), its path relative to the scene file. `column` counts the
    /// value columns from 1; values are multiplied by `scale` (0.01 for centimetres).
    File {
        /// The file.
        file: String,
        /// The value column, from 1.
        #[serde(default = "first_column")]
        column: usize,
        /// Factor on every value.
        #[serde(default = "unit_scale")]
        scale: f64,
        /// The rows, read when the scene is loaded.
        #[serde(skip)]
        points: Option<Arc<Vec<(f64, f64)>>>,
    },
}

fn first_column() -> usize {
    1
}
fn unit_scale() -> f64 {
    1.0
}

impl Series {
    /// The points, once a file series has been read.
    pub fn points(&self) -> &[(f64, f64)] {
        match self {
            Series::Table(points) => points,
            Series::File { points, .. } => points.as_deref().map_or(&[], |p| p.as_slice()),
        }
    }

    /// The value at time t.
    pub fn at(&self, t: f64) -> f64 {
        let points = self.points();
        let (first, last) = (points[0], points[points.len() - 1]);
        if t <= first.0 {
            return first.1;
        }
        if t >= last.0 {
            return last.1;
        }
        let i = points.partition_point(|&(ti, _)| ti <= t);
        let ((t0, v0), (t1, v1)) = (points[i - 1], points[i]);
        v0 + (t - t0) / (t1 - t0) * (v1 - v0)
    }

    /// The integral of the value from t0 to t1 (t0 <= t1), exact for the linear pieces
    /// and the held ends.
    pub fn integral(&self, t0: f64, t1: f64) -> f64 {
        let points = self.points();
        // The times where the value bends, between t0 and t1, with both ends.
        let mut times = vec![t0];
        times.extend(points.iter().map(|p| p.0).filter(|&t| t > t0 && t < t1));
        times.push(t1);
        (times.windows(2))
            .map(|w| 0.5 * (w[1] - w[0]) * (self.at(w[0]) + self.at(w[1])))
            .sum()
    }

    /// Reads the rows of a series file's text: time and the `column`-th value, scaled.
    pub fn parse(text: &str, column: usize, scale: f64) -> Result<Vec<(f64, f64)>, String> {
        let mut points = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let fields: Vec<&str> = line
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|f| !f.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let Ok(numbers) = numbers else {
                if points.is_empty() && n == 0 {
                    continue; // the header
                }
                return Err(format!("line {}: not a row of numbers: {line:?}", n + 1));
            };
            let value = numbers.get(column).ok_or_else(|| {
                format!(
                    "line {}: has {} value columns, column {column} was asked for",
                    n + 1,
                    numbers.len() - 1
                )
            })?;
            points.push((numbers[0], scale * value));
        }
        Ok(points)
    }
}

impl OpenBoundary {
    /// The volume a discharge asks from t0 to t1 (m^3; m^2 in 1-D): the integral of Q
    /// over the times the boundary imposes a discharge; None where it never does.
    pub fn asked_volume(&self, t0: f64, t1: f64) -> Option<f64> {
        let asked = |condition: &BoundaryCondition, a: f64, b: f64| match condition {
            BoundaryCondition::Discharge(q) if a < b => Some(q.integral(a, b)),
            BoundaryCondition::Discharge(_) => Some(0.0),
            _ => None,
        };
        match &self.switch {
            None => asked(&self.condition, t0, t1),
            Some(s) => {
                let at = s.at.clamp(t0, t1);
                match (asked(&self.condition, t0, at), asked(&s.to, at, t1)) {
                    (None, None) => None,
                    (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
                }
            }
        }
    }
}

impl BoundaryCondition {
    /// The time series a level or discharge follows.
    pub fn series(&self) -> Option<&Series> {
        match self {
            BoundaryCondition::Level(s) | BoundaryCondition::Discharge(s) => Some(s),
            _ => None,
        }
    }

    /// The same, to read its file into.
    pub fn series_mut(&mut self) -> Option<&mut Series> {
        match self {
            BoundaryCondition::Level(s) | BoundaryCondition::Discharge(s) => Some(s),
            _ => None,
        }
    }
}

/// Where an open boundary lies: a frame with its origin at `from`, `along` the segment
/// and `normal` into the domain, and the depth of the buffer behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryFrame {
    /// The segment's start (m).
    pub origin: DVec2,
    /// Unit vector along the segment.
    pub along: DVec2,
    /// Unit inward normal.
    pub normal: DVec2,
    /// Length of the segment (m); 0 in 1-D.
    pub length: f64,
    /// Depth of the buffer behind the segment (m).
    pub buffer: f64,
}

/// Buffer layers behind an open boundary, in particle spacings: the kernel support 2 h0
/// of the columns beside it, and one more for columns made shallower (so wider) by
/// the flow.
pub fn buffer_layers(h_over_dx: f64) -> usize {
    (2.0 * h_over_dx).ceil() as usize + 1
}

impl OpenBoundary {
    /// The boundary's frame in a scene of `dimension` with spacing `dx` and h/dx
    /// `h_over_dx`. The inward vector must not lie along the segment (validation checks).
    pub fn frame(&self, dimension: usize, dx: f64, h_over_dx: f64) -> BoundaryFrame {
        let to = self.to.unwrap_or(self.from);
        let buffer = buffer_layers(h_over_dx) as f64 * dx;
        if dimension == 1 {
            return BoundaryFrame {
                origin: DVec2::new(self.from.x, 0.0),
                along: DVec2::ZERO,
                normal: DVec2::new(self.inward.x.signum(), 0.0),
                length: 0.0,
                buffer,
            };
        }
        let along = (to - self.from).normalize_or_zero();
        let normal = (self.inward - self.inward.dot(along) * along).normalize_or_zero();
        BoundaryFrame {
            origin: self.from,
            along,
            normal,
            length: (to - self.from).length(),
            buffer,
        }
    }
}

impl BoundaryFrame {
    /// (distance into the domain, distance along the segment) of p.
    pub fn coordinates(&self, p: DVec2) -> (f64, f64) {
        let q = p - self.origin;
        (q.dot(self.normal), q.dot(self.along))
    }

    /// p lies across the segment's span (always in 1-D).
    pub fn spans(&self, along: f64) -> bool {
        (0.0..=self.length).contains(&along)
    }

    /// p lies in the buffer zone: behind the segment, within the buffer's depth.
    pub fn in_buffer(&self, p: DVec2) -> bool {
        let (inward, along) = self.coordinates(p);
        self.spans(along) && inward < 0.0 && inward >= -self.buffer
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_interpolate_and_hold_and_files_read_their_column() {
        let s = Series::Table(vec![(0.0, 1.0), (2.0, 3.0)]);
        assert_eq!((s.at(-1.0), s.at(1.0), s.at(5.0)), (1.0, 2.0, 3.0));
        let text = "time(s)  level(m)\n0 1 10\n\n1, 2, 20\n";
        let points = Series::parse(text, 2, 0.01).unwrap();
        assert_eq!(points, vec![(0.0, 0.1), (1.0, 0.2)]);
        let hydrograph = Series::Table(vec![(0.0, 0.0), (2.0, 3.0), (5.0, 1.0)]);
        assert!((hydrograph.integral(0.0, 6.0) - 10.0).abs() < 1e-12);
        assert!((hydrograph.integral(1.0, 1.5) - 0.5 * 0.5 * (1.5 + 2.25)).abs() < 1e-12);
        assert!((s.integral(-1.0, 0.0) - 1.0).abs() < 1e-12);
        let err = Series::parse("0 1\n1 x\n", 1, 1.0).unwrap_err();
        assert!(err.starts_with("line 2:"), "{err}");
        let err = Series::parse("0 1\n", 3, 1.0).unwrap_err();
        assert!(err.contains("column 3"), "{err}");
    }

    #[test]
    fn the_frame_points_into_the_domain_and_bounds_the_buffer() {
        let b = OpenBoundary {
            from: DVec2::new(0.0, 0.0),
            to: Some(DVec2::new(0.0, 2.0)),
            inward: DVec2::new(1.0, 0.3),
            condition: BoundaryCondition::Outflow,
            switch: None,
        };
        let f = b.frame(2, 0.1, 1.2);
        assert_eq!(f.normal, DVec2::new(1.0, 0.0));
        assert!((f.buffer - 0.4).abs() < 1e-12);
        assert!(f.in_buffer(DVec2::new(-0.05, 1.0)));
        assert!(!f.in_buffer(DVec2::new(0.05, 1.0)));
        assert!(!f.in_buffer(DVec2::new(-0.05, 2.5)));
        assert!(!f.in_buffer(DVec2::new(-0.45, 1.0)));
        assert_eq!(b.asked_volume(0.0, 1.0), None);
        let q = BoundaryCondition::Discharge(Series::Table(vec![(0.0, 2.0)]));
        let switched = OpenBoundary {
            switch: Some(Switch { at: 3.0, to: q }),
            ..b.clone()
        };
        assert_eq!(switched.asked_volume(0.0, 5.0), Some(4.0));
        assert_eq!(switched.asked_volume(0.0, 2.0), Some(0.0));
        let one_d = OpenBoundary { to: None, ..b }.frame(1, 0.1, 1.2);
        assert_eq!(one_d.coordinates(DVec2::new(0.3, 0.0)), (0.3, 0.0));
    }
}
