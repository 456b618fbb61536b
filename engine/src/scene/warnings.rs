//! What a valid scene may still get wrong without a word: gauges where no water can be,
//! open boundaries that face away from the water or sit mid-channel, walls that stop
//! short of a boundary's buffer, a raster in degrees. Each warning names the field.

use glam::DVec2;

use super::{BoundaryFrame, Elevation, Roughness, Scene, domain};
use crate::geometry::format_point as point;

impl Scene {
    /// Every warning about the scene, one line each, starting with the field.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = self.gauges_outside();
        warnings.extend(self.rasters_in_degrees());
        for (i, b) in self.open_boundaries.iter().enumerate() {
            let n = &self.numerics;
            let frame = b.frame(self.dimension, n.particle_spacing, n.h_over_dx);
            warnings.extend(self.boundary_warnings(&frame, &format!("open_boundaries[{i}]")));
        }
        warnings
    }

    /// Rasters whose coordinate system is geographic: swesph reads their coordinates as
    /// metres.
    fn rasters_in_degrees(&self) -> Vec<String> {
        let elevation = match &self.bed.elevation {
            Elevation::Raster { file, grid, .. } => Some(("bed.elevation", file, grid)),
            _ => None,
        };
        let manning = match &self.bed.manning {
            Some(Roughness::Raster { file, grid }) => Some(("bed.manning", file, grid)),
            _ => None,
        };
        let degrees =
            |(field, file, grid): (&str, &String, &Option<std::sync::Arc<super::Raster>>)| {
                let crs = grid.as_ref()?.crs.as_ref()?;
                (crs.is_geographic() == Some(true)).then(|| {
                    format!(
                        "{field}: {file} is in {crs}, in degrees, but is read as metres: \
                     reproject it to a projected system (gdalwarp -t_srs)"
                    )
                })
            };
        elevation
            .into_iter()
            .chain(manning)
            .filter_map(degrees)
            .collect()
    }

    /// Where water can go, for a scene that bounds it: its walls, gates and fluid, its
    /// open boundaries' segments and its bed's extent. None for a scene without walls
    /// or a bed extent, whose water may spread anywhere (the radial dam break).
    fn extent(&self) -> Option<(DVec2, DVec2)> {
        if self.wall_pieces().is_empty() && self.bed.extent.is_none() {
            return None;
        }
        let (mut lo, mut hi) = domain(self);
        let segments = (self.open_boundaries.iter()).flat_map(|b| [b.from, b.to.unwrap_or(b.from)]);
        let bed = (self.bed.extent.iter()).flat_map(|e| [e.min, e.max]);
        for p in segments.chain(bed) {
            (lo, hi) = (lo.min(p), hi.max(p));
        }
        Some((lo, hi))
    }

    /// Point gauges and line gauges' ends outside the extent (by more than dx).
    fn gauges_outside(&self) -> Vec<String> {
        let Some((lo, hi)) = self.extent() else {
            return Vec::new();
        };
        let dx = self.numerics.particle_spacing;
        let outside = |p: DVec2| {
            p.x < lo.x - dx
                || p.x > hi.x + dx
                || (self.dimension == 2 && (p.y < lo.y - dx || p.y > hi.y + dx))
        };
        let span = match self.dimension {
            1 => format!("x {} to {} m", lo.x, hi.x),
            _ => format!("x {} to {}, y {} to {} m", lo.x, hi.x, lo.y, hi.y),
        };
        let o = &self.outputs;
        let points = (o.gauges.iter().enumerate())
            .map(|(i, g)| (format!("outputs.gauges[{i}] ({:?})", g.name), g.position));
        let ends = (o.lines.iter().enumerate()).flat_map(|(i, l)| {
            [("from", l.from), ("to", l.to)]
                .map(|(end, p)| (format!("outputs.lines[{i}].{end} ({:?})", l.name), p))
        });
        (points.chain(ends))
            .filter(|(_, p)| outside(*p))
            .map(|(field, p)| {
                format!(
                    "{field}: {} lies outside the scene's extent ({span}): it reads no water unless some gets there",
                    point(p)
                )
            })
            .collect()
    }

    /// Some fluid region holds p.
    fn wet(&self, p: DVec2) -> bool {
        self.fluid
            .iter()
            .any(|r| r.shape.contains(p, self.dimension))
    }

    /// Some wall piece holds p.
    fn walled(&self, p: DVec2) -> bool {
        (self.wall_pieces().iter()).any(|(w, _)| w.contains(p, self.dimension))
    }

    /// An open boundary facing away from the water, with water on both sides, or with a
    /// wall beside an end that stops short of its buffer.
    fn boundary_warnings(&self, f: &BoundaryFrame, field: &str) -> Vec<String> {
        let dx = self.numerics.particle_spacing;
        let middle = f.origin + 0.5 * f.length * f.along;
        let ahead = self.wet(middle + dx * f.normal);
        let behind = self.wet(middle - (f.buffer + dx) * f.normal);
        let mut warnings = Vec::new();
        match (ahead, behind) {
            (false, true) => warnings.push(format!(
                "{field}.inward: {} points away from the water: the fluid lies behind the boundary, on the side its buffer takes",
                point(f.normal)
            )),
            (true, true) => warnings.push(format!(
                "{field}: water lies on both sides of it (at {}): a boundary belongs at the domain's edge, with its buffer outside the water",
                point(middle)
            )),
            _ => {}
        }
        if self.dimension == 2 {
            let ends = [
                (f.origin, -f.along),
                (f.origin + f.length * f.along, f.along),
            ];
            for (end, outward) in ends {
                let beside = end + 0.5 * dx * outward;
                if self.walled(beside + dx * f.normal) && !self.walled(beside - f.buffer * f.normal)
                {
                    warnings.push(format!(
                        "{field}: the wall beside its end {} stops short of its buffer, which reaches {} m behind it: columns there can leave the domain; extend the wall past {}",
                        point(end),
                        f.buffer,
                        point(end - f.buffer * f.normal)
                    ));
                }
            }
        }
        warnings
    }
}
