//! A source term of the program's own, which a scene names: the drag of emergent
//! vegetation (rigid stems standing through the water) in a band across the channel,
//!
//!     dv/dt += -(1/2) C_D a |v| v   for band.0 <= x <= band.1,
//!
//! with C_D the stems' drag coefficient and a their frontal area per unit volume (1/m):
//! the drag force per unit bed area (1/2) rho_w C_D a d |v| v over the column's mass per
//! unit area rho_w d. `examples/vegetation.ron` asks for it,
//!
//!     source_terms: [Custom(name: "vegetation", params: (band: (6.5, 8.5), drag: 1.0, frontal_area: 2.0))]
//!
//! and this program registers the term under that name, so that its `run` hands it the
//! parameters. The term keeps a state of its own between steps, the energy the stems
//! have taken out of the flow,
//!
//!     E += dt sum_j m_j (1/2) C_D a |v_j|^3   (J per metre of width in 1-D),
//!
//! which the keyframes keep in a section of the plugin's (`PluginState`). The run is
//! recorded, stops cleanly on Ctrl-C, and resumes from its last keyframe with the same
//! term to the same bytes as a run made in one go.
//!
//!     cargo run --release --example vegetation -- SCENE OUT [--until T]
//!     cargo run --release --example vegetation -- RUN.mcap OUT --resume [--until T]

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;
use swesph::bevy_ecs::prelude::{IntoScheduleConfigs, Query, Res, ResMut, Resource, With, World};
use swesph::engine::components::{Acceleration, FluidColumn, Mass, Position, Velocity};
use swesph::engine::resources::SimClock;
use swesph::engine::scene::load_scene;
use swesph::engine::schedule::{EvaluateForces, Plugin, PluginState, Step, StepStage, add_systems};
use swesph::run::{RunOptions, resume, run_scene, stop_on_signals};
use swesph::source_terms::{CustomTerms, SceneSourceTerm};

/// The scene's parameters of the term, read from its `params`.
#[derive(Resource, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct Vegetation {
    /// Where the stems stand along x (m).
    band: (f64, f64),
    /// C_D.
    drag: f64,
    /// a (m^2 of stem face per m^3 of water, 1/m).
    frontal_area: f64,
}

impl Vegetation {
    /// The parameters in range, or `field: what` is wrong.
    fn check(&self) -> Result<(), String> {
        let (from, to) = self.band;
        if !(from.is_finite() && to.is_finite() && from < to) {
            return Err(format!(
                "band: must run from a lower x to a higher one (m), got ({from}, {to})"
            ));
        }
        for (field, value) in [("drag", self.drag), ("frontal_area", self.frontal_area)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!("{field}: must be 0 or more, got {value}"));
            }
        }
        Ok(())
    }

    /// The drag rate per unit speed, (1/2) C_D a (1/m), inside the band; 0 outside.
    fn rate(&self, x: f64) -> f64 {
        match (self.band.0..=self.band.1).contains(&x) {
            true => 0.5 * self.drag * self.frontal_area,
            false => 0.0,
        }
    }
}

/// The source term: it only adds to the accelerations, in its set.
fn add_vegetation_drag(
    stems: Res<Vegetation>,
    mut fluid: Query<(&Position, &Velocity, &mut Acceleration), With<FluidColumn>>,
) {
    for (x, v, mut a) in &mut fluid {
        a.0 -= stems.rate(x.0.x) * v.0.length() * v.0;
    }
}

/// The energy the stems have taken out of the flow so far (J, per metre in 1-D).
#[derive(Resource, Default)]
struct DissipatedEnergy(f64);

/// After each step: the drag's work on the columns over the step just taken.
fn count_dissipated_energy(
    stems: Res<Vegetation>,
    clock: Res<SimClock>,
    mut dissipated: ResMut<DissipatedEnergy>,
    fluid: Query<(&Position, &Velocity, &Mass), With<FluidColumn>>,
) {
    let power: f64 = (fluid.iter())
        .map(|(x, v, m)| m.0 * stems.rate(x.0.x) * v.0.length().powi(3))
        .sum();
    dissipated.0 += clock.dt * power;
}

/// The plugin: the parameters as a resource, the drag in the set the scene's order gives
/// it, the energy count after each step, and the count as the plugin's keyframe section.
struct VegetationPlugin {
    stems: Vegetation,
    set: SceneSourceTerm,
}

impl Plugin for VegetationPlugin {
    fn build(&self, world: &mut World) {
        world.insert_resource(self.stems);
        world.init_resource::<DissipatedEnergy>();
        add_systems(world, EvaluateForces, add_vegetation_drag.in_set(self.set));
        add_systems(
            world,
            Step,
            count_dissipated_energy.in_set(StepStage::Diagnostics),
        );
    }

    fn state(&self) -> Option<&dyn PluginState> {
        Some(self)
    }
}

impl PluginState for VegetationPlugin {
    fn name(&self) -> &'static str {
        "vegetation"
    }

    fn save(&self, world: &mut World) -> serde_json::Value {
        serde_json::json!({ "dissipated_energy": world.resource::<DissipatedEnergy>().0 })
    }

    fn restore(&self, world: &mut World, saved: &serde_json::Value) -> Result<(), String> {
        let energy = saved["dissipated_energy"]
            .as_f64()
            .ok_or("vegetation: no dissipated_energy")?;
        world.resource_mut::<DissipatedEnergy>().0 = energy;
        Ok(())
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage =
        "usage: vegetation SCENE OUT [--until T] | vegetation RUN.mcap OUT --resume [--until T]";
    let until_at = args.iter().position(|a| a == "--until");
    let until = match until_at.map(|i| args.get(i + 1)) {
        Some(Some(t)) => Some(t.parse::<f64>().context("--until takes seconds")?),
        Some(None) => bail!("{usage}"),
        None => None,
    };
    let resuming = args.iter().any(|a| a == "--resume");
    let positional: Vec<&String> = (args.iter().enumerate())
        .filter(|&(i, a)| a != "--resume" && until_at.is_none_or(|u| i != u && i != u + 1))
        .map(|(_, a)| a)
        .collect();
    let [from, out] = positional.as_slice() else {
        bail!("{usage}");
    };
    let mut terms = CustomTerms::default();
    terms.register("vegetation", |stems: Vegetation, set| {
        stems.check()?;
        Ok(VegetationPlugin { stems, set })
    });
    let from = Path::new(from.as_str());
    let options = RunOptions {
        out: PathBuf::from(out),
        until,
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        stop: Some(stop_on_signals()?),
        source_terms: terms,
        scene_folder: from.parent().unwrap_or(Path::new(".")).to_path_buf(),
        ..RunOptions::default()
    };
    let summary = if resuming {
        // The same term again: the resumed run continues as the first would have.
        resume(from, &options)?
    } else {
        let (scene, text) = load_scene(from)?;
        // Its parameters read as the term's, before anything is written.
        (options.source_terms.check(&scene, from)).map_err(anyhow::Error::msg)?;
        run_scene(scene, &text, &options)?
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
