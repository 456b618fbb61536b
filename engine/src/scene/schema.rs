//! What a scene file says. Every struct denies unknown fields, so a misspelt key is an
//! error at its line and column rather than a silently ignored setting.

use std::sync::Arc;

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::raster::Raster;
use crate::geometry::Shape;

/// The schema version this build reads.
pub const SCENE_VERSION: u32 = 1;

/// A complete simulation set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Schema version; must equal [`SCENE_VERSION`].
    pub version: u32,
    /// Name of the case; the default output folder is `runs/<name>/`.
    pub name: String,
    /// D: 1 (a channel, coordinates along x) or 2 (a plan view).
    pub dimension: usize,
    /// g (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Numerical parameters.
    pub numerics: NumericsSpec,
    /// Water at t = 0; where regions overlap, the first one wins.
    pub fluid: Vec<FluidRegion>,
    /// Walls filled with wall boundary particles (E8); fluid is not placed inside them.
    #[serde(default)]
    pub walls: Vec<Shape>,
    /// Walls that open during the run (dam gates): wall boundary particles too.
    #[serde(default)]
    pub gates: Vec<Gate>,
    /// Walls that move along a prescribed path (pistons, paddles): wall boundary
    /// particles too.
    #[serde(default)]
    pub moving_walls: Vec<MovingWall>,
    /// Edges where water enters or leaves through a buffer of particles.
    #[serde(default)]
    pub open_boundaries: Vec<super::OpenBoundary>,
    /// The bed: flat and frictionless unless given.
    #[serde(default)]
    pub bed: BedSpec,
    /// Simulated time to run (s).
    pub end_time: f64,
    /// What the run records.
    #[serde(default)]
    pub outputs: Outputs,
    /// Forcing beyond gravity and bed friction (method, E13), added to the
    /// accelerations in this order.
    #[serde(default)]
    pub source_terms: Vec<SourceTerm>,
    /// Adaptive resolution (method, E14): columns coarser than their target split. A
    /// scene without it runs no splitting.
    #[serde(default)]
    pub resolution: Option<Resolution>,
}

/// The target spacing of the columns and when a column splits to meet it (E14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Regions with their own target spacing; where they overlap, the first one wins.
    /// Elsewhere the target is `numerics.particle_spacing`.
    #[serde(default)]
    pub zones: Vec<ResolutionZone>,
    /// A column splits when its h exceeds this multiple of its target h0 (h_over_dx
    /// times the target spacing): thinning water (a dry front) and a zone finer than
    /// the column both split it. Its 2^D daughters have half its h. At least 1 (below,
    /// columns would split finer than their target); default 1.5.
    #[serde(default = "default_split_above")]
    pub split_above: f64,
    /// A column shallower than this (m) does not split: the thinning tip of a dry front
    /// stops refining there, rather than splitting down to ever lighter columns that
    /// outrun the front. Default 0: columns split at any depth.
    #[serde(default)]
    pub split_min_depth: f64,
    /// Where given, two neighbouring columns whose spacing is below this multiple of
    /// their target merge into one; below half `split_above`, so that neither a merged
    /// column nor a split one's daughters undo what was done. Columns beside walls,
    /// gates and open boundaries do not merge.
    #[serde(default)]
    pub merge_below: Option<f64>,
}

fn default_split_above() -> f64 {
    1.5
}

/// A region and its target spacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolutionZone {
    /// Where.
    pub region: Shape,
    /// The target spacing there (m).
    pub spacing: f64,
}

/// A source term: an acceleration added to every fluid column (E13). None writes
/// positions, velocities or densities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SourceTerm {
    /// The Coriolis acceleration on an f-plane, -f k x v: with f > 0 (the northern
    /// hemisphere) it turns the flow to the right. Give `f` (1/s) or `latitude`
    /// (degrees, f = 2 Omega sin(latitude)).
    Coriolis {
        /// The Coriolis parameter (1/s).
        #[serde(default)]
        f: Option<f64>,
        /// The latitude (degrees north).
        #[serde(default)]
        latitude: Option<f64>,
    },
    /// Linear drag -k v (Sampson's), k in 1/s.
    LinearFriction {
        /// The drag rate (1/s).
        k: f64,
    },
    /// Wind stress on the surface, tau = rho_air C_d |U10| U10, as the acceleration
    /// tau / (rho_w d), faded below `fade_depth` (E13). U10, the wind at 10 m, is a
    /// series per component (Table or File, as the open boundaries read them), uniform
    /// in space.
    WindStress {
        /// U10 along x (m/s) in time.
        x: super::Series,
        /// U10 along y (m/s) in time.
        y: super::Series,
        /// The drag coefficient: Wu's law (default) or a constant.
        #[serde(default)]
        drag: WindDrag,
        /// rho_air (kg/m^3).
        #[serde(default = "default_air_density")]
        air_density: f64,
        /// Below this depth the stress fades linearly to nothing (m).
        #[serde(default = "default_fade_depth")]
        fade_depth: f64,
    },
    /// The atmosphere's pressure on the surface, as the acceleration -grad(p_a) / rho_w
    /// (E13): a uniform gradient, a moving Gaussian low, or both.
    AtmosphericPressure {
        /// A uniform grad(p_a) (Pa/m).
        #[serde(default)]
        gradient: Option<DVec2>,
        /// A low p_a = -depth exp(-r^2 / radius^2) about a centre that moves along a path.
        #[serde(default)]
        low: Option<PressureLow>,
    },
    /// An absorbing zone, -sigma(x) v: sigma rises smoothly (smoothstep) from 0 on the
    /// line through `from` across `from` -> `to` to `rate` on the line through `to`, and
    /// stays `rate` beyond it (towards walls that stand in for open sea).
    Damping {
        /// Where the zone starts (m).
        from: DVec2,
        /// Where it reaches its full rate (m).
        to: DVec2,
        /// sigma at and beyond `to` (1/s).
        rate: f64,
    },
    /// A term of a program's own, registered under `name`
    /// (`swesph::source_terms::CustomTerms`); `params` is handed to it as written,
    /// for it to read as its own parameters (`examples/vegetation.rs`).
    Custom {
        /// The name the program registered it under.
        name: String,
        /// Its parameters, any RON value: `(drag: 1.0, band: (6.5, 8.5))`.
        #[serde(default = "no_params")]
        params: ron::Value,
    },
}

fn no_params() -> ron::Value {
    ron::Value::Unit
}

impl std::fmt::Display for SourceTerm {
    /// The term with its parameters, as `swesph info` lists it.
    fn fmt(&self, out: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = crate::geometry::format_point;
        match *self {
            SourceTerm::Custom {
                ref name,
                ref params,
            } => {
                let params = ron::to_string(params).map_err(|_| std::fmt::Error)?;
                write!(out, "Custom \"{name}\" {params}")
            }
            SourceTerm::Coriolis { f: Some(f), .. } => write!(out, "Coriolis (f = {f} 1/s)"),
            SourceTerm::Coriolis { latitude, .. } => {
                let f = coriolis_parameter(None, latitude);
                let lat = latitude.unwrap_or(0.0);
                write!(out, "Coriolis (latitude {lat} degrees, f = {f:.4e} 1/s)")
            }
            SourceTerm::LinearFriction { k } => write!(out, "LinearFriction (k = {k} 1/s)"),
            SourceTerm::WindStress { drag, .. } => match drag {
                WindDrag::Wu => write!(out, "WindStress (C_d by Wu 1982)"),
                WindDrag::Constant(c) => write!(out, "WindStress (C_d = {c})"),
            },
            SourceTerm::AtmosphericPressure { gradient, ref low } => {
                let mut parts = Vec::new();
                if let Some(g) = gradient {
                    parts.push(format!("gradient {} Pa/m", at(g)));
                }
                if let Some(low) = low {
                    parts.push(format!(
                        "a low of {} Pa, radius {} m",
                        low.depth, low.radius
                    ));
                }
                write!(out, "AtmosphericPressure ({})", parts.join(", "))
            }
            SourceTerm::Damping { from, to, rate } => {
                write!(out, "Damping ({} to {}, rate {rate} 1/s)", at(from), at(to))
            }
        }
    }
}

/// A moving Gaussian low of the atmospheric pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureLow {
    /// Where its centre is in time: points (t, (x, y)), straight between them, held
    /// before the first and after the last (m).
    pub path: Path,
    /// Its e-folding radius R (m).
    pub radius: f64,
    /// How far the pressure falls at its centre, Delta p (Pa).
    pub depth: f64,
}

impl PressureLow {
    /// grad(p_a) at x and time t (Pa/m): 2 Delta p (x - c) / R^2 exp(-|x - c|^2 / R^2).
    pub fn gradient(&self, x: DVec2, t: f64) -> DVec2 {
        let r = x - self.path.at(t).0;
        let r2 = self.radius * self.radius;
        2.0 * self.depth / r2 * (-r.length_squared() / r2).exp() * r
    }
}

/// The wind's drag coefficient C_d.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub enum WindDrag {
    /// Wu (1982): C_d = (0.8 + 0.065 |U10|) 1e-3, |U10| in m/s.
    #[default]
    Wu,
    /// A constant C_d.
    Constant(f64),
}

impl WindDrag {
    /// C_d at a wind speed of `speed` (m/s).
    pub fn at(&self, speed: f64) -> f64 {
        match *self {
            WindDrag::Wu => (0.8 + 0.065 * speed) * 1e-3,
            WindDrag::Constant(c) => c,
        }
    }
}

fn default_air_density() -> f64 {
    1.225
}

fn default_fade_depth() -> f64 {
    0.01
}

/// The Earth's rotation rate (rad/s), for `Coriolis(latitude: ...)`.
pub const EARTH_ROTATION: f64 = 7.2921e-5;

/// The Coriolis parameter of `Coriolis(f: ...)` or `Coriolis(latitude: ...)` (1/s):
/// f as given, else 2 Omega sin(latitude).
pub fn coriolis_parameter(f: Option<f64>, latitude: Option<f64>) -> f64 {
    f.unwrap_or_else(|| 2.0 * EARTH_ROTATION * latitude.unwrap_or(0.0).to_radians().sin())
}

impl SourceTerm {
    /// The term's name, as a scene writes it (a custom term's, as registered).
    pub fn name(&self) -> &str {
        match self {
            SourceTerm::Custom { name, .. } => name,
            SourceTerm::Coriolis { .. } => "Coriolis",
            SourceTerm::LinearFriction { .. } => "LinearFriction",
            SourceTerm::WindStress { .. } => "WindStress",
            SourceTerm::AtmosphericPressure { .. } => "AtmosphericPressure",
            SourceTerm::Damping { .. } => "Damping",
        }
    }
}

impl Scene {
    /// Every wall piece in one order, the order of the wall geometry and of the wall
    /// particles' pieces: the fixed walls, the moving walls, then the gates. The flag
    /// says whether the piece can move or be removed.
    pub fn wall_pieces(&self) -> Vec<(&Shape, bool)> {
        (self.walls.iter().map(|w| (w, false)))
            .chain(self.moving_walls.iter().map(|w| (&w.shape, true)))
            .chain(self.gates.iter().map(|g| (&g.shape, true)))
            .collect()
    }

    /// Index of the first gate among [`Scene::wall_pieces`].
    pub fn first_gate_piece(&self) -> usize {
        self.walls.len() + self.moving_walls.len()
    }
}

fn default_gravity() -> f64 {
    9.81
}

/// Numerical parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Lattice spacing dx of the initial particles and the walls (m).
    pub particle_spacing: f64,
    /// h0 / dx.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// Courant number C (E9).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Relative tolerance of the Newton-Raphson density solve (E2-E3).
    #[serde(default = "default_newton_tolerance")]
    pub newton_tolerance: f64,
    /// Iteration cap of that solve.
    #[serde(default = "default_newton_max_iterations")]
    pub newton_max_iterations: u32,
    /// Cap of h / h0 at thin dry fronts.
    #[serde(default = "default_max_h_ratio")]
    pub max_h_ratio: f64,
    /// Speed (m/s) beyond which the run stops as unstable; default 20 times the largest
    /// initial wave speed sqrt(g d) + |v|.
    #[serde(default)]
    pub max_speed: Option<f64>,
}

fn default_h_over_dx() -> f64 {
    1.2
}
fn default_cfl() -> f64 {
    0.2
}
fn default_newton_tolerance() -> f64 {
    1e-3
}
fn default_newton_max_iterations() -> u32 {
    10
}
fn default_max_h_ratio() -> f64 {
    100.0
}

/// A region of water with a uniform velocity, given by its depth or by its water level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidRegion {
    /// Where the water is.
    pub shape: Shape,
    /// Water depth d above the bed (m); or give `level`.
    #[serde(default)]
    pub depth: Option<f64>,
    /// Water surface elevation (m): the region is filled where the bed lies below it,
    /// with depth level + surface_slope . x - b(x) (a lake, a reservoir, the sea).
    #[serde(default)]
    pub level: Option<f64>,
    /// Gradient of a planar water surface (with `level`); default horizontal.
    #[serde(default)]
    pub surface_slope: Option<DVec2>,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: DVec2,
    /// A wave on the region's water at t = 0: it raises the surface by eta and adds its
    /// velocity.
    #[serde(default)]
    pub wave: Option<Wave>,
    /// Particle spacing of this region (m); default `numerics.particle_spacing`. A thin
    /// layer beside a deep one (a wet dam break at a large depth ratio) is better
    /// resolved with a coarser spacing: its particles then weigh more, and a shock does
    /// not squeeze them into a tiny h and time step.
    #[serde(default)]
    pub spacing: Option<f64>,
}

/// An initial wave on a fluid region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Wave {
    /// A solitary wave of height H on still water of depth d (Synolakis 1987; the NTHMP
    /// benchmarks BP1 and BP4): eta = H sech^2(gamma s / d), gamma = sqrt(3 H / (4 d)),
    /// and velocity sqrt(g / d) eta along `heading`. s is the distance from the crest
    /// along the heading, which is in degrees anticlockwise from +x (180: towards -x;
    /// in 1-D only 0 or 180).
    Solitary {
        /// H (m).
        height: f64,
        /// d (m).
        depth: f64,
        /// Where the crest is at t = 0 (m).
        crest: DVec2,
        /// Direction of travel (degrees anticlockwise from +x).
        heading: f64,
    },
    /// Any long-crested wave from a table: `points` are (s, eta, u), with s the distance
    /// (m) from `origin` along `heading` (degrees, as above), in increasing order; eta
    /// (m) and the velocity u (m/s, along the heading) are linear between them and zero
    /// outside them.
    Profile {
        /// Where s = 0 (m).
        origin: DVec2,
        /// Direction of travel (degrees anticlockwise from +x).
        heading: f64,
        /// (s, eta, u): distance (m), surface (m), velocity (m/s).
        points: Vec<(f64, f64, f64)>,
    },
}

impl Wave {
    /// The heading and origin of the wave.
    fn frame(&self) -> (f64, DVec2) {
        match self {
            Wave::Solitary { heading, crest, .. } => (*heading, *crest),
            Wave::Profile {
                heading, origin, ..
            } => (*heading, *origin),
        }
    }

    /// The surface rise eta (m) and the velocity (m/s) of the wave at p.
    pub fn at(&self, p: DVec2, gravity: f64, dimension: usize) -> (f64, DVec2) {
        let (heading, origin) = self.frame();
        // In 1-D along x exactly: a y component of 1e-16 from the cosine of 180 degrees
        // grew into a sideways instability of the 1-D columns.
        let (direction, offset) = if dimension == 1 {
            let along = DVec2::new(heading.to_radians().cos().signum(), 0.0);
            (along, DVec2::new(p.x - origin.x, 0.0))
        } else {
            (DVec2::from_angle(heading.to_radians()), p - origin)
        };
        let s = offset.dot(direction);
        match self {
            &Wave::Solitary { height, depth, .. } => {
                let gamma = (0.75 * height / depth).sqrt();
                let sech = 1.0 / (gamma * s / depth).cosh();
                let eta = height * sech * sech;
                (eta, (gravity / depth).sqrt() * eta * direction)
            }
            Wave::Profile { points, .. } => {
                let (first, last) = (points[0], points[points.len() - 1]);
                if s < first.0 || s > last.0 {
                    return (0.0, DVec2::ZERO);
                }
                let i = points
                    .partition_point(|q| q.0 <= s)
                    .clamp(1, points.len() - 1);
                let (a, b) = (points[i - 1], points[i]);
                let w = if b.0 > a.0 {
                    (s - a.0) / (b.0 - a.0)
                } else {
                    1.0
                };
                let (eta, u) = (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2));
                (eta, u * direction)
            }
        }
    }
}

impl FluidRegion {
    /// The depth of this region at p over a bed of elevation b there.
    pub fn depth_at(&self, p: DVec2, b: f64) -> f64 {
        match (self.depth, self.level) {
            (Some(d), _) => d,
            (None, Some(level)) => level + self.surface_slope.unwrap_or_default().dot(p) - b,
            (None, None) => 0.0,
        }
    }
}

/// The bed (E6, E7): its elevation, its roughness and the bed term of the momentum
/// equation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSpec {
    /// b(x); flat by default.
    #[serde(default)]
    pub elevation: Elevation,
    /// Manning's n (s/m^(1/3)); no friction when absent.
    #[serde(default)]
    pub manning: Option<Roughness>,
    /// The bed-slope term of E5.
    #[serde(default)]
    pub model: BedModel,
    /// Spacing of the bed particles (m). Default: the particle spacing for an analytic
    /// bed, one bed particle per cell for a raster; given for a raster, the raster is
    /// resampled (bilinearly) at it, so that the columns see the bed at about their own
    /// resolution.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// The region the bed particles cover; default the box around the fluid regions and
    /// walls, widened by the bed's kernel support. A particle that leaves it stops the run.
    #[serde(default)]
    pub extent: Option<Extent>,
}

impl BedSpec {
    /// Whether the bed needs bed particles: a non-flat bed or a roughness map.
    pub fn has_particles(&self) -> bool {
        self.elevation != Elevation::Flat || matches!(self.manning, Some(Roughness::Raster { .. }))
    }
}

/// An axis-aligned rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extent {
    /// Smallest x and y (m).
    pub min: DVec2,
    /// Largest x and y (m).
    pub max: DVec2,
}

/// Bed elevation b(x).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub enum Elevation {
    /// b = 0.
    #[default]
    Flat,
    /// The sum of analytic shapes.
    Shapes(Vec<BedShape>),
    /// A grid file, its path relative to the scene file.
    Raster {
        /// The file.
        file: String,
        /// ESRI ASCII or XYZ.
        #[serde(default)]
        format: RasterFormat,
        /// The file holds depths below the datum, positive down (as bathymetry often
        /// does): b = -value.
        #[serde(default)]
        positive_down: bool,
        /// The raster, read when the scene is loaded.
        #[serde(skip)]
        grid: Option<Arc<Raster>>,
    },
}

/// How a grid file is laid out.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RasterFormat {
    /// ESRI ASCII (`.asc`).
    #[default]
    EsriAscii,
    /// Rows of `x y z` (spaces, tabs or commas) covering a regular grid with one spacing
    /// in x and y, in any order, after at most one header line.
    Xyz,
}

/// Manning's n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Roughness {
    /// One n everywhere.
    Uniform(f64),
    /// An ESRI ASCII grid of n, its path relative to the scene file.
    Raster {
        /// The file.
        file: String,
        /// The raster, read when the scene is loaded.
        #[serde(skip)]
        grid: Option<Arc<Raster>>,
    },
}

/// How the momentum equation sees the bed slope (E5).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BedModel {
    /// The classical shallow-water bed term -g grad b, the system that analytic
    /// benchmarks (Thacker, SWASHES) solve.
    #[default]
    Classical,
    /// E5 of Rodriguez-Paz & Bonet: the column follows the bed, with the
    /// 1 + |grad b|^2 denominator and the curvature term. It differs from the classical
    /// term on steep beds.
    FollowingBed,
}

/// An analytic bed shape; shapes are summed. In 1-D, r = |x - centre.x|.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum BedShape {
    /// b = elevation + slope . x.
    Plane {
        /// b at x = 0 (m).
        elevation: f64,
        /// grad b.
        slope: DVec2,
    },
    /// b = height (1 - r^2 / radius^2) for r < radius.
    ParabolicBump {
        /// Centre (m).
        centre: DVec2,
        /// Radius (m).
        radius: f64,
        /// Height at the centre (m).
        height: f64,
    },
    /// b = height exp(-r^2 / (2 width^2)).
    GaussianBump {
        /// Centre (m).
        centre: DVec2,
        /// Width (m).
        width: f64,
        /// Height at the centre (m).
        height: f64,
    },
    /// b = depth (r^2 / radius^2 - 1): Thacker's paraboloid, -depth at the centre and
    /// zero at r = radius.
    Bowl {
        /// Centre (m).
        centre: DVec2,
        /// Radius of the zero contour (m).
        radius: f64,
        /// Depth at the centre (m).
        depth: f64,
    },
    /// b = height (1 - r / radius) for r < radius; a negative height is a V-shaped
    /// valley.
    Cone {
        /// Centre (m).
        centre: DVec2,
        /// Radius (m).
        radius: f64,
        /// Height at the centre (m).
        height: f64,
    },
    /// A channel's cross-section extruded along its axis: `profile` is
    /// [(across, elevation)] with `across` increasing, linear between points and held
    /// beyond the ends. The axis runs along x, turned by `angle` degrees
    /// anticlockwise; across is measured to its left (y when the angle is 0).
    CrossSection {
        /// (across, elevation) points (m).
        profile: Vec<DVec2>,
        /// Turn of the axis from +x (degrees).
        #[serde(default)]
        angle: f64,
    },
}

/// The piecewise-linear function through `points` (x increasing) at x, held beyond the
/// ends.
fn piecewise_linear(points: &[DVec2], x: f64) -> f64 {
    let i = points.partition_point(|q| q.x <= x);
    if i == 0 {
        return points[0].y;
    }
    if i == points.len() {
        return points[i - 1].y;
    }
    let (a, b) = (points[i - 1], points[i]);
    a.y + (x - a.x) * (b.y - a.y) / (b.x - a.x)
}

impl BedShape {
    /// b at p in D dimensions.
    pub fn elevation(&self, p: DVec2, dimension: usize) -> f64 {
        let r2 = |centre: DVec2| {
            let d = p - centre;
            if dimension == 1 {
                d.x * d.x
            } else {
                d.length_squared()
            }
        };
        match *self {
            BedShape::CrossSection { ref profile, angle } => {
                let (sin, cos) = angle.to_radians().sin_cos();
                let y = if dimension == 1 { 0.0 } else { p.y };
                piecewise_linear(profile, -sin * p.x + cos * y)
            }
            BedShape::Plane { elevation, slope } => {
                elevation + slope.x * p.x + if dimension == 1 { 0.0 } else { slope.y * p.y }
            }
            BedShape::ParabolicBump {
                centre,
                radius,
                height,
            } => height * (1.0 - r2(centre) / (radius * radius)).max(0.0),
            BedShape::GaussianBump {
                centre,
                width,
                height,
            } => height * (-r2(centre) / (2.0 * width * width)).exp(),
            BedShape::Bowl {
                centre,
                radius,
                depth,
            } => depth * (r2(centre) / (radius * radius) - 1.0),
            BedShape::Cone {
                centre,
                radius,
                height,
            } => height * (1.0 - r2(centre).sqrt() / radius).max(0.0),
        }
    }
}

/// A wall that opens at `opens_at`: removed at once, or, with a `slide`, moved by
/// that displacement at uniform speed over `duration` seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gate {
    /// Where the gate is.
    pub shape: Shape,
    /// Time the gate starts to open (s).
    pub opens_at: f64,
    /// Displacement of the open gate (m); none: the gate is removed at `opens_at`.
    #[serde(default)]
    pub slide: Option<DVec2>,
    /// Time the slide takes (s).
    #[serde(default)]
    pub duration: f64,
}

impl Gate {
    /// The gate's path, if it slides: at rest until `opens_at`, then at uniform speed.
    pub fn path(&self) -> Option<Path> {
        let slide = self.slide?;
        Some(Path(vec![
            (self.opens_at, DVec2::ZERO),
            (self.opens_at + self.duration, slide),
        ]))
    }
}

/// A wall moved along a prescribed path: a piston wavemaker, a paddle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingWall {
    /// Where the wall is at rest.
    pub shape: Shape,
    /// Its displacement in time.
    pub path: Path,
}

/// A displacement from where a wall was spawned, as a time series `[(t, (dx, dy))]` (s,
/// m) with times in order: linear between the points, held before the first and after
/// the last. Two equal times make a jump.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Path(pub Vec<(f64, DVec2)>);

impl Path {
    /// Displacement and velocity at time t.
    pub fn at(&self, t: f64) -> (DVec2, DVec2) {
        let points = &self.0;
        let (first, last) = (points[0], points[points.len() - 1]);
        if t <= first.0 {
            return (first.1, DVec2::ZERO);
        }
        if t >= last.0 {
            return (last.1, DVec2::ZERO);
        }
        let i = points.partition_point(|&(ti, _)| ti <= t);
        let ((t0, d0), (t1, d1)) = (points[i - 1], points[i]);
        let velocity = (d1 - d0) / (t1 - t0);
        (d0 + (t - t0) * velocity, velocity)
    }
}

/// What a run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Interval of particle frames (s); 0 means the first and last frame only.
    #[serde(default)]
    pub frame_interval: f64,
    /// Interval of gauge samples (s); default the frame interval.
    #[serde(default)]
    pub gauge_interval: Option<f64>,
    /// Point gauges of depth and velocity.
    #[serde(default)]
    pub gauges: Vec<Gauge>,
    /// Line gauges (transects) of depth, water surface and velocity, sampled with the
    /// point gauges.
    #[serde(default)]
    pub lines: Vec<LineGauge>,
    /// Interval of keyframes, the full state that `swesph resume` continues from (s);
    /// none: a keyframe at the end (or at a stop by a signal) only.
    #[serde(default)]
    pub keyframe_interval: Option<f64>,
    /// Wall-clock seconds between checkpoints: keyframes taken whatever the simulated
    /// time, so that a run killed outright (SIGKILL, a crash) resumes losing at most
    /// this much of its computing; default [`DEFAULT_CHECKPOINT_EVERY`].
    #[serde(default)]
    pub checkpoint_every: Option<f64>,
    /// Run-up zones: the highest bed elevation that water reaches inside each, over every
    /// step of the run, with where and when (in `summary.json`).
    #[serde(default)]
    pub runup: Vec<RunupZone>,
    /// Run-up lines: the wet/dry edge along each line (the furthest column from its
    /// seaward end) at every gauge time into `runup_lines.csv`, and the furthest reach of
    /// the run in `summary.json`.
    #[serde(default)]
    pub runup_lines: Vec<RunupLine>,
    /// Flood maps, each taken over the run (after every step, or every
    /// `map_settings.interval`) and written as a GeoTIFF (`max_depth.tif`, ...) on the
    /// map grid of `map_settings`.
    #[serde(default)]
    pub maps: Vec<MapField>,
    /// The map grid, the depth that counts as flooded, and the formats.
    #[serde(default)]
    pub map_settings: MapSettings,
    /// What each particle frame records of every column besides x and y; default
    /// [`FrameField::DEFAULT`], what swesph's exports read.
    #[serde(default = "default_frame_fields")]
    pub fields: Vec<FrameField>,
    /// The frames' number format: F32 (default; 4 bytes a value) or F64 (every bit).
    /// Keyframes are always exact.
    #[serde(default)]
    pub precision: Precision,
}

fn default_frame_fields() -> Vec<FrameField> {
    FrameField::DEFAULT.to_vec()
}

/// A quantity a particle frame can record for each column (x and y always).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum FrameField {
    /// Depth d (m).
    Depth,
    /// Velocity, x and y (m/s).
    Velocity,
    /// Smoothing length h (m).
    H,
    /// Mass (kg).
    Mass,
    /// Bed elevation under the column (m).
    Bed,
    /// Water surface, bed plus depth (m): the height Foxglove's 3D panel draws.
    Surface,
    /// Speed |v| (m/s), for colouring in Foxglove.
    Speed,
}

impl FrameField {
    /// What the frames record unless the scene says otherwise: all that swesph's exports
    /// and interpolation (E12) read.
    pub const DEFAULT: [FrameField; 5] = [
        FrameField::Depth,
        FrameField::Velocity,
        FrameField::H,
        FrameField::Mass,
        FrameField::Bed,
    ];
}

/// The number format of the particle frames.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Precision {
    /// 4-byte floats, positions from the domain's lower corner.
    #[default]
    F32,
    /// 8-byte floats, every bit of the run.
    F64,
}

/// A flood map: what each cell of the map grid keeps over a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MapField {
    /// The greatest depth (m).
    MaxDepth,
    /// The greatest speed (m/s).
    MaxSpeed,
    /// The greatest product of depth and speed, the hazard rating's input (m^2/s).
    MaxHazard,
    /// The highest water surface, bed plus depth (m).
    MaxSurface,
    /// When the depth first reached `map_settings.wet_depth` (s).
    ArrivalTime,
    /// How long the depth stood at `map_settings.wet_depth` or more (s).
    Duration,
}

impl MapField {
    /// Every map, in the order they are listed.
    pub const ALL: [MapField; 6] = [
        MapField::MaxDepth,
        MapField::MaxSpeed,
        MapField::MaxHazard,
        MapField::MaxSurface,
        MapField::ArrivalTime,
        MapField::Duration,
    ];

    /// The map's file name, without its extension.
    pub fn file_stem(self) -> &'static str {
        match self {
            MapField::MaxDepth => "max_depth",
            MapField::MaxSpeed => "max_speed",
            MapField::MaxHazard => "max_hazard",
            MapField::MaxSurface => "max_surface",
            MapField::ArrivalTime => "arrival_time",
            MapField::Duration => "duration",
        }
    }
}

/// How the flood maps are made and written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSettings {
    /// The depth from which a cell counts as flooded for `ArrivalTime` and `Duration` (m).
    #[serde(default = "default_wet_depth")]
    pub wet_depth: f64,
    /// The grid; default the bed raster's own (origin, cell size, extent and coordinate
    /// system), else the box of the fluid and walls at the particle spacing.
    #[serde(default)]
    pub grid: Option<MapGrid>,
    /// Also write each map as an ESRI ASCII grid (`.asc`), with a `.prj` where the
    /// coordinate system is known.
    #[serde(default)]
    pub esri_ascii: bool,
    /// The simulated time between the maps' looks at the fluid (s): each looks at the
    /// end of the first step at least this long after its last look, and at the end of
    /// the run. Default: after every step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<f64>,
}

fn default_wet_depth() -> f64 {
    0.01
}

impl Default for MapSettings {
    fn default() -> Self {
        Self {
            wet_depth: default_wet_depth(),
            grid: None,
            esri_ascii: false,
            interval: None,
        }
    }
}

/// A map grid of square cells whose edges start at `min` and reach `max` or just past it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapGrid {
    /// South-west corner (m).
    pub min: DVec2,
    /// North-east corner (m).
    pub max: DVec2,
    /// Cell size (m).
    pub cell: f64,
}

/// A named region over which the maximum run-up is taken: a beach, a valley.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunupZone {
    /// The zone's name.
    pub name: String,
    /// Its region.
    pub region: Shape,
}

/// A line from the sea (`from`) inland (`to`) and the corridor round it, `width` (m) to
/// either side (default the particle spacing), in which the wet/dry edge is sought.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunupLine {
    /// The line's name.
    pub name: String,
    /// Its seaward end (m).
    pub from: DVec2,
    /// Its landward end (m).
    pub to: DVec2,
    /// Half-width of its corridor (m).
    #[serde(default)]
    pub width: Option<f64>,
}

/// Wall-clock seconds between checkpoints where a scene names none.
pub const DEFAULT_CHECKPOINT_EVERY: f64 = 300.0;

impl Default for Outputs {
    fn default() -> Self {
        Self {
            frame_interval: 0.0,
            gauge_interval: None,
            gauges: Vec::new(),
            lines: Vec::new(),
            keyframe_interval: None,
            checkpoint_every: None,
            runup: Vec::new(),
            runup_lines: Vec::new(),
            maps: Vec::new(),
            map_settings: MapSettings::default(),
            fields: default_frame_fields(),
            precision: Precision::default(),
        }
    }
}

/// A named point where depth and velocity are sampled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gauge {
    /// The gauge's name.
    pub name: String,
    /// Where it is (m).
    pub position: DVec2,
}

/// A named transect from `from` to `to`, sampled at `points` evenly spaced points (both
/// ends included): water-surface profiles, run-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineGauge {
    /// The line's name.
    pub name: String,
    /// Its start (m).
    pub from: DVec2,
    /// Its end (m).
    pub to: DVec2,
    /// Points along it.
    pub points: usize,
}

impl LineGauge {
    /// The sample points, from `from` to `to`.
    pub fn positions(&self) -> impl Iterator<Item = DVec2> + '_ {
        let last = (self.points - 1) as f64;
        (0..self.points).map(move |i| self.from.lerp(self.to, i as f64 / last))
    }
}

impl Outputs {
    /// Whether any gauge, point, line or run-up line, is to be sampled.
    pub fn has_gauges(&self) -> bool {
        !self.gauges.is_empty() || !self.lines.is_empty() || !self.runup_lines.is_empty()
    }
}
