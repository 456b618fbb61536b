//! The bed particles of a scene (E6): where they sit and what they carry.

use glam::DVec2;

use super::raster::Raster;
use super::schema::{Elevation, Roughness, Scene};
use crate::bed::BedGrid;
use crate::kernel::{SUPPORT, Wendland};

/// More bed particles than this is a mistake in the scene rather than a plan.
const MAX_BED_PARTICLES: usize = 50_000_000;

/// The bed particles of a scene, in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltBed {
    /// Their layout.
    pub grid: BedGrid,
    /// b of each (m).
    pub elevation: Vec<f64>,
    /// Manning's n of each (0 without friction).
    pub manning: Vec<f64>,
}

type Problem = (String, String);

/// The box around the fluid regions and every wall, moving ones over their whole path
/// (y = 0 in 1-D).
pub fn domain(scene: &Scene) -> (DVec2, DVec2) {
    let still = scene.fluid.iter().map(|r| &r.shape).chain(&scene.walls);
    let moving = (scene.gates.iter()).map(|g| (&g.shape, g.path())).chain(
        scene
            .moving_walls
            .iter()
            .map(|w| (&w.shape, Some(w.path.clone()))),
    );
    let mut boxes: Vec<(DVec2, DVec2)> = still.map(|s| s.bounds()).collect();
    for (shape, path) in moving {
        let (a, b) = shape.bounds();
        boxes.push((a, b));
        for &(_, d) in path.iter().flat_map(|p| &p.0) {
            boxes.push((a + d, b + d));
        }
    }
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for (a, b) in boxes {
        lo = lo.min(a);
        hi = hi.max(b);
    }
    if scene.dimension == 1 {
        lo.y = 0.0;
        hi.y = 0.0;
    }
    (lo, hi)
}

/// b at p straight from the scene's description (no SPH interpolation).
pub fn bed_elevation_at(scene: &Scene, p: DVec2) -> Result<f64, Problem> {
    match &scene.bed.elevation {
        Elevation::Flat => Ok(0.0),
        Elevation::Shapes(shapes) => {
            Ok(shapes.iter().map(|s| s.elevation(p, scene.dimension)).sum())
        }
        Elevation::Raster { file, grid, .. } => {
            sample(raster(grid, file)?, file, p, "bed.elevation")
        }
    }
}

fn manning_at(scene: &Scene, p: DVec2) -> Result<f64, Problem> {
    match &scene.bed.manning {
        None => Ok(0.0),
        Some(Roughness::Uniform(n)) => Ok(*n),
        Some(Roughness::Raster { file, grid }) => {
            let n = sample(raster(grid, file)?, file, p, "bed.manning")?;
            if n >= 0.0 {
                Ok(n)
            } else {
                Err((
                    "bed.manning".into(),
                    format!("{file}: n = {n} at ({:.3}, {:.3}) is negative", p.x, p.y),
                ))
            }
        }
    }
}

fn raster<'a>(grid: &'a Option<std::sync::Arc<Raster>>, file: &str) -> Result<&'a Raster, Problem> {
    grid.as_deref().ok_or_else(|| {
        (
            "bed".into(),
            format!("{file}: the raster was not read (scenes with rasters are read with load_scene or parse_scene)"),
        )
    })
}

fn sample(raster: &Raster, file: &str, p: DVec2, field: &str) -> Result<f64, Problem> {
    raster.sample(p).map_err(|e| {
        (
            field.into(),
            format!(
                "{file}: no-data cell at row {}, column {} (centre ({:.3}, {:.3})) is under the bed",
                e.row + 1,
                e.col + 1,
                e.centre.x,
                e.centre.y
            ),
        )
    })
}

/// Every raster of the bed must cover where the bed particles go: the bed's extent when
/// the scene gives one (walls carry no bed, so they may reach past it), else the domain.
fn check_coverage(scene: &Scene, domain: (DVec2, DVec2)) -> Result<(), Problem> {
    let ((lo, hi), what) = match scene.bed.extent {
        Some(e) => ((e.min, e.max), "bed.extent spans"),
        None => (domain, "the fluid and walls span"),
    };
    let rasters = [
        match &scene.bed.elevation {
            Elevation::Raster { file, grid, .. } => Some(("bed.elevation", file, grid)),
            _ => None,
        },
        match &scene.bed.manning {
            Some(Roughness::Raster { file, grid }) => Some(("bed.manning", file, grid)),
            _ => None,
        },
    ];
    for (field, file, grid) in rasters.into_iter().flatten() {
        let r = raster(grid, file)?;
        if !(r.covers(lo) && r.covers(hi)) {
            let (a, b) = r.bounds();
            return Err((
                field.into(),
                format!(
                    "{file} covers x {:.3} to {:.3}, y {:.3} to {:.3}, but {what} x {:.3} to {:.3}, y {:.3} to {:.3}",
                    a.x, b.x, a.y, b.y, lo.x, hi.x, lo.y, hi.y
                ),
            ));
        }
    }
    Ok(())
}

/// Where the bed particles of `scene` go, or None when its bed needs none (flat, and no
/// roughness map), without sampling it.
pub fn bed_grid(scene: &Scene) -> Result<Option<BedGrid>, Problem> {
    let bed = &scene.bed;
    if !bed.has_particles() {
        return Ok(None);
    }
    let domain = domain(scene);
    check_coverage(scene, domain)?;
    let elevation_raster = match &bed.elevation {
        Elevation::Raster { file, grid, .. } => Some(raster(grid, file)?),
        _ => None,
    };
    let spacing = match (bed.spacing, elevation_raster) {
        (Some(s), _) => s,
        (None, Some(r)) => r.cell,
        (None, None) => scene.numerics.particle_spacing,
    };
    let h = scene.numerics.h_over_dx * spacing;
    let margin = DVec2::splat(SUPPORT * h);
    let (lo, hi) = match bed.extent {
        Some(e) => (e.min, e.max),
        None => (domain.0 - margin, domain.1 + margin),
    };
    // A raster bed puts its particles on the raster's cell centres, unless resampled.
    let mut origin = match elevation_raster {
        Some(r) if bed.spacing.is_none() => r.origin + r.cell * ((lo - r.origin) / r.cell).floor(),
        _ => lo,
    };
    // Enough particles to reach hi, and no extra one for round-off in (hi - lo) / spacing;
    // counted in floating point, so that a vast extent is refused, not wrapped round.
    let count = |lo: f64, hi: f64| ((hi - lo) / spacing - 1e-9).ceil().max(0.0) + 1.0;
    let nx = count(origin.x, hi.x);
    let ny = if scene.dimension == 1 {
        origin.y = 0.0;
        1.0
    } else {
        count(origin.y, hi.y)
    };
    if (nx * ny).is_nan() || nx * ny > MAX_BED_PARTICLES as f64 {
        return Err((
            "bed".into(),
            format!(
                "{nx} x {ny} bed particles at spacing {spacing} m: more than {MAX_BED_PARTICLES}; give a coarser bed.spacing or a smaller bed.extent"
            ),
        ));
    }
    // The bed is fitted from its particles' neighbours: one particle across has none.
    if nx < 2.0 || (scene.dimension == 2 && ny < 2.0) {
        return Err((
            "bed.spacing".into(),
            format!(
                "{spacing:e} m leaves {nx} x {ny} bed particles over x {} to {}, y {} to {}: give a spacing finer than the bed's extent",
                lo.x, hi.x, lo.y, hi.y
            ),
        ));
    }
    let (nx, ny) = (nx as usize, ny as usize);
    Ok(Some(BedGrid {
        origin,
        spacing,
        nx,
        ny,
        h,
        kernel: Wendland::new(scene.dimension),
    }))
}

/// The bed particles of `scene`, or None when its bed needs none (flat, and no roughness
/// map). The error names the field and what is wrong.
pub fn build_bed(scene: &Scene) -> Result<Option<BuiltBed>, Problem> {
    let Some(grid) = bed_grid(scene)? else {
        return Ok(None);
    };
    let mut elevation = Vec::with_capacity(grid.len());
    let mut manning = Vec::with_capacity(grid.len());
    for k in 0..grid.len() {
        let p = grid.position(k);
        elevation.push(bed_elevation_at(scene, p)?);
        manning.push(manning_at(scene, p)?);
    }
    Ok(Some(BuiltBed {
        grid,
        elevation,
        manning,
    }))
}
