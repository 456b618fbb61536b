//! Figures in pure Rust: plotters draws on an RGB buffer, with text in an embedded
//! DejaVu font (no system font libraries); `png` encodes a figure, `gif` a sequence.

use std::sync::Once;

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu font is a valid TrueType font"));
    });
}

/// A drawn figure: 8-bit RGB, row by row.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    pub fn png(&self) -> Result<Vec<u8>> {
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().context("cannot encode the PNG")?;
        writer
            .write_image_data(&self.rgb)
            .context("cannot encode the PNG")?;
        writer.finish().context("cannot encode the PNG")?;
        Ok(bytes)
    }
}

/// Draws a `width` x `height` figure with `draw`.
pub fn render(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
) -> Result<Image> {
    register_font();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present().context("cannot draw the figure")?;
    }
    Ok(Image { width, height, rgb })
}

/// An animated GIF of `images` (all of one size), each shown for its delay in
/// hundredths of a second, looping.
pub fn gif(images: impl IntoIterator<Item = Result<(Image, u16)>>) -> Result<Vec<u8>> {
    let mut images = images.into_iter();
    let Some(first) = images.next() else {
        anyhow::bail!("no frames to animate");
    };
    let (first, delay) = first?;
    let size = (first.width as u16, first.height as u16);
    let mut bytes = Vec::new();
    {
        let mut encoder =
            gif::Encoder::new(&mut bytes, size.0, size.1, &[]).context("cannot encode the GIF")?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .context("cannot encode the GIF")?;
        for image in std::iter::once(Ok((first, delay))).chain(images) {
            let (image, delay) = image?;
            anyhow::ensure!(
                (image.width as u16, image.height as u16) == size,
                "the frames of an animation differ in size"
            );
            // NeuQuant palette per frame; speed 10 (of 1-30) costs little quality.
            let mut frame = gif::Frame::from_rgb_speed(size.0, size.1, &image.rgb, 10);
            frame.delay = delay;
            encoder
                .write_frame(&frame)
                .context("cannot encode the GIF")?;
        }
    }
    Ok(bytes)
}

/// One line of a panel.
pub struct Series {
    pub label: String,
    pub colour: RGBColor,
    pub points: Vec<(f64, f64)>,
}

/// One chart of a figure of panels.
pub struct Panel {
    pub title: String,
    pub series: Vec<Series>,
}

/// Panels two to a row (one alone takes the whole width), on common axes x in `x` and
/// y in `y`: a figure of series such as the gauges of a run.
pub fn panels(
    panels: &[Panel],
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_desc, y_desc): (&str, &str),
) -> Result<Image> {
    let columns = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(columns).max(1);
    render(1400, 360 * rows as u32, |root| {
        for (panel, area) in panels.iter().zip(root.split_evenly((rows, columns)).iter()) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 22))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(x.clone(), y.clone())?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .label_style((FONT, 15))
                .draw()?;
            draw_series(&mut chart, &panel.series, SeriesLabelPosition::MiddleRight)?;
        }
        Ok(())
    })
}

/// Each series as a line, and the legend at `legend`.
fn draw_series<'a, CT>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    series: &[Series],
    legend: SeriesLabelPosition,
) -> Result<()>
where
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    for series in series {
        let colour = series.colour;
        chart
            .draw_series(LineSeries::new(
                series.points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(series.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .position(legend)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// [`panels`] as PNG bytes.
pub fn panels_png(
    panels: &[Panel],
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    axes: (&str, &str),
) -> Result<Vec<u8>> {
    self::panels(panels, x, y, axes)?.png()
}

/// Colours that stay apart from one another and from the grid's greys, for the k-th
/// series of a panel (a cycle of twelve).
pub fn distinct_colour(k: usize) -> RGBColor {
    const COLOURS: [(u8, u8, u8); 12] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (188, 189, 34),
        (23, 190, 207),
        (0, 0, 160),
        (0, 128, 96),
        (230, 170, 0),
    ];
    let (r, g, b) = COLOURS[k % COLOURS.len()];
    RGBColor(r, g, b)
}

/// Width of the legend column right of each log-log panel, in pixels.
const LEGEND_WIDTH: u32 = 270;

/// Panels side by side on log-log axes, each spanning its own points, every series drawn
/// as a line with a dot at each point and named in a column right of the axes (so that
/// no entry hides a point and the axes need no room for it): figures such as error
/// against wall time.
pub fn log_log_panels(panels: &[Panel], (x_desc, y_desc): (&str, &str)) -> Result<Image> {
    let width = (760 + LEGEND_WIDTH) * panels.len().max(1) as u32;
    render(width, 620, |root| {
        for (panel, area) in panels
            .iter()
            .zip(root.split_evenly((1, panels.len().max(1))).iter())
        {
            let (plot_area, legend_area) =
                area.split_horizontally(area.dim_in_pixel().0 - LEGEND_WIDTH);
            let points = || panel.series.iter().flat_map(|s| s.points.iter().copied());
            // The points' span with a margin of a factor 1.5 each side.
            let span = |f: fn((f64, f64)) -> f64| {
                let (lo, hi) = points()
                    .map(f)
                    .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                if lo.is_finite() && hi > 0.0 {
                    lo / 1.5..hi * 1.5
                } else {
                    1e-3..1.0
                }
            };
            let mut chart = ChartBuilder::on(&plot_area)
                .caption(&panel.title, (FONT, 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(span(|p| p.0).log_scale(), span(|p| p.1).log_scale())?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .label_style((FONT, 15))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()?;
            for series in &panel.series {
                let colour = series.colour;
                chart.draw_series(LineSeries::new(
                    series.points.iter().copied(),
                    colour.stroke_width(2),
                ))?;
                chart.draw_series(
                    (series.points.iter()).map(|&p| Circle::new(p, 4, colour.filled())),
                )?;
            }
            // The legend: a swatch (line and dot) and the name of each series, from the
            // top of the axes down.
            for (k, series) in panel.series.iter().enumerate() {
                let y = 60 + 22 * k as i32;
                let colour = series.colour;
                legend_area.draw(&PathElement::new([(4, y), (28, y)], colour.stroke_width(2)))?;
                legend_area.draw(&Circle::new((16, y), 4, colour.filled()))?;
                legend_area.draw(&Text::new(series.label.as_str(), (36, y - 8), (FONT, 15)))?;
            }
        }
        Ok(())
    })
}
