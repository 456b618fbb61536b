//! `swesph map FILE --png OUT`: a raster, a flood map or a DEM (GeoTIFF or ESRI ASCII),
//! as a picture: each cell coloured (viridis) from the least value to the greatest,
//! no-data cells blank, a colour bar, and the coordinate system in the caption.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use plotters::prelude::*;
use swesph::engine::scene::{MapField, Raster};

use crate::plan_view::{colour_bar, plan_figure};
use crate::plot::Image;
use crate::replay::write_new;

/// `swesph map`.
#[derive(Args)]
pub struct MapArgs {
    /// The raster: a GeoTIFF or an ESRI ASCII grid (with its `.prj`).
    raster: PathBuf,
    /// The picture to write.
    #[arg(long)]
    png: PathBuf,
    /// Replace an existing picture.
    #[arg(long)]
    force: bool,
}

/// What a raster holds, by its file name: a flood map's quantity, else the name.
fn quantity(path: &Path) -> String {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("value");
    let map = (MapField::ALL.iter()).find(|m| m.file_stem() == stem);
    match map {
        Some(MapField::MaxDepth) => "greatest depth (m)".into(),
        Some(MapField::MaxSpeed) => "greatest speed (m/s)".into(),
        Some(MapField::MaxHazard) => "greatest depth x speed (m^2/s)".into(),
        Some(MapField::MaxSurface) => "highest water surface (m)".into(),
        Some(MapField::ArrivalTime) => "arrival time (s)".into(),
        Some(MapField::Duration) => "duration (s)".into(),
        None => stem.to_string(),
    }
}

/// The raster drawn on its own grid, `what` it holds on the colour bar, `name` above.
pub fn map_image(raster: &Raster, name: &str, what: &str) -> Result<Image> {
    let bounds = raster.bounds();
    let values = || {
        (0..raster.nrows)
            .flat_map(|r| (0..raster.ncols).map(move |c| raster.value(c, r)))
            .filter(|v| v.is_finite())
    };
    let least = values().fold(f64::INFINITY, f64::min);
    let greatest = values().fold(f64::NEG_INFINITY, f64::max);
    let range = match (least.is_finite(), greatest > least) {
        (true, true) => (least, greatest),
        (true, false) => (least, least + 1e-9),
        (false, _) => (0.0, 1.0),
    };
    let crs = raster
        .crs
        .as_ref()
        .map_or("no coordinate system".into(), |c| c.to_string());
    plan_figure(bounds, &format!("{name} ({crs})"), |chart, bar| {
        let half = 0.5 * raster.cell;
        chart.draw_series((0..raster.nrows).flat_map(|r| {
            (0..raster.ncols).filter_map(move |c| {
                let v = raster.value(c, r);
                let centre = raster.origin + raster.cell * glam::DVec2::new(c as f64, r as f64);
                v.is_finite().then(|| {
                    let colour = ViridisRGB::get_color_normalized(v, range.0, range.1);
                    Rectangle::new(
                        [
                            (centre.x - half, centre.y - half),
                            (centre.x + half, centre.y + half),
                        ],
                        colour.filled(),
                    )
                })
            })
        }))?;
        colour_bar(bar, range, what)
    })
}

/// Draws the raster the arguments name into their picture.
pub fn map(args: &MapArgs) -> Result<()> {
    let path = &args.raster;
    let raster = Raster::read(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("raster");
    let picture = map_image(&raster, name, &quantity(path))?;
    write_new(&args.png, picture.png()?, args.force)
        .with_context(|| format!("{}: cannot write", args.png.display()))?;
    println!(
        "wrote {} ({} x {} cells of {})",
        args.png.display(),
        raster.ncols,
        raster.nrows,
        path.display()
    );
    Ok(())
}
