//! What a scene will cost before any particle exists: particles from the regions'
//! areas, memory and log size from per-particle costs measured on this project's
//! scenes, so that a run too big for its machine is refused before it allocates.

use super::{FrameField, Precision, Scene, bed_grid};

/// A field and what is wrong with it.
type Problem = (String, String);

/// Bytes of memory per fluid column, wall particle and bed particle, and a run's own
/// (measured: peak resident memory of the radial dam break at 7.9k and 31k columns, and
/// of the obstacle scene at dx 0.02 and 0.01 m, with 65k-252k columns, 36k-149k wall
/// and 0.36M-1.4M bed particles; within 8 % of each).
const MEMORY_PER_FLUID: f64 = 1_900.0;
const MEMORY_PER_WALL: f64 = 1_000.0;
const MEMORY_PER_BED: f64 = 300.0;
const MEMORY_BASE: f64 = 10e6;
/// Log bytes per value a frame records of a column (x, y and the scene's fields), in
/// f32 and in f64, compressed (measured in f32: 1.6 B on the radial dam break, 2.6 B on
/// the DEM basin, 3.5 B on Monai: still water compresses, moving water hardly), and per
/// fluid column in a keyframe (its walls' and lists' share included: 57 B on the radial
/// dam break, 89 B on the DEM basin).
const LOG_PER_F32_VALUE: f64 = 2.5;
const LOG_PER_F64_VALUE: f64 = 6.0;
const LOG_PER_FLUID_KEYFRAME: f64 = 70.0;
/// Log bytes per gauge value (depth, vx, vy of a point; depth, surface, vx, vy of a
/// line's point) per sample.
const LOG_PER_GAUGE_VALUE: f64 = 10.0;

/// A scene's size and cost, estimated from its description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Fluid columns: each region's area over its spacing squared (its length over the
    /// spacing in 1-D), overlaps and dry parts counted.
    pub fluid_particles: f64,
    /// Wall particles: each wall piece's area over dx squared.
    pub wall_particles: f64,
    /// Bed particles: their grid.
    pub bed_particles: f64,
    /// Particle frames the log will hold.
    pub frames: f64,
    /// Gauge samples the log will hold.
    pub gauge_samples: f64,
    /// Peak memory of the run (bytes).
    pub memory_bytes: f64,
    /// The log's size (bytes), keyframes on simulated time included, checkpoints not.
    pub log_bytes: f64,
}

/// How many outputs an interval gives over `end` s: one at each multiple and the last.
fn outputs_over(end: f64, interval: f64) -> f64 {
    if interval > 0.0 {
        (end / interval).floor() + 2.0
    } else {
        2.0
    }
}

impl Scene {
    /// The scene's size and cost; an error where its bed cannot be laid out.
    pub fn estimate(&self) -> Result<Estimate, Problem> {
        let d = self.dimension as i32;
        let dx = self.numerics.particle_spacing;
        let fluid_particles: f64 = (self.fluid.iter())
            .map(|r| r.shape.measure(self.dimension) / r.spacing.unwrap_or(dx).powi(d))
            .fold(0.0, |a, b| a + b);
        let wall_particles: f64 = (self.wall_pieces().iter())
            .map(|(shape, _)| shape.measure(self.dimension) / dx.powi(d))
            .fold(0.0, |a, b| a + b);
        let bed_particles = bed_grid(self)?.map_or(0.0, |g| g.nx as f64 * g.ny as f64);
        let o = &self.outputs;
        let frames = outputs_over(self.end_time, o.frame_interval);
        let gauge_samples = if o.has_gauges() {
            outputs_over(self.end_time, o.gauge_interval.unwrap_or(o.frame_interval))
        } else {
            0.0
        };
        let keyframes = outputs_over(self.end_time, o.keyframe_interval.unwrap_or(0.0)) - 1.0;
        let gauge_values = 3 * o.gauges.len() + 4 * o.lines.iter().map(|l| l.points).sum::<usize>();
        let memory_bytes = MEMORY_BASE
            + MEMORY_PER_FLUID * fluid_particles
            + MEMORY_PER_WALL * wall_particles
            + MEMORY_PER_BED * bed_particles;
        let values = 2
            + (o.fields.iter())
                .map(|f| if *f == FrameField::Velocity { 2 } else { 1 })
                .sum::<usize>();
        let per_value = match o.precision {
            Precision::F32 => LOG_PER_F32_VALUE,
            Precision::F64 => LOG_PER_F64_VALUE,
        };
        let log_bytes = frames * per_value * values as f64 * fluid_particles
            + keyframes * LOG_PER_FLUID_KEYFRAME * fluid_particles
            + gauge_samples * LOG_PER_GAUGE_VALUE * gauge_values as f64;
        Ok(Estimate {
            fluid_particles,
            wall_particles,
            bed_particles,
            frames,
            gauge_samples,
            memory_bytes,
            log_bytes,
        })
    }
}

/// A size in bytes for people: "730 kB", "1.2 GB", "3.4 PB".
pub fn human_bytes(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    if value < 10.0 && unit > 0 {
        format!("{value:.1} {}", units[unit])
    } else {
        format!("{value:.0} {}", units[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::human_bytes;

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(human_bytes(730.0), "730 B");
        assert_eq!(human_bytes(1.234e9), "1.2 GB");
        assert_eq!(human_bytes(3.4e15), "3.4 PB");
        assert_eq!(human_bytes(5e21), "5000 EB");
    }
}
