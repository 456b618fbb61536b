//! Flood maps: what each cell of a map grid saw over every step of a run (the greatest
//! depth, speed, depth x speed and water surface, when the water arrived and how long it
//! stayed), written as GeoTIFFs on the bed raster's own grid and in its coordinate system.
//!
//! After each step the fluid is interpolated at every cell centre (E12). A cell is wet
//! where the columns' volume fraction there is at least 1/2: inside the water it is 1, on
//! a free edge or a wall face 1/2, so the wet area ends where the columns' own areas do
//! rather than a kernel support beyond them. Arrival and duration count a cell as flooded
//! while it is wet at `map_settings.wet_depth` or deeper. Cells never wet hold no data.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use swesph_engine::resources::Physics;
use swesph_engine::scene::{Crs, Elevation, MapField, Raster, Roughness, Scene, domain, geotiff};

use crate::interpolate::{PointGrid, ShepardSum, WET_VOLUME};
use crate::simulation::Simulation;

/// A map grid: square cells, the south-west one centred at `grid.origin`, and the
/// coordinate system their coordinates are in.
#[derive(Debug, Clone, PartialEq)]
pub struct MapLayout {
    /// The cell centres (1 row in 1-D, along y = 0).
    pub grid: PointGrid,
    /// The bed raster's coordinate system, where it has one.
    pub crs: Option<Crs>,
}

impl MapLayout {
    /// The grid of `scene`'s maps: `map_settings.grid` where given, else the bed
    /// raster's own, else the box of the fluid and walls at the particle spacing.
    pub fn of(scene: &Scene) -> Self {
        let raster = bed_raster(scene);
        match (scene.outputs.map_settings.grid, raster) {
            (Some(g), _) => Self::boxed(scene, g.min, g.max, g.cell),
            (None, Some(r)) => Self::placed(scene, r.ncols, r.nrows, r.origin, r.cell),
            (None, None) => {
                let (lo, hi) = domain(scene);
                Self::boxed(scene, lo, hi, scene.numerics.particle_spacing)
            }
        }
    }

    /// Cells `cell` wide from `lo` over `hi`, in `scene`'s coordinate system.
    pub fn boxed(scene: &Scene, lo: DVec2, hi: DVec2, cell: f64) -> Self {
        let count = |span: f64| ((span / cell - 1e-9).ceil() as usize).max(1);
        let (ncols, nrows) = (count(hi.x - lo.x), count(hi.y - lo.y));
        Self::placed(scene, ncols, nrows, lo + 0.5 * cell, cell)
    }

    /// The grid of `ncols` x `nrows` cells from `origin`, one row along y = 0 in 1-D, in
    /// the bed raster's coordinate system.
    fn placed(scene: &Scene, ncols: usize, nrows: usize, origin: DVec2, cell: f64) -> Self {
        let (nrows, origin) = match scene.dimension {
            1 => (1, DVec2::new(origin.x, 0.0)),
            _ => (nrows, origin),
        };
        let grid = PointGrid {
            ncols,
            nrows,
            origin,
            cell,
        };
        let crs = bed_raster(scene).and_then(|r| r.crs.clone());
        Self { grid, crs }
    }
}

/// The raster of the bed's elevation, else of its roughness.
fn bed_raster(scene: &Scene) -> Option<&Raster> {
    match (&scene.bed.elevation, &scene.bed.manning) {
        (Elevation::Raster { grid, .. }, _) | (_, Some(Roughness::Raster { grid, .. })) => {
            grid.as_deref()
        }
        _ => None,
    }
}

/// What one cell has seen; NaN until it is first wet.
#[derive(Debug, Clone, Copy)]
struct Cell {
    depth: f64,
    speed: f64,
    hazard: f64,
    surface: f64,
    arrival: f64,
    duration: f64,
}

impl Cell {
    const DRY: Cell = Cell {
        depth: f64::NAN,
        speed: f64::NAN,
        hazard: f64::NAN,
        surface: f64::NAN,
        arrival: f64::NAN,
        duration: f64::NAN,
    };

    fn value(&self, field: MapField) -> f64 {
        match field {
            MapField::MaxDepth => self.depth,
            MapField::MaxSpeed => self.speed,
            MapField::MaxHazard => self.hazard,
            MapField::MaxSurface => self.surface,
            MapField::ArrivalTime => self.arrival,
            MapField::Duration => self.duration,
        }
    }
}

/// The greater of a running maximum (NaN: none yet) and v.
fn raise(max: &mut f64, v: f64) {
    if max.is_nan() || v > *max {
        *max = v;
    }
}

/// One map of a run, as `summary.json` reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapReport {
    /// What it holds.
    pub field: MapField,
    /// The files written, relative to the run's folder.
    pub files: Vec<String>,
    /// Cells with data: wet at least once (flooded at `wet_depth`, for arrival and
    /// duration).
    pub cells_with_data: usize,
    /// Cells in all.
    pub cells: usize,
    /// The greatest value on the map; none where no cell has data.
    pub greatest: Option<f64>,
}

/// The maps a run keeps, updated after every step.
pub struct FloodMaps {
    layout: MapLayout,
    fields: Vec<MapField>,
    wet_depth: f64,
    esri_ascii: bool,
    cells: Vec<Cell>,
    /// When the maps last took the fluid in (s).
    last: Option<f64>,
    /// The least simulated time between two looks (s); 0: every step.
    interval: f64,
}

impl FloodMaps {
    /// The maps `sim`'s scene asks for, none seen yet; none if it asks for none.
    pub fn of(sim: &Simulation) -> Option<Self> {
        let outputs = &sim.scene.outputs;
        if outputs.maps.is_empty() {
            return None;
        }
        let layout = MapLayout::of(&sim.scene);
        Some(Self {
            cells: vec![Cell::DRY; layout.grid.ncols * layout.grid.nrows],
            layout,
            fields: outputs.maps.clone(),
            wet_depth: outputs.map_settings.wet_depth,
            esri_ascii: outputs.map_settings.esri_ascii,
            last: None,
            interval: outputs.map_settings.interval.unwrap_or(0.0),
        })
    }

    /// Whether the maps look at the fluid at `time`: at their first look, once
    /// `map_settings.interval` has passed since their last, and at the run's `end`.
    pub fn due(&self, time: f64, end: f64) -> bool {
        self.last
            .is_none_or(|last| time - last >= self.interval || time >= end)
    }

    /// What the cells have seen, in the grid's order, and when they last looked.
    pub fn state(&self) -> (Vec<[f64; 6]>, Option<f64>) {
        let cells = (self.cells.iter())
            .map(|c| [c.depth, c.speed, c.hazard, c.surface, c.arrival, c.duration])
            .collect();
        (cells, self.last)
    }

    /// The cells as a keyframe kept them; an error where the grid is not the same size.
    pub fn restore(&mut self, cells: &[[f64; 6]], last: Option<f64>) -> Result<(), String> {
        if cells.len() != self.cells.len() {
            return Err(format!(
                "the keyframe's flood maps have {} cells, this scene's {}",
                cells.len(),
                self.cells.len()
            ));
        }
        for (cell, &[depth, speed, hazard, surface, arrival, duration]) in
            self.cells.iter_mut().zip(cells)
        {
            *cell = Cell {
                depth,
                speed,
                hazard,
                surface,
                arrival,
                duration,
            };
        }
        self.last = last;
        Ok(())
    }

    /// The map of `field` as a raster, no data where the cell was never wet.
    pub fn raster(&self, field: MapField) -> Raster {
        let g = &self.layout.grid;
        let values = self.cells.iter().map(|c| c.value(field)).collect();
        Raster::new(g.ncols, g.nrows, g.origin, g.cell, values).with_crs(self.layout.crs.clone())
    }

    /// Writes every map into `out` (GeoTIFF, and ESRI ASCII with its `.prj` where asked)
    /// and says what each holds.
    pub fn write(&self, out: &Path) -> Result<Vec<MapReport>> {
        let mut reports = Vec::new();
        for &field in &self.fields {
            let raster = self.raster(field);
            let stem = field.file_stem();
            let mut files: Vec<(PathBuf, Vec<u8>)> = vec![(
                out.join(format!("{stem}.tif")),
                geotiff::encode(&raster).map_err(anyhow::Error::msg)?,
            )];
            if self.esri_ascii {
                files.push((
                    out.join(format!("{stem}.asc")),
                    raster.to_text().into_bytes(),
                ));
                if let Some(wkt) = raster.crs.as_ref().and_then(Crs::wkt) {
                    files.push((out.join(format!("{stem}.prj")), wkt.as_bytes().to_vec()));
                }
            }
            for (path, bytes) in &files {
                std::fs::write(path, bytes)
                    .with_context(|| format!("{}: cannot write", path.display()))?;
            }
            let data: Vec<f64> = self
                .cells
                .iter()
                .map(|c| c.value(field))
                .filter(|v| !v.is_nan())
                .collect();
            reports.push(MapReport {
                field,
                files: (files.iter())
                    .map(|(p, _)| {
                        p.file_name()
                            .unwrap_or_default()
                            .to_string_lossy()
                            .into_owned()
                    })
                    .collect(),
                cells_with_data: data.len(),
                cells: self.cells.len(),
                greatest: data.into_iter().reduce(f64::max),
            });
        }
        Ok(reports)
    }
}

impl Simulation {
    /// Takes the fluid's state now into the maps (E12 at every cell centre).
    pub fn observe_maps(&mut self, maps: &mut FloodMaps) {
        let time = self.clock().time;
        let elapsed = maps.last.map_or(0.0, |t| time - t);
        maps.last = Some(time);
        let physics = *self.world.resource::<Physics>();
        let frame = self.frame();
        let wet_depth = maps.wet_depth;
        let see = |cell: &mut Cell, sum: &ShepardSum| {
            if sum.volume < WET_VOLUME {
                return;
            }
            let s = sum.sample();
            let speed = s.velocity.length();
            raise(&mut cell.depth, s.depth);
            raise(&mut cell.speed, speed);
            raise(&mut cell.hazard, s.depth * speed);
            raise(&mut cell.surface, s.surface);
            if s.depth >= wet_depth {
                if cell.arrival.is_nan() {
                    (cell.arrival, cell.duration) = (time, 0.0);
                }
                cell.duration += elapsed;
            }
        };
        let grid = maps.layout.grid;
        grid.sums(
            &frame,
            &physics.kernel,
            physics.water_density,
            &mut maps.cells,
            see,
        );
    }
}
