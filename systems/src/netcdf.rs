//! A recorded run as CF-1.8 NetCDF (NetCDF-3, 64-bit offsets): each frame interpolated
//! (E12) onto a regular grid over the scene's fluid and walls and wherever its columns
//! went, as `depth`, `surface`, `u` and `v`
//! over (time, y, x), in the bed raster's coordinate system where it has one. Points
//! outside the water (volume fraction under 1/2) hold the fill value. Written frame by
//! frame, in one pass over the log.

use std::path::Path;

use anyhow::{Result, bail};
use glam::DVec2;
use netcdf3::{DataSet, FileWriter, Version};
use swesph_engine::record::RunLog;
use swesph_engine::resources::Physics;
use swesph_engine::scene::{Scene, domain};

use crate::interpolate::WET_VOLUME;
use crate::maps::MapLayout;

/// The fill value of points outside the water.
pub const FILL: f32 = -9999.0;

/// At most this many points per frame.
const MAX_POINTS: usize = 50_000_000;

/// The fields written, with their units and long names.
const FIELDS: [(&str, &str, &str); 4] = [
    ("depth", "m", "water depth"),
    ("surface", "m", "water surface elevation (depth + bed)"),
    ("u", "m s-1", "depth-averaged velocity along x"),
    ("v", "m s-1", "depth-averaged velocity along y"),
];

/// What was written.
pub struct NetcdfReport {
    /// Frames (time steps of the file).
    pub frames: usize,
    /// Points along x and y.
    pub ncols: usize,
    /// Rows.
    pub nrows: usize,
}

/// Writes the frames of `log`, a run of `scene`, to `path` on a grid of `cell` m: beside
/// it first, renamed into place once complete, so that a failed export leaves nothing.
pub fn write(log: &RunLog, scene: &Scene, cell: f64, path: &Path) -> Result<NetcdfReport> {
    if !(cell.is_finite() && cell > 0.0) {
        bail!("--grid must be a positive cell size (m), not {cell}");
    }
    log.require("replay --netcdf (E12)", &crate::interpolate::NEEDS)
        .map_err(anyhow::Error::msg)?;
    let (lo, hi) = reach(log, scene);
    let layout = MapLayout::boxed(scene, lo, hi, cell);
    let g = layout.grid;
    if g.ncols.saturating_mul(g.nrows) > MAX_POINTS {
        bail!(
            "--grid {cell}: {} x {} points a frame, more than {MAX_POINTS}; give a coarser cell",
            g.ncols,
            g.nrows
        );
    }
    let data = definition(log, scene, &layout)?;
    let partial = path.with_extension("nc.partial");
    let _ = std::fs::remove_file(&partial);
    let written = write_frames(log, scene, &layout, &data, &partial)
        .and_then(|()| std::fs::rename(&partial, path).map_err(anyhow::Error::from));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e.context(format!("{}: cannot write", path.display())));
    }
    Ok(NetcdfReport {
        frames: log.frames.len(),
        ncols: g.ncols,
        nrows: g.nrows,
    })
}

/// The box of `scene`'s fluid and walls and of every recorded column with a particle
/// spacing round it: where there can be water, in a scene without walls too. (Not the
/// columns' supports: a thin film's h grows a hundredfold, its volume fraction
/// never reaches 1/2 out there.)
fn reach(log: &RunLog, scene: &Scene) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = domain(scene);
    let margin = DVec2::splat(scene.numerics.particle_spacing);
    for f in &log.frames {
        for j in 0..f.x.len() {
            let p = DVec2::new(f.x[j], f.y[j]);
            (lo, hi) = (lo.min(p - margin), hi.max(p + margin));
        }
    }
    (lo, hi)
}

/// The file defined by `data` at `partial`, every frame of `log` interpolated.
fn write_frames(
    log: &RunLog,
    scene: &Scene,
    layout: &MapLayout,
    data: &DataSet,
    partial: &Path,
) -> Result<()> {
    let g = layout.grid;
    let fail = |e: netcdf3::error::WriteError| anyhow::anyhow!("{e:?}");
    let mut file = FileWriter::create_new(partial).map_err(fail)?;
    file.set_def(data, Version::Offset64Bit, 0).map_err(fail)?;
    let xs: Vec<f64> = (0..g.ncols).map(|c| g.point(c, 0).x).collect();
    let ys: Vec<f64> = (0..g.nrows).map(|r| g.point(0, r).y).collect();
    file.write_var_f64("x", &xs).map_err(fail)?;
    file.write_var_f64("y", &ys).map_err(fail)?;
    let physics = Physics::new(scene.dimension, scene.gravity);
    let mut fields = vec![[FILL; 4]; g.ncols * g.nrows];
    for (k, frame) in log.frames.iter().enumerate() {
        file.write_record_f64("time", k, &[frame.time])
            .map_err(fail)?;
        g.sums(
            frame,
            &physics.kernel,
            physics.water_density,
            &mut fields,
            |f, sum| {
                *f = if sum.volume < WET_VOLUME {
                    [FILL; 4]
                } else {
                    let s = sum.sample();
                    [s.depth, s.surface, s.velocity.x, s.velocity.y].map(|v| v as f32)
                };
            },
        );
        for (i, (name, ..)) in FIELDS.iter().enumerate() {
            let values: Vec<f32> = fields.iter().map(|f| f[i]).collect();
            file.write_record_f32(name, k, &values).map_err(fail)?;
        }
    }
    file.close().map_err(fail)
}

/// The file's dimensions, variables and attributes.
fn definition(log: &RunLog, scene: &Scene, layout: &MapLayout) -> Result<DataSet> {
    let e = |e: netcdf3::InvalidDataSet| anyhow::anyhow!("NetCDF definition: {e:?}");
    let g = layout.grid;
    let mut d = DataSet::new();
    d.set_unlimited_dim("time", log.frames.len()).map_err(e)?;
    d.add_fixed_dim("y", g.nrows).map_err(e)?;
    d.add_fixed_dim("x", g.ncols).map_err(e)?;
    d.add_global_attr_string("Conventions", "CF-1.8")
        .map_err(e)?;
    d.add_global_attr_string("title", &scene.name).map_err(e)?;
    let source = format!("swesph {}, depth-averaged SPH", env!("CARGO_PKG_VERSION"));
    d.add_global_attr_string("source", source).map_err(e)?;
    d.add_global_attr_string("history", format!("interpolated from {}", log.path))
        .map_err(e)?;
    d.add_var_f64("time", &["time"]).map_err(e)?;
    d.add_var_attr_string("time", "standard_name", "time")
        .map_err(e)?;
    // The simulated time from the start of the run, its epoch as Foxglove shows it.
    d.add_var_attr_string("time", "units", "seconds since 1970-01-01 00:00:00")
        .map_err(e)?;
    d.add_var_attr_string("time", "axis", "T").map_err(e)?;
    for (axis, name) in [("X", "x"), ("Y", "y")] {
        d.add_var_f64(name, &[name]).map_err(e)?;
        d.add_var_attr_string(name, "units", "m").map_err(e)?;
        d.add_var_attr_string(name, "axis", axis).map_err(e)?;
        let standard = format!("projection_{name}_coordinate");
        d.add_var_attr_string(name, "standard_name", standard)
            .map_err(e)?;
    }
    let wkt = layout.crs.as_ref().and_then(|c| c.wkt());
    if let Some(wkt) = &wkt {
        d.add_var_i32("crs", &[] as &[&str]).map_err(e)?;
        d.add_var_attr_string("crs", "crs_wkt", wkt).map_err(e)?;
        // GDAL's name for the same.
        d.add_var_attr_string("crs", "spatial_ref", wkt)
            .map_err(e)?;
    }
    for (name, units, long_name) in FIELDS {
        d.add_var_f32(name, &["time", "y", "x"]).map_err(e)?;
        d.add_var_attr_string(name, "units", units).map_err(e)?;
        d.add_var_attr_string(name, "long_name", long_name)
            .map_err(e)?;
        d.add_var_attr_f32(name, "_FillValue", vec![FILL])
            .map_err(e)?;
        if wkt.is_some() {
            d.add_var_attr_string(name, "grid_mapping", "crs")
                .map_err(e)?;
        }
    }
    Ok(d)
}
