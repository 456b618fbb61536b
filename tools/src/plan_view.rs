//! `swesph replay --png`: a frame of a run as a picture. In 2-D, a plan view of the
//! depth: every fluid particle as a dot coloured by its depth (viridis), the walls grey,
//! the gauges as labelled crosses, a colour bar and the time. In 1-D, the water surface
//! and the bed along the channel. A sequence of frames (`--frames`, `--gif`) shares one
//! [`View`], so that its pictures line up.

use anyhow::Result;
use glam::DVec2;
use plotters::prelude::*;
use swesph_engine::record::ParticleFrame;
use swesph_engine::scene::Scene;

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

/// The frame drawn in `view`; `scene` (the log's own) supplies walls and gauges. In 1-D,
/// `measured` (x, surface elevation) is drawn over the simulated surface.
pub fn frame_image(
    frame: &ParticleFrame,
    scene: Option<&Scene>,
    view: &View,
    measured: &[(f64, f64)],
) -> Result<Image> {
    match dimension(scene) {
        1 => profile(frame, scene, view, measured),
        _ => plan(frame, scene, view),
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

fn plan(frame: &ParticleFrame, scene: Option<&Scene>, view: &View) -> Result<Image> {
    let walls = walls_of(scene);
    let View { lo, hi, top } = *view;
    let size = (hi - lo).max(DVec2::splat(1e-6));
    let scale = (PLAN_WIDTH / size.x).min(PLAN_HEIGHT_MAX / size.y);
    let (plan_w, plan_h) = ((size.x * scale) as u32, (size.y * scale) as u32);
    let (width, height) = (plan_w + 260, plan_h + 110);
    // A dot about as wide as the particle spacing, at least two pixels.
    let spacing = scene.map_or(0.0, |s| s.numerics.particle_spacing);
    let dot = ((0.5 * spacing * scale).round() as i32).max(1);
    let name = scene.map_or("run", |s| s.name.as_str());
    render(width, height, |root| {
        let (plan, bar) = root.split_horizontally(plan_w + 90);
        let mut chart = ChartBuilder::on(&plan)
            .caption(
                format!("{name}: depth at t = {:.3} s", frame.time),
                (FONT, 22),
            )
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(50)
            .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT, 14))
            .draw()?;
        chart.draw_series((0..frame.x.len()).map(|i| {
            let colour = ViridisRGB::get_color_normalized(frame.depth[i], 0.0, top);
            Circle::new((frame.x[i], frame.y[i]), dot, colour.filled())
        }))?;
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
        colour_bar(&bar, top)
    })
}

/// A vertical viridis bar from 0 to `top` m with its scale.
fn colour_bar(area: &DrawingArea<BitMapBackend, plotters::coord::Shift>, top: f64) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(44)
        .margin_right(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, 0.0..top)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("depth (m)")
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style((FONT, 14))
        .draw()?;
    let steps = 200;
    chart.draw_series((0..steps).map(|k| {
        let (a, b) = (
            top * k as f64 / steps as f64,
            top * (k + 1) as f64 / steps as f64,
        );
        let colour = ViridisRGB::get_color_normalized(0.5 * (a + b), 0.0, top);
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
