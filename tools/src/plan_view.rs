//! `swesph replay --png`: a frame of a run as a picture. In 2-D, a plan view: the depth
//! (or the speed) as a field, E12 at every pixel with the dry ones left blank, over the
//! bed as shaded relief; or every column as a dot coloured by its depth. The walls grey,
//! the gauges as labelled crosses, a colour bar and the time. In 1-D, the water surface
//! and the bed along the channel. A sequence of frames (`--frames`, `--gif`) shares one
//! [`View`] and one [`Style`], so that its pictures line up.

use std::sync::OnceLock;

use anyhow::Result;
use glam::DVec2;
use plotters::prelude::*;
use swesph::interpolate::{PointGrid, WET_VOLUME};
use swesph_engine::kernel::Wendland;
use swesph_engine::record::ParticleFrame;
use swesph_engine::resources::Physics;
use swesph_engine::scene::{Elevation, Scene, bed_elevation_at};

use crate::plot::{FONT, Image, Panel, Series, panels, render};

/// Width of the plan's drawing area (pixels); the height follows the domain's shape.
const PLAN_WIDTH: f64 = 1500.0;
const PLAN_HEIGHT_MAX: f64 = 900.0;

/// What pictures of a run span. In 2-D: the plan's corners and the top of the depth
/// scale. In 1-D: corners in (x, elevation).
#[derive(Debug, Clone, Copy)]
pub struct View {
    lo: DVec2,
    hi: DVec2,
    top: f64,
    fastest: f64,
}

fn dimension(scene: Option<&Scene>) -> usize {
    scene.map_or(2, |s| s.dimension)
}

impl View {
    /// The view that holds every particle of `frames` and every wall, or only those in
    /// the x window `x_range` (which it then spans).
    pub fn of<'a>(
        frames: impl IntoIterator<Item = &'a ParticleFrame>,
        scene: Option<&Scene>,
        x_range: Option<(f64, f64)>,
    ) -> Self {
        let (x_min, x_max) = x_range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let mut view = View {
            lo: DVec2::splat(f64::INFINITY),
            hi: DVec2::splat(f64::NEG_INFINITY),
            top: 1e-6,
            fastest: 1e-6,
        };
        let mut take = |p: DVec2| {
            if p.x >= x_min && p.x <= x_max {
                view.lo = view.lo.min(p);
                view.hi = view.hi.max(p);
            }
        };
        let one_d = dimension(scene) == 1;
        for f in frames {
            for i in 0..f.x.len() {
                if one_d {
                    take(DVec2::new(f.x[i], f.depth[i] + f.bed[i]));
                    take(DVec2::new(f.x[i], f.bed[i].min(0.0)));
                } else {
                    take(DVec2::new(f.x[i], f.y[i]));
                }
            }
            view.top = f.depth.iter().copied().fold(view.top, f64::max);
            let speeds = f.vx.iter().zip(&f.vy).map(|(u, v)| u.hypot(*v));
            view.fastest = speeds.fold(view.fastest, f64::max);
        }
        if !one_d {
            walls_of(scene).into_iter().flatten().for_each(take);
        }
        if let Some((a, b)) = x_range {
            (view.lo.x, view.hi.x) = (a, b);
        }
        view
    }

    /// The view with its y (elevation in 1-D) spanning [a, b], when given.
    pub fn with_y_range(mut self, y_range: Option<(f64, f64)>) -> Self {
        if let Some((a, b)) = y_range {
            (self.lo.y, self.hi.y) = (a, b);
        }
        self
    }

    /// The view widened to hold `points` too (x, elevation in 1-D).
    pub fn including(mut self, points: &[(f64, f64)]) -> Self {
        for &(_, y) in points
            .iter()
            .filter(|p| p.0 >= self.lo.x && p.0 <= self.hi.x)
        {
            self.lo.y = self.lo.y.min(y);
            self.hi.y = self.hi.y.max(y);
        }
        self
    }
}

/// What a plan view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Show {
    /// The depth as a field over the bed's shaded relief.
    Depth,
    /// The speed as a field over the bed's shaded relief.
    Speed,
    /// Every column as a dot coloured by its depth.
    Dots,
}

/// How a sequence of plan views is drawn: what it shows, and the bed's relief, shaded
/// once for the whole sequence (the pixels are the same in each picture).
pub struct Style {
    show: Show,
    /// The scene with its rasters, where they load: the bed the relief is shaded from.
    bed: Option<Scene>,
    relief: OnceLock<Option<Vec<u8>>>,
}

impl Style {
    /// Showing `show`, the relief of `bed`'s bed under it.
    pub fn new(show: Show, bed: Option<Scene>) -> Self {
        Self {
            show,
            bed,
            relief: OnceLock::new(),
        }
    }

    /// The grey of each point of `grid` (row-major from the south-west): the bed lit from
    /// the north-west at 45 degrees; None on a flat bed or one that does not load.
    fn relief(&self, grid: &PointGrid) -> Option<&[u8]> {
        let shaded = || {
            let scene = self.bed.as_ref()?;
            if matches!(scene.bed.elevation, Elevation::Flat) {
                return None;
            }
            let (nx, ny) = (grid.ncols, grid.nrows);
            let mut z = Vec::with_capacity(nx * ny);
            for row in 0..ny {
                for col in 0..nx {
                    z.push(bed_elevation_at(scene, grid.point(col, row)).ok()?);
                }
            }
            Some(hillshade(&z, nx, ny, grid.cell))
        };
        self.relief.get_or_init(shaded).as_deref()
    }
}

/// Lambertian shading of the elevations `z` (nx by ny, row-major from the south-west,
/// `cell` apart): light from azimuth 315 degrees (north-west) at 45 degrees altitude,
/// slopes by central differences; grey levels 60 to 250.
fn hillshade(z: &[f64], nx: usize, ny: usize, cell: f64) -> Vec<u8> {
    let at = |c: usize, r: usize| z[r * nx + c];
    let (azimuth, altitude) = (315f64.to_radians(), 45f64.to_radians());
    let light = glam::DVec3::new(
        altitude.cos() * azimuth.sin(),
        altitude.cos() * azimuth.cos(),
        altitude.sin(),
    );
    let mut grey = Vec::with_capacity(nx * ny);
    for r in 0..ny {
        for c in 0..nx {
            let (c0, c1) = (c.saturating_sub(1), (c + 1).min(nx - 1));
            let (r0, r1) = (r.saturating_sub(1), (r + 1).min(ny - 1));
            let dzdx = (at(c1, r) - at(c0, r)) / (cell * (c1 - c0).max(1) as f64);
            let dzdy = (at(c, r1) - at(c, r0)) / (cell * (r1 - r0).max(1) as f64);
            let normal = glam::DVec3::new(-dzdx, -dzdy, 1.0).normalize();
            grey.push((60.0 + 190.0 * normal.dot(light).max(0.0)) as u8);
        }
    }
    grey
}

/// The frame drawn in `view` as `style` says; `scene` (the log's own) supplies walls and
/// gauges. In 1-D, `measured` (x, surface elevation) is drawn over the simulated
/// surface.
pub fn frame_image(
    frame: &ParticleFrame,
    scene: Option<&Scene>,
    view: &View,
    style: &Style,
    measured: &[(f64, f64)],
) -> Result<Image> {
    match dimension(scene) {
        1 => profile(frame, scene, view, measured),
        _ => plan(frame, scene, view, style),
    }
}

fn walls_of(scene: Option<&Scene>) -> Vec<Vec<DVec2>> {
    (scene.into_iter())
        .flat_map(|s| {
            s.wall_pieces()
                .into_iter()
                .map(|(shape, _)| shape.outlines())
        })
        .flatten()
        .collect()
}

/// E12 of `frame` at the centre of every pixel of a plotting area `pixels` wide and
/// high over `lo`..`hi`: the grid, and at each point the volume fraction and the depth
/// or speed.
fn field(
    frame: &ParticleFrame,
    dimension: usize,
    (lo, hi): (DVec2, DVec2),
    pixels: (u32, u32),
    show: Show,
) -> (PointGrid, Vec<(f64, f64)>) {
    // No coarser than a pixel along either axis, so that no pixel is missed.
    let size = hi - lo;
    let cell = (size.x / pixels.0.max(1) as f64).min(size.y / pixels.1.max(1) as f64);
    let grid = PointGrid {
        ncols: (size.x / cell).floor().max(1.0) as usize,
        nrows: (size.y / cell).floor().max(1.0) as usize,
        origin: lo + DVec2::splat(0.5 * cell),
        cell,
    };
    let (w, h) = (grid.ncols, grid.nrows);
    let kernel = Wendland::new(dimension);
    let rho_w = Physics::new(dimension, 9.81).water_density;
    let mut values = vec![(0.0, 0.0); w * h];
    grid.sums(frame, &kernel, rho_w, &mut values, |v, sum| {
        let at = sum.sample();
        let value = match show {
            Show::Speed => at.velocity.length(),
            _ => at.depth,
        };
        *v = (sum.volume, value);
    });
    (grid, values)
}

/// The chart of a plan: x and y in metres.
pub type PlanChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Pixels per metre of a plan of `lo`..`hi`: at most PLAN_WIDTH wide and PLAN_HEIGHT_MAX
/// high.
pub fn plan_scale(lo: DVec2, hi: DVec2) -> f64 {
    let size = (hi - lo).max(DVec2::splat(1e-6));
    (PLAN_WIDTH / size.x).min(PLAN_HEIGHT_MAX / size.y)
}

/// A plan figure of `lo`..`hi` at [`plan_scale`] under `caption`, its axes in metres, and
/// an area for a colour bar beside it: `draw` fills both.
pub fn plan_figure(
    (lo, hi): (DVec2, DVec2),
    caption: &str,
    draw: impl FnOnce(&mut PlanChart, &DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<Image> {
    let scale = plan_scale(lo, hi);
    let size = (hi - lo).max(DVec2::splat(1e-6));
    let (plan_w, plan_h) = ((size.x * scale) as u32, (size.y * scale) as u32);
    render(plan_w + 260, plan_h + 110, |root| {
        let (plan, bar) = root.split_horizontally(plan_w + 90);
        let mut chart = ChartBuilder::on(&plan)
            .caption(caption, (FONT, 22))
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(70)
            .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT, 14))
            .draw()?;
        draw(&mut chart, &bar)
    })
}

fn plan(frame: &ParticleFrame, scene: Option<&Scene>, view: &View, style: &Style) -> Result<Image> {
    let walls = walls_of(scene);
    let View { lo, hi, .. } = *view;
    let (top, what) = match style.show {
        Show::Speed => (view.fastest, "speed (m/s)"),
        _ => (view.top, "depth (m)"),
    };
    // A dot about as wide as the particle spacing, at least two pixels.
    let spacing = scene.map_or(0.0, |s| s.numerics.particle_spacing);
    let dot = ((0.5 * spacing * plan_scale(lo, hi)).round() as i32).max(1);
    let name = scene.map_or("run", |s| s.name.as_str());
    let caption = match style.show {
        Show::Speed => "speed",
        _ => "depth",
    };
    let caption = format!("{name}: {caption} at t = {:.3} s", frame.time);
    plan_figure((lo, hi), &caption, |chart, bar| {
        if style.show == Show::Dots {
            chart.draw_series((0..frame.x.len()).map(|i| {
                let colour = ViridisRGB::get_color_normalized(frame.depth[i], 0.0, top);
                Circle::new((frame.x[i], frame.y[i]), dot, colour.filled())
            }))?;
        } else {
            let area = chart.plotting_area();
            let pixels = area.dim_in_pixel();
            let (grid, values) = field(frame, 2, (lo, hi), pixels, style.show);
            let relief = style.relief(&grid);
            for row in 0..grid.nrows {
                for col in 0..grid.ncols {
                    let k = row * grid.ncols + col;
                    let (volume, value) = values[k];
                    let colour = if volume >= WET_VOLUME {
                        ViridisRGB::get_color_normalized(value, 0.0, top)
                    } else if let Some(grey) = relief {
                        RGBColor(grey[k], grey[k], grey[k])
                    } else {
                        continue;
                    };
                    let p = grid.point(col, row);
                    area.draw_pixel((p.x, p.y), &colour)?;
                }
            }
        }
        chart.draw_series(walls.iter().map(|outline| {
            Polygon::new(
                outline.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(),
                RGBColor(120, 120, 120).filled(),
            )
        }))?;
        for gauge in scene.iter().flat_map(|s| &s.outputs.gauges) {
            let p = (gauge.position.x, gauge.position.y);
            chart.draw_series([Cross::new(p, 6, RED.stroke_width(2))])?;
            chart.draw_series([Text::new(
                gauge.name.clone(),
                p,
                (FONT, 15).into_font().color(&RED),
            )])?;
        }
        colour_bar(bar, (0.0, top), what)
    })
}

/// A vertical viridis bar from `lo` to `hi` with its scale, `what` it measures.
pub fn colour_bar(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    (lo, hi): (f64, f64),
    what: &str,
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(44)
        .margin_right(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(what)
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style((FONT, 14))
        .draw()?;
    let steps = 200;
    chart.draw_series((0..steps).map(|k| {
        let at = |k: usize| lo + (hi - lo) * k as f64 / steps as f64;
        let (a, b) = (at(k), at(k + 1));
        let colour = ViridisRGB::get_color_normalized(0.5 * (a + b), lo, hi);
        Rectangle::new([(0.0, a), (1.0, b)], colour.filled())
    }))?;
    Ok(())
}

/// 1-D: water surface (depth + bed) and bed through the particles, along x.
fn profile(
    frame: &ParticleFrame,
    scene: Option<&Scene>,
    view: &View,
    measured: &[(f64, f64)],
) -> Result<Image> {
    let inside = |x: f64| x >= view.lo.x && x <= view.hi.x;
    let mut order: Vec<usize> = (0..frame.x.len()).filter(|&i| inside(frame.x[i])).collect();
    order.sort_by(|&a, &b| frame.x[a].total_cmp(&frame.x[b]));
    let along = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        order.iter().map(|&i| (frame.x[i], f(i))).collect()
    };
    let surface = along(&|i| frame.depth[i] + frame.bed[i]);
    let bed = along(&|i| frame.bed[i]);
    let (x0, x1, y0, y1) = (view.lo.x, view.hi.x, view.lo.y, view.hi.y);
    let pad = 0.05 * (y1 - y0).max(1e-6);
    let name = scene.map_or("run", |s| s.name.as_str());
    let panel = Panel {
        title: format!("{name}: t = {:.3} s", frame.time),
        series: vec![
            Series {
                label: "water surface".into(),
                colour: BLUE,
                points: surface,
            },
            Series {
                label: "bed".into(),
                colour: RGBColor(120, 80, 40),
                points: bed,
            },
        ]
        .into_iter()
        .chain((!measured.is_empty()).then(|| Series {
            label: "measured surface".into(),
            colour: RED,
            points: measured.iter().copied().filter(|p| inside(p.0)).collect(),
        }))
        .collect(),
    };
    panels(
        &[panel],
        x0..x1.max(x0 + 1e-6),
        (y0 - pad)..(y1 + pad),
        ("x (m)", "elevation (m)"),
    )
}
