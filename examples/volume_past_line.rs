//! Reads a recorded run and computes, frame by frame, the volume of water past the line
//! x = X (per metre of width in 1-D: m^2; in 2-D: m^3), then the mean discharge across
//! the line between two times as the change of that volume over the time between them.
//!
//!     cargo run --release --example volume_past_line -- RUN.mcap X [FROM TO]
//!
//! The volumes are water by depth, as every report of swesph gives them: a column's mass
//! over rho_w times the lattice kernel sum its mass was divided by (docs/method.md, "The
//! initial lattice and its masses"). For Ritter's dam break with the line at the dam
//! (X = 5 m) the discharge is then (8/27) d0 sqrt(g d0).

use std::path::Path;

use anyhow::{Context, Result, bail};
use swesph::engine::record::{ParticleFrame, RunLog};
use swesph::engine::resources::Physics;
use swesph::engine::scene::{Discretisation, parse_scene_layout};

/// The volume of water beyond the line: each column holds V_j = m_j S / rho_w (`per_kg`
/// is S / rho_w) over an area A_j = V_j / d_j, taken as a square (a segment in 1-D) of
/// side l_j = A_j^(1/D) centred on the column, of which the part beyond x counts.
/// Counting whole columns instead would step by a column's volume as each one crosses.
fn volume_past(frame: &ParticleFrame, x: f64, dimension: usize, per_kg: f64) -> f64 {
    (0..frame.x.len())
        .map(|j| {
            let volume = frame.mass[j] * per_kg;
            let side = (volume / frame.depth[j]).powf(1.0 / dimension as f64);
            let beyond = ((frame.x[j] + side / 2.0 - x) / side).clamp(0.0, 1.0);
            beyond * volume
        })
        .sum()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, what: &str| -> Result<f64> {
        let text = args.get(i).with_context(|| format!("missing {what}"))?;
        text.parse()
            .with_context(|| format!("{what}: {text:?} is not a number"))
    };
    if args.len() != 2 && args.len() != 4 {
        bail!("usage: volume_past_line RUN.mcap X [FROM TO]");
    }
    let log = RunLog::read(Path::new(&args[0]))?;
    let line = number(1, "X")?;
    // The scene as run, which the log records, gives the dimension.
    let scene = (log.metadata.get("scene"))
        .and_then(|m| m.get("as_run"))
        .context("the log does not record its scene")?;
    let scene = parse_scene_layout(scene, "the log's scene")?;
    let physics = Physics::new(scene.dimension, scene.gravity);
    let per_kg =
        Discretisation::of(&scene, &physics.kernel).water_volume(1.0, physics.water_density);
    println!("t,volume");
    let series: Vec<(f64, f64)> = (log.frames.iter())
        .map(|f| (f.time, volume_past(f, line, scene.dimension, per_kg)))
        .collect();
    for (t, v) in &series {
        println!("{t},{v}");
    }
    if args.len() == 4 {
        let (from, to) = (number(2, "FROM")?, number(3, "TO")?);
        let at = |t: f64| {
            (series.iter())
                .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
                .copied()
                .expect("a run log holds frames")
        };
        let ((t0, v0), (t1, v1)) = (at(from), at(to));
        println!(
            "discharge {} from t = {t0} to {t1} s",
            (v1 - v0) / (t1 - t0)
        );
    }
    Ok(())
}
