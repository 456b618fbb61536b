//! Rasters of bed elevation and Manning's n, and the flood maps a run writes. ESRI ASCII
//! grids (`.asc`), the text format every GIS exports: a header of `ncols`, `nrows`,
//! `xllcorner` or `xllcenter`, `yllcorner` or `yllcenter`, `cellsize` and an optional
//! `NODATA_value`, then the rows from north to south, with the coordinate system in a
//! `.prj` beside it. GeoTIFFs are told apart by their first bytes and read by
//! [`super::geotiff`]; `x y z` point lists by [`Raster::parse_xyz`].

use std::path::Path;

use glam::DVec2;

use super::crs::Crs;
use super::geotiff;

/// A raster held south row first; no-data cells are NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Columns (west to east).
    pub ncols: usize,
    /// Rows (south to north).
    pub nrows: usize,
    /// Centre of the south-west cell.
    pub origin: DVec2,
    /// Cell size (m).
    pub cell: f64,
    /// The coordinate system, where the file gives one.
    pub crs: Option<Crs>,
    values: Vec<f64>,
}

/// A no-data cell met while sampling: row counted from the top, as in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoData {
    /// Row, counted from the top.
    pub row: usize,
    /// Column.
    pub col: usize,
    /// The cell's centre (m).
    pub centre: DVec2,
}

/// The no-data value a written raster uses.
const NODATA: f64 = geotiff::NODATA as f64;

/// The text of a raster file that should be `format`.
fn text_of(bytes: Vec<u8>, format: &str) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "is not a text file ({format}): byte {} is not UTF-8",
            e.utf8_error().valid_up_to()
        )
    })
}

impl Raster {
    /// A raster of `values`, south row first, NaN where there is no data; `origin` is the
    /// centre of the south-west cell.
    pub fn new(ncols: usize, nrows: usize, origin: DVec2, cell: f64, values: Vec<f64>) -> Self {
        assert_eq!(values.len(), ncols * nrows, "one value per cell");
        Self {
            ncols,
            nrows,
            origin,
            cell,
            crs: None,
            values,
        }
    }

    /// The raster placed in `crs`.
    pub fn with_crs(mut self, crs: Option<Crs>) -> Self {
        self.crs = crs;
        self
    }

    /// The value of cell (col, row), row counted from the south; NaN for no data.
    pub fn value(&self, col: usize, row: usize) -> f64 {
        self.values[row * self.ncols + col]
    }

    /// The grid as ESRI ASCII text, cell centres in the header, no data as -9999.
    /// Numbers are written in full, so that reading it back gives the same values.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut text = format!(
            "ncols {}\nnrows {}\nxllcenter {}\nyllcenter {}\ncellsize {}\nNODATA_value {NODATA}\n",
            self.ncols, self.nrows, self.origin.x, self.origin.y, self.cell
        );
        for row in (0..self.nrows).rev() {
            let cells: Vec<String> = (0..self.ncols)
                .map(|col| match self.value(col, row) {
                    v if v.is_nan() => NODATA.to_string(),
                    v => v.to_string(),
                })
                .collect();
            let _ = writeln!(text, "{}", cells.join(" "));
        }
        text
    }

    /// The raster with every value negated: depths positive down as elevations.
    pub fn negated(mut self) -> Self {
        self.values.iter_mut().for_each(|v| *v = -*v);
        self
    }

    /// Reads an `x y z` grid file (see [`Raster::parse_xyz`]).
    pub fn read_xyz(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
        if geotiff::is_tiff(&bytes) {
            return Err("is a GeoTIFF, not an x y z grid: leave out format: Xyz to read it".into());
        }
        Self::parse_xyz(&text_of(bytes, "an x y z grid")?)
    }

    /// Rows of `x y z` (spaces, tabs or commas) that cover a regular grid of one spacing
    /// in x and y, in any order, after at most one header line; blank lines are skipped.
    pub fn parse_xyz(text: &str) -> Result<Self, String> {
        let mut points = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let words: Vec<&str> = (line.split(|c: char| c == ',' || c.is_whitespace()))
                .filter(|w| !w.is_empty())
                .collect();
            let numbers: Option<Vec<f64>> = words.iter().map(|w| w.parse().ok()).collect();
            match numbers {
                _ if words.is_empty() => {}
                Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                    points.push((v[0], v[1], v[2]))
                }
                None if points.is_empty() && n == 0 => {} // the header line
                _ => return Err(format!("line {}: expected three numbers x y z", n + 1)),
            }
        }
        if points.is_empty() {
            return Err("no x y z rows".into());
        }
        // The grid's coordinates: the distinct x and y, to a thousandth of the spacing.
        let distinct = |coordinate: fn(&(f64, f64, f64)) -> f64| {
            let mut c: Vec<f64> = points.iter().map(coordinate).collect();
            c.sort_by(f64::total_cmp);
            c.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * (1.0 + b.abs()));
            c
        };
        let (xs, ys) = (distinct(|p| p.0), distinct(|p| p.1));
        let (ncols, nrows) = (xs.len(), ys.len());
        if ncols < 2 || nrows < 2 || ncols * nrows != points.len() {
            return Err(format!(
                "{} rows do not make a full grid of {ncols} x values by {nrows} y values",
                points.len()
            ));
        }
        let cell = (xs[ncols - 1] - xs[0]) / (ncols - 1) as f64;
        let even = |c: &[f64]| {
            (c.iter().enumerate()).all(|(i, v)| (v - c[0] - i as f64 * cell).abs() < 1e-3 * cell)
        };
        if !(cell > 0.0 && even(&xs) && even(&ys)) {
            return Err(format!(
                "the grid is not evenly spaced with one spacing in x and y ({cell} in x)"
            ));
        }
        let origin = DVec2::new(xs[0], ys[0]);
        let mut values = vec![f64::NAN; ncols * nrows];
        for &(x, y, z) in &points {
            let i = ((x - origin.x) / cell).round() as usize;
            let j = ((y - origin.y) / cell).round() as usize;
            values[j * ncols + i] = z;
        }
        if values.iter().any(|v| v.is_nan()) {
            return Err("some grid points are given twice and others not at all".into());
        }
        Ok(Self::new(ncols, nrows, origin, cell, values))
    }

    /// Reads `path`, a GeoTIFF or an ESRI ASCII grid (with the `.prj` beside it); the
    /// error says which line or tag is wrong and why.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
        if geotiff::is_tiff(&bytes) {
            return geotiff::decode(&bytes);
        }
        let raster = Self::parse(&text_of(bytes, "an ESRI ASCII grid or a GeoTIFF")?)?;
        Ok(raster.with_crs(Crs::beside(path)?))
    }

    /// Parses ESRI ASCII grid text; errors say where.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let mut header = std::collections::HashMap::new();
        let mut first_data = None;
        for (n, line) in lines.by_ref() {
            let mut words = line.split_whitespace();
            let key = words.next().unwrap_or_default().to_ascii_lowercase();
            if key.parse::<f64>().is_ok() {
                first_data = Some((n, line));
                break;
            }
            let value: f64 = words
                .next()
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("line {}: {key} needs a number", n + 1))?;
            header.insert(key, value);
        }
        let get = |k: &str| header.get(k).copied();
        let need = |k: &str| get(k).ok_or_else(|| format!("header has no {k}"));
        let count = |k: &str| -> Result<usize, String> {
            let v = need(k)?;
            if v >= 1.0 && v.fract() == 0.0 {
                Ok(v as usize)
            } else {
                Err(format!("{k} must be a positive whole number, got {v}"))
            }
        };
        let (ncols, nrows) = (count("ncols")?, count("nrows")?);
        let cell = need("cellsize")?;
        if !(cell.is_finite() && cell > 0.0) {
            return Err(format!("cellsize must be positive, got {cell}"));
        }
        let corner = |axis: &str| -> Result<f64, String> {
            match (
                get(&format!("{axis}llcorner")),
                get(&format!("{axis}llcenter")),
            ) {
                (Some(c), None) => Ok(c + 0.5 * cell),
                (None, Some(c)) => Ok(c),
                _ => Err(format!(
                    "header needs one of {axis}llcorner, {axis}llcenter"
                )),
            }
        };
        let origin = DVec2::new(corner("x")?, corner("y")?);
        let nodata = get("nodata_value");
        // Each value takes two bytes at least: a header that promises more than the text
        // can hold is wrong, and must not be allocated for.
        let size = (ncols.checked_mul(nrows)).filter(|&n| n <= text.len() / 2 + 1);
        let Some(size) = size else {
            return Err(format!(
                "ncols = {ncols} by nrows = {nrows} is more values than the file's {} bytes hold",
                text.len()
            ));
        };
        let mut values = vec![f64::NAN; size];
        let mut row = 0;
        for (n, line) in first_data.into_iter().chain(lines) {
            if row == nrows {
                return Err(format!("line {}: more than nrows = {nrows} rows", n + 1));
            }
            let cells: Vec<&str> = line.split_whitespace().collect();
            if cells.len() != ncols {
                return Err(format!(
                    "line {}: {} values where ncols = {ncols}",
                    n + 1,
                    cells.len()
                ));
            }
            let south_row = nrows - 1 - row;
            for (col, word) in cells.iter().enumerate() {
                let v: f64 = word
                    .parse()
                    .map_err(|_| format!("line {}: {word:?} is not a number", n + 1))?;
                values[south_row * ncols + col] = if Some(v) == nodata { f64::NAN } else { v };
            }
            row += 1;
        }
        if row != nrows {
            return Err(format!("{row} rows where nrows = {nrows}"));
        }
        Ok(Self::new(ncols, nrows, origin, cell, values))
    }

    /// Outer corners of the raster (cell edges).
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let half = DVec2::splat(0.5 * self.cell);
        let size = DVec2::new(self.ncols as f64 - 1.0, self.nrows as f64 - 1.0) * self.cell;
        (self.origin - half, self.origin + size + half)
    }

    /// Whether p lies on the raster, edges included (to a round-off of the cell size).
    pub fn covers(&self, p: DVec2) -> bool {
        let (lo, hi) = self.bounds();
        let slack = DVec2::splat(1e-9 * self.cell);
        p.cmpge(lo - slack).all() && p.cmple(hi + slack).all()
    }

    /// Bilinear interpolation between cell centres, holding the edge values over the outer
    /// half cell and beyond.
    pub fn sample(&self, p: DVec2) -> Result<f64, NoData> {
        let s = (p - self.origin) / self.cell;
        let axis = |s: f64, n: usize| {
            let s = s.clamp(0.0, n as f64 - 1.0);
            let i = (s.floor() as usize).min(n.saturating_sub(2));
            (i, (s - i as f64).min(1.0), (i + 1).min(n - 1))
        };
        let (i0, fx, i1) = axis(s.x, self.ncols);
        let (j0, fy, j1) = axis(s.y, self.nrows);
        let at = |i: usize, j: usize| {
            let v = self.values[j * self.ncols + i];
            if v.is_nan() {
                Err(NoData {
                    row: self.nrows - 1 - j,
                    col: i,
                    centre: self.origin + self.cell * DVec2::new(i as f64, j as f64),
                })
            } else {
                Ok(v)
            }
        };
        let south = at(i0, j0)? * (1.0 - fx) + at(i1, j0)? * fx;
        let north = at(i0, j1)? * (1.0 - fx) + at(i1, j1)? * fx;
        Ok(south * (1.0 - fy) + north * fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: &str = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 10\ncellsize 2\nNODATA_value -9999\n1 2 3\n4 5 -9999\n";

    #[test]
    fn reads_rows_from_the_north_and_interpolates() {
        let r = Raster::parse(GRID).unwrap();
        assert_eq!(r.origin, DVec2::new(1.0, 11.0));
        assert_eq!(r.bounds(), (DVec2::new(0.0, 10.0), DVec2::new(6.0, 14.0)));
        // South row is 4 5 -9999, north row 1 2 3.
        assert_eq!(r.sample(DVec2::new(1.0, 11.0)), Ok(4.0));
        assert_eq!(r.sample(DVec2::new(1.0, 13.0)), Ok(1.0));
        assert_eq!(r.sample(DVec2::new(2.0, 12.0)), Ok(3.0));
        let e = r.sample(DVec2::new(4.5, 11.0)).unwrap_err();
        assert_eq!((e.row, e.col), (1, 2));
    }

    #[test]
    fn a_written_grid_reads_back_the_same() {
        let r = Raster::parse(GRID).unwrap();
        let again = Raster::parse(&r.to_text()).unwrap();
        assert_eq!(
            (again.ncols, again.nrows, again.origin, again.cell),
            (3, 2, r.origin, 2.0)
        );
        for (col, row) in [(0, 0), (1, 0), (0, 1), (2, 1)] {
            assert_eq!(again.value(col, row), r.value(col, row));
        }
        assert!(again.value(2, 0).is_nan(), "no data stays no data");
        let exact = Raster::new(1, 1, DVec2::ZERO, 0.1, vec![0.1 + 0.2]);
        assert_eq!(
            Raster::parse(&exact.to_text()).unwrap().value(0, 0),
            0.1 + 0.2
        );
    }

    #[test]
    fn an_xyz_grid_reads_in_any_order_after_a_header() {
        let text = "x(m) y(m) z(m)\n0 0 1\n0 0.5 2\n1 0 3\n\n1 0.5 4\n0.5 0 5\n0.5 0.5 6\n";
        let r = Raster::parse_xyz(text).unwrap();
        assert_eq!(
            (r.ncols, r.nrows, r.origin, r.cell),
            (3, 2, DVec2::ZERO, 0.5)
        );
        assert_eq!(
            (r.value(0, 0), r.value(1, 0), r.value(2, 1)),
            (1.0, 5.0, 4.0)
        );
        assert_eq!(r.clone().negated().value(2, 1), -4.0);
        assert!(
            Raster::parse_xyz("0 0 1\n1 0 2\n0 1 3\n")
                .unwrap_err()
                .contains("full grid")
        );
        assert!(
            Raster::parse_xyz("0 0 1\n0 1 x\n")
                .unwrap_err()
                .starts_with("line 2:"),
            "a bad row names its line"
        );
        let uneven = "0 0 1\n1 0 1\n3 0 1\n0 1 1\n1 1 1\n3 1 1\n";
        assert!(
            Raster::parse_xyz(uneven)
                .unwrap_err()
                .contains("not evenly spaced")
        );
    }

    #[test]
    fn malformed_grids_say_what_is_wrong() {
        let short = GRID.replace("4 5 -9999\n", "4 5\n");
        assert_eq!(
            Raster::parse(&short).unwrap_err(),
            "line 8: 2 values where ncols = 3"
        );
        let bad = GRID.replace("cellsize 2", "cellsize x");
        assert_eq!(
            Raster::parse(&bad).unwrap_err(),
            "line 5: cellsize needs a number"
        );
        let missing = GRID.replace("yllcorner 10\n", "");
        assert!(Raster::parse(&missing).unwrap_err().contains("yllcorner"));
        // Found by tests/fuzz.rs: a header promising 1e9 columns was allocated for (32 GB)
        // and aborted the process.
        let huge = GRID.replace("ncols 3", "ncols 1e9");
        assert!(
            Raster::parse(&huge)
                .unwrap_err()
                .contains("more values than the file"),
            "{:?}",
            Raster::parse(&huge)
        );
        let overflowing = GRID.replace("ncols 3", "ncols 1e300");
        assert!(Raster::parse(&overflowing).is_err());
    }
}
