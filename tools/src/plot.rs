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
            draw_series(
                &mut chart,
                &panel.series,
                false,
                SeriesLabelPosition::MiddleRight,
            )?;
        }
        Ok(())
    })
}

/// Each series as a line (with a dot at each point if `dots`), and the legend at
/// `legend`.
fn draw_series<'a, CT>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    series: &[Series],
    dots: bool,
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
        if dots {
            chart
                .draw_series((series.points.iter()).map(|&p| Circle::new(p, 4, colour.filled())))?;
        }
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

/// Panels side by side on log-log axes, each spanning its own points, every series drawn
/// as a line with a dot at each point: figures such as error against wall time.
pub fn log_log_panels(panels: &[Panel], (x_desc, y_desc): (&str, &str)) -> Result<Image> {
    let width = 760 * panels.len().max(1) as u32;
    render(width, 620, |root| {
        for (panel, area) in panels
            .iter()
            .zip(root.split_evenly((1, panels.len().max(1))).iter())
        {
            let points = || panel.series.iter().flat_map(|s| s.points.iter().copied());
            // The points' span, and room above them for the legend: a share of the axis
            // as large as the legend's share of the plot's height (each entry about 19
            // px, the plot about 515 px), at most four fifths.
            let span = |f: fn((f64, f64)) -> f64, legend_entries: usize| {
                let (lo, hi) = points()
                    .map(f)
                    .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                if lo.is_finite() && hi > 0.0 {
                    let lo = lo / 1.5;
                    let share = ((19 * legend_entries + 20) as f64 / 515.0).min(0.8);
                    let decades = (hi * 1.5 / lo).log10();
                    lo..(hi * 1.5 * 10f64.powf(decades * share / (1.0 - share)))
                } else {
                    1e-3..1.0
                }
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    span(|p| p.0, 0).log_scale(),
                    span(|p| p.1, panel.series.len()).log_scale(),
                )?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .label_style((FONT, 15))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()?;
            draw_series(
                &mut chart,
                &panel.series,
                true,
                SeriesLabelPosition::UpperRight,
            )?;
        }
        Ok(())
    })
}
