//! A scene run with a system of the program's own: a damping zone before the far wall of
//! Ritter's dam break, which relaxes the velocity of the columns in it,
//!
//!     dv/dt += -sigma(x) v,   sigma rising linearly from 0 at `from` to `rate` at `to`,
//!
//! so the bore that the wall reflects comes back weaker. The zone also keeps a state of
//! its own between steps, the energy it has taken out of the flow,
//!
//!     E += dt sum_j m_j sigma(x_j) |v_j|^2   (J per metre of width in 1-D),
//!
//! which the keyframes keep in a section of the plugin's (`PluginState`). The run is
//! recorded, stops cleanly on Ctrl-C, and can be resumed from its last keyframe with the
//! same zone, to the same bytes as a run made in one go.
//!
//!     cargo run --release --example damping_zone -- OUT [--until T]
//!     cargo run --release --example damping_zone -- OUT --resume RUN.mcap [--until T]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use swesph::bevy_ecs::prelude::{IntoScheduleConfigs, Query, Res, ResMut, Resource, With, World};
use swesph::engine::components::{Acceleration, FluidColumn, Mass, Position, Velocity};
use swesph::engine::resources::SimClock;
use swesph::engine::scene::load_scene;
use swesph::engine::schedule::{
    EvaluateForces, ForceStage, Plugin, PluginState, Step, StepStage, add_systems,
};
use swesph::run::{RunOptions, resume, run_scene, stop_on_signals};

/// The zone: x from `from` to `to` (m), the relaxation rate at its far end (1/s).
#[derive(Resource, Clone, Copy)]
struct DampingZone {
    from: f64,
    to: f64,
    rate: f64,
}

impl DampingZone {
    /// sigma(x): 0 before the zone, rising linearly across it.
    fn sigma(&self, x: f64) -> f64 {
        self.rate * ((x - self.from) / (self.to - self.from)).clamp(0.0, 1.0)
    }
}

/// A source term: it only adds to the accelerations, in `ForceStage::SourceTerms`.
fn damp_velocities(
    zone: Res<DampingZone>,
    mut fluid: Query<(&Position, &Velocity, &mut Acceleration), With<FluidColumn>>,
) {
    for (x, v, mut a) in &mut fluid {
        a.0 -= zone.sigma(x.0.x) * v.0;
    }
}

/// The energy the zone has taken out of the flow so far (J, per metre in 1-D).
#[derive(Resource, Default)]
struct AbsorbedEnergy(f64);

/// After each step: the zone's work on the columns over the step just taken.
fn count_absorbed_energy(
    zone: Res<DampingZone>,
    clock: Res<SimClock>,
    mut absorbed: ResMut<AbsorbedEnergy>,
    fluid: Query<(&Position, &Velocity, &Mass), With<FluidColumn>>,
) {
    let power: f64 = (fluid.iter())
        .map(|(x, v, m)| m.0 * zone.sigma(x.0.x) * v.0.length_squared())
        .sum();
    absorbed.0 += clock.dt * power;
}

/// The plugin: the zone as a resource, the source term in its set, the energy count
/// after each step, and the count as the plugin's keyframe section.
struct DampingZonePlugin(DampingZone);

impl Plugin for DampingZonePlugin {
    fn build(&self, world: &mut World) {
        world.insert_resource(self.0);
        world.init_resource::<AbsorbedEnergy>();
        add_systems(
            world,
            EvaluateForces,
            damp_velocities.in_set(ForceStage::SourceTerms),
        );
        add_systems(
            world,
            Step,
            count_absorbed_energy.in_set(StepStage::Diagnostics),
        );
    }

    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }
}

impl PluginState for DampingZonePlugin {
    fn name(&self) -> &'static str {
        "damping_zone"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        serde_json::json!({ "absorbed_energy": world.resource::<AbsorbedEnergy>().0 })
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        let energy = saved["absorbed_energy"]
            .as_f64()
            .ok_or("damping_zone: no absorbed_energy")?;
        world.resource_mut::<AbsorbedEnergy>().0 = energy;
        Ok(())
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first().map(PathBuf::from) else {
        bail!("usage: damping_zone OUT [--until T] [--resume RUN.mcap]");
    };
    let flag = |name: &str| {
        let at = args.iter().position(|a| a == name)?;
        args.get(at + 1).cloned()
    };
    let until = match flag("--until") {
        Some(t) => Some(t.parse::<f64>().context("--until takes seconds")?),
        None => None,
    };
    let options = RunOptions {
        out,
        until,
        // 1 cm columns: 500 of them, a few seconds of computing for 16 s of flow.
        dx: Some(0.01),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        stop: Some(stop_on_signals()?),
        plugins: vec![Arc::new(DampingZonePlugin(DampingZone {
            from: 9.0,
            to: 10.0,
            rate: 2.0,
        }))],
        ..RunOptions::default()
    };
    let summary = match flag("--resume") {
        // The same plugin again: the resumed run continues as the first would have.
        Some(log) => resume(Path::new(&log), &options)?,
        None => {
            let scene_path =
                Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_dry_1d.ron");
            let (scene, text) = load_scene(&scene_path)?;
            run_scene(scene, &text, &options)?
        }
    };
    println!(
        "{}: {} steps to t = {} s; wrote {}",
        summary.scene,
        summary.steps,
        summary.simulated_time,
        options.out.join("run.mcap").display()
    );
    Ok(())
}
