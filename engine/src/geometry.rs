//! Shapes of the plane, for fluid regions, walls, gates and run-up zones, and their
//! geometry: containment (for the lattice and the fluid/wall split), bounding boxes,
//! outlines, and the nearest boundary point with its outward normal (for keeping fluid
//! out of walls). In 1-D a shape is its x interval.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A region of the plane. In 1-D only the x extent counts. Its geometry is below.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned box between two corners.
    Box {
        /// The corner of smallest x and y.
        min: DVec2,
        /// The corner of largest x and y.
        max: DVec2,
    },
    /// Disc (an interval in 1-D).
    Circle {
        /// Centre (m).
        centre: DVec2,
        /// Radius (m).
        radius: f64,
    },
    /// A rectangle of `size` centred at `centre`, turned `angle` degrees anticlockwise.
    Rectangle {
        /// Centre (m).
        centre: DVec2,
        /// Width and height before the turn (m).
        size: DVec2,
        /// Turn anticlockwise (degrees).
        angle: f64,
    },
    /// A closed polygon through `points` (the last joins the first), either orientation.
    Polygon {
        /// The corners, in order round it (m).
        points: Vec<DVec2>,
    },
    /// A wall of `thickness` along the open polyline through `points`, with round ends.
    Polyline {
        /// The line's points, in order (m).
        points: Vec<DVec2>,
        /// The wall's thickness (m), centred on the line.
        thickness: f64,
    },
}

/// A point as a scene writes it: "(1.5, -0.2)".
pub fn format_point(p: DVec2) -> String {
    format!("({}, {})", p.x, p.y)
}

/// The point of a segment nearest to p.
fn nearest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> DVec2 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + t * ab
}

/// The unit vector from `from` to `to`, or `fallback` where they coincide.
fn direction(from: DVec2, to: DVec2, fallback: DVec2) -> DVec2 {
    (to - from).try_normalize().unwrap_or(fallback)
}

/// The corners of a rectangle turned `angle` degrees anticlockwise about its centre, in
/// order round it.
fn rectangle_corners(centre: DVec2, size: DVec2, angle: f64) -> [DVec2; 4] {
    let turn = DVec2::from_angle(angle.to_radians());
    let half = 0.5 * size;
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(sx, sy)| centre + turn.rotate(DVec2::new(sx * half.x, sy * half.y)))
}

/// A regular n-gon round a circle.
fn ring(centre: DVec2, radius: f64, n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|k| centre + radius * DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64))
        .collect()
}

impl Shape {
    /// The shape as closed polygons whose union it is (circles and round ends as
    /// 48-gons), for drawing in 2-D.
    pub fn outlines(&self) -> Vec<Vec<DVec2>> {
        match self {
            Shape::Box { min, max } => vec![vec![
                *min,
                DVec2::new(max.x, min.y),
                *max,
                DVec2::new(min.x, max.y),
            ]],
            Shape::Circle { centre, radius } => vec![ring(*centre, *radius, 48)],
            Shape::Rectangle {
                centre,
                size,
                angle,
            } => vec![rectangle_corners(*centre, *size, *angle).to_vec()],
            Shape::Polygon { points } => vec![points.clone()],
            Shape::Polyline { points, thickness } => {
                let r = 0.5 * thickness;
                let segments = points.windows(2).map(|w| {
                    let across = direction(w[0], w[1], DVec2::X).perp() * r;
                    vec![w[0] - across, w[1] - across, w[1] + across, w[0] + across]
                });
                segments
                    .chain(points.iter().map(|&p| ring(p, r, 48)))
                    .collect()
            }
        }
    }

    /// Whether p is inside, in D dimensions. Boxes are half-open, [min, max), so that
    /// boxes that share a side tile the plane with no lattice site in both or neither.
    pub fn contains(&self, p: DVec2, dimension: usize) -> bool {
        if dimension == 1 {
            let (lo, hi) = self.bounds();
            return p.x >= lo.x && p.x < hi.x;
        }
        match self {
            Shape::Box { min, max } => p.x >= min.x && p.x < max.x && p.y >= min.y && p.y < max.y,
            Shape::Circle { centre, radius } => (p - *centre).length_squared() < radius * radius,
            Shape::Rectangle {
                centre,
                size,
                angle,
            } => {
                let local = DVec2::from_angle(-angle.to_radians()).rotate(p - *centre);
                local.abs().cmplt(0.5 * *size).all()
            }
            Shape::Polygon { points } => {
                // Even-odd rule: count the edges a ray towards +x crosses.
                let mut inside = false;
                for (i, a) in points.iter().enumerate() {
                    let b = points[(i + 1) % points.len()];
                    if (a.y > p.y) != (b.y > p.y) {
                        let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                        if p.x < x {
                            inside = !inside;
                        }
                    }
                }
                inside
            }
            Shape::Polyline { points, thickness } => points
                .windows(2)
                .any(|w| (p - nearest_on_segment(p, w[0], w[1])).length() < 0.5 * thickness),
        }
    }

    /// Corners of the bounding box.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let hull = |points: &[DVec2], pad: f64| {
            let lo = points.iter().copied().fold(DVec2::INFINITY, DVec2::min);
            let hi = points.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
            (lo - pad, hi + pad)
        };
        match self {
            Shape::Box { min, max } => (*min, *max),
            Shape::Circle { centre, radius } => (*centre - *radius, *centre + *radius),
            Shape::Rectangle {
                centre,
                size,
                angle,
            } => hull(&rectangle_corners(*centre, *size, *angle), 0.0),
            Shape::Polygon { points } => hull(points, 0.0),
            Shape::Polyline { points, thickness } => hull(points, 0.5 * thickness),
        }
    }

    /// Its area (m^2), or in 1-D the length of its x interval (m).
    pub fn measure(&self, dimension: usize) -> f64 {
        if dimension == 1 {
            let (lo, hi) = self.bounds();
            return hi.x - lo.x;
        }
        let shoelace = |points: &[DVec2]| {
            let n = points.len();
            0.5 * (0..n)
                .map(|i| points[i].perp_dot(points[(i + 1) % n]))
                .sum::<f64>()
                .abs()
        };
        match self {
            Shape::Box { min, max } => (max.x - min.x) * (max.y - min.y),
            Shape::Circle { radius, .. } => std::f64::consts::PI * radius * radius,
            Shape::Rectangle { size, .. } => size.x * size.y,
            Shape::Polygon { points } => shoelace(points),
            Shape::Polyline { points, thickness } => {
                let length: f64 = points.windows(2).map(|w| w[0].distance(w[1])).sum();
                length * thickness + std::f64::consts::FRAC_PI_4 * thickness * thickness
            }
        }
    }

    /// For p inside the shape: the nearest point of its boundary and the outward normal
    /// there (from p towards that point).
    pub fn nearest_exit(&self, p: DVec2, dimension: usize) -> (DVec2, DVec2) {
        if dimension == 1 {
            let (lo, hi) = self.bounds();
            return if p.x - lo.x < hi.x - p.x {
                (DVec2::new(lo.x, p.y), DVec2::NEG_X)
            } else {
                (DVec2::new(hi.x, p.y), DVec2::X)
            };
        }
        match self {
            Shape::Box { min, max } => box_exit(p, *min, *max),
            Shape::Circle { centre, radius } => {
                let n = direction(*centre, p, DVec2::X);
                (*centre + *radius * n, n)
            }
            Shape::Rectangle {
                centre,
                size,
                angle,
            } => {
                let turn = DVec2::from_angle(angle.to_radians());
                let back = DVec2::from_angle(-angle.to_radians());
                let (q, n) = box_exit(back.rotate(p - *centre), -0.5 * *size, 0.5 * *size);
                (*centre + turn.rotate(q), turn.rotate(n))
            }
            Shape::Polygon { points } => {
                let (q, edge) = (0..points.len())
                    .map(|i| {
                        let (a, b) = (points[i], points[(i + 1) % points.len()]);
                        (nearest_on_segment(p, a, b), b - a)
                    })
                    .min_by(|u, v| {
                        (u.0 - p)
                            .length_squared()
                            .total_cmp(&(v.0 - p).length_squared())
                    })
                    .expect("a polygon has points");
                // On the boundary itself, the edge's normal that points away from the inside.
                let across = edge.perp().normalize_or_zero();
                let fallback = if self.contains(p + 1e-9 * across, 2) {
                    -across
                } else {
                    across
                };
                (q, direction(p, q, fallback))
            }
            Shape::Polyline { points, thickness } => {
                let (c, edge) = points
                    .windows(2)
                    .map(|w| (nearest_on_segment(p, w[0], w[1]), w[1] - w[0]))
                    .min_by(|u, v| {
                        (u.0 - p)
                            .length_squared()
                            .total_cmp(&(v.0 - p).length_squared())
                    })
                    .expect("a polyline has two points");
                let n = direction(c, p, edge.perp().normalize_or_zero());
                (c + 0.5 * thickness * n, n)
            }
        }
    }
}

/// The nearest face of an axis-aligned box from a point inside it.
fn box_exit(p: DVec2, min: DVec2, max: DVec2) -> (DVec2, DVec2) {
    let faces = [
        (p.x - min.x, DVec2::new(min.x, p.y), DVec2::NEG_X),
        (max.x - p.x, DVec2::new(max.x, p.y), DVec2::X),
        (p.y - min.y, DVec2::new(p.x, min.y), DVec2::NEG_Y),
        (max.y - p.y, DVec2::new(p.x, max.y), DVec2::Y),
    ];
    let (_, q, n) = faces
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("four faces");
    (q, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_rectangle_and_polygon_contain_and_exit() {
        let r = Shape::Rectangle {
            centre: DVec2::new(1.0, 1.0),
            size: DVec2::new(2.0, 0.5),
            angle: 90.0,
        };
        assert!(r.contains(DVec2::new(1.1, 1.9), 2));
        assert!(!r.contains(DVec2::new(1.9, 1.1), 2));
        let (q, n) = r.nearest_exit(DVec2::new(1.2, 1.0), 2);
        assert!((q - DVec2::new(1.25, 1.0)).length() < 1e-12 && (n - DVec2::X).length() < 1e-12);
        let (lo, hi) = r.bounds();
        assert!((lo - DVec2::new(0.75, 0.0)).length() < 1e-12);
        assert!((hi - DVec2::new(1.25, 2.0)).length() < 1e-12);
        // A triangle, clockwise.
        let t = Shape::Polygon {
            points: vec![DVec2::ZERO, DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0)],
        };
        assert!(t.contains(DVec2::new(0.2, 0.2), 2) && !t.contains(DVec2::new(0.6, 0.6), 2));
        let (q, n) = t.nearest_exit(DVec2::new(0.1, 0.5), 2);
        assert!((q - DVec2::new(0.0, 0.5)).length() < 1e-12 && (n - DVec2::NEG_X).length() < 1e-12);
    }

    #[test]
    fn thick_polyline_and_one_dimensional_exits() {
        let l = Shape::Polyline {
            points: vec![DVec2::ZERO, DVec2::new(2.0, 0.0)],
            thickness: 0.2,
        };
        assert!(l.contains(DVec2::new(1.0, 0.05), 2) && !l.contains(DVec2::new(1.0, 0.15), 2));
        let (q, n) = l.nearest_exit(DVec2::new(1.0, -0.05), 2);
        assert!(
            (q - DVec2::new(1.0, -0.1)).length() < 1e-12 && (n - DVec2::NEG_Y).length() < 1e-12
        );
        let wall = Shape::Box {
            min: DVec2::new(10.0, 0.0),
            max: DVec2::new(10.1, 0.0),
        };
        assert!(wall.contains(DVec2::new(10.02, 0.0), 1));
        assert_eq!(
            wall.nearest_exit(DVec2::new(10.02, 0.0), 1),
            (DVec2::new(10.0, 0.0), DVec2::NEG_X)
        );
    }
}
