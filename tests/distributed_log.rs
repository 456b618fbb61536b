//! The log of a run on several ranks (E15), ranks as threads: rank 0 writes one process's
//! log byte for byte (every frame, diagnostic, gauge sample and keyframe) and summary,
//! and a keyframe written on 3 ranks resumes on 2 and on one process to the same bytes.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use swesph::distributed::Transport;
use swesph::run::{RunOptions, Summary, resume, resume_on_ranks, run_scene, run_scene_on_ranks};
use swesph::source_terms::CustomTerms;
use swesph_engine::scene::Scene;

fn options(out: &Path) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: Some(1),
        // No keyframe the wall clock asks for: the logs hold the scene's alone.
        checkpoint_every: Some(1e9),
        scene_folder: Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"),
        command_line: "test".into(),
        ..RunOptions::default()
    }
}

/// Runs `go(transport)` on `ranks` ranks as threads; rank 0's summary, the others
/// checked to return none.
fn on_ranks(
    ranks: usize,
    go: impl Fn(Arc<dyn Transport>) -> anyhow::Result<Option<Summary>> + Sync,
) -> Summary {
    let mut summaries: Vec<Option<Summary>> =
        common::on_thread_ranks(ranks, |t| go(t).unwrap_or_else(|e| panic!("{e:#}")));
    assert!(summaries[1..].iter().all(Option::is_none));
    summaries.swap_remove(0).expect("rank 0's summary")
}

fn scratch(name: &str) -> PathBuf {
    common::cli::scratch(name)
}

/// One process, then 2 and 3 ranks: the same log; the 3 ranks' resumed on 2 ranks and
/// on one process: the same log again.
fn same_log_on_any_number_of_ranks(
    name: &str,
    text: &str,
    scene: Scene,
    resume_to: f64,
) -> Summary {
    same_log_with_terms(name, text, scene, resume_to, &CustomTerms::default())
}

/// [`same_log_on_any_number_of_ranks`] with the program's own source terms.
fn same_log_with_terms(
    name: &str,
    text: &str,
    scene: Scene,
    resume_to: f64,
    terms: &CustomTerms,
) -> Summary {
    let options = |out: &Path| RunOptions {
        source_terms: terms.clone(),
        ..options(out)
    };
    let dir = scratch(&format!("distributed_log_{name}"));
    let one = dir.join("one");
    let summary = run_scene(scene.clone(), text, &options(&one)).unwrap();
    for ranks in [2, 3] {
        let out = dir.join(format!("ranks{ranks}"));
        let opts = options(&out);
        let on = on_ranks(ranks, |t| run_scene_on_ranks(scene.clone(), text, &opts, t));
        let counts = common::same_logs(&one.join("run.mcap"), &out.join("run.mcap"));
        println!(
            "{name} on {ranks} ranks: the same {} frames, {} diagnostics, {} gauge samples and {} keyframes as one process, {} steps",
            counts[0], counts[1], counts[2], counts[3], on.steps
        );
        assert!(
            counts[3] >= 2,
            "{name}: keyframes on the way and at the end"
        );
        assert_eq!(on.ranks, ranks);
        assert_eq!(summary.ranks, 1);
        assert_eq!(
            (on.steps, on.particle_steps, on.fluid_particles),
            (
                summary.steps,
                summary.particle_steps,
                summary.fluid_particles
            )
        );
        assert_eq!(on.mass_final.to_bits(), summary.mass_final.to_bits());
        assert_eq!(on.safeguards, summary.safeguards);
        assert_eq!(
            common::json(&on.mass_budget),
            common::json(&summary.mass_budget)
        );
        assert_eq!(
            common::json(&on.refinement),
            common::json(&summary.refinement)
        );
    }
    let log = dir.join("ranks3").join("run.mcap");
    let (on, counts) = resumed_alike(&dir, &log, options(&dir.join("resumed_one")), resume_to);
    println!(
        "{name}: the 3 ranks' keyframe at t = {} s resumed to {resume_to} s on 2 ranks and on one process: the same {} frames",
        on.resumed_from.unwrap().time,
        counts[0]
    );
    summary
}

/// Resumes `log` to `until` on one process (into `later.out`) and on 2 ranks (into
/// `dir`/resumed_ranks2), checks that both logs are the same bytes and take the same
/// steps, and gives the ranks' summary and the logs' counts ([`common::same_logs`]).
fn resumed_alike(
    dir: &Path,
    log: &Path,
    mut later: RunOptions,
    until: f64,
) -> (Summary, [usize; 4]) {
    later.until = Some(until);
    let one = later.out.join("run.mcap");
    let resumed = resume(log, &later).unwrap();
    later.out = dir.join("resumed_ranks2");
    let on = on_ranks(2, |t| resume_on_ranks(log, &later, t));
    let counts = common::same_logs(&one, &later.out.join("run.mcap"));
    assert_eq!(on.steps, resumed.steps);
    (on, counts)
}

#[test]
fn ritter_logs_the_same_bytes_on_any_number_of_ranks() {
    let mut scene = common::with(common::scene("dam_break_dry_1d.ron"), Some(0.02), Some(1.0));
    scene.outputs.keyframe_interval = Some(0.4);
    same_log_on_any_number_of_ranks("ritter", &scene_text("dam_break_dry_1d.ron"), scene, 1.5);
}

/// The issue's case: a run made on 4 ranks resumes on 2 to one process's bytes, and on
/// one process.
#[test]
fn a_run_made_on_four_ranks_resumes_on_two() {
    let mut scene = common::with(common::scene("dam_break_dry_1d.ron"), Some(0.02), Some(1.0));
    scene.outputs.keyframe_interval = Some(0.4);
    let text = scene_text("dam_break_dry_1d.ron");
    let dir = scratch("distributed_log_four_to_two");
    let (one, four) = (dir.join("one"), dir.join("ranks4"));
    run_scene(scene.clone(), &text, &options(&one)).unwrap();
    let opts = options(&four);
    on_ranks(4, |t| run_scene_on_ranks(scene.clone(), &text, &opts, t));
    common::same_logs(&one.join("run.mcap"), &four.join("run.mcap"));
    let log = four.join("run.mcap");
    let (on, counts) = resumed_alike(&dir, &log, options(&dir.join("resumed_one")), 1.5);
    println!(
        "Ritter on 4 ranks, its keyframe at t = {} s resumed to 1.5 s on 2 ranks and on one process: the same {} frames and {} keyframes, {} steps",
        on.resumed_from.unwrap().time,
        counts[0],
        counts[3],
        on.steps
    );
    assert!(counts[0] > 1 && on.steps > 0);
}

#[test]
fn the_raster_scene_logs_the_same_bytes_on_any_number_of_ranks() {
    let mut scene = common::with(common::scene("dem_example.ron"), Some(0.05), Some(0.3));
    scene.outputs.maps.clear();
    scene.outputs.keyframe_interval = Some(0.15);
    same_log_on_any_number_of_ranks("raster", &scene_text("dem_example.ron"), scene, 0.4);
}

#[test]
fn a_gate_and_a_piston_log_the_same_bytes_on_any_number_of_ranks() {
    // Keyframes before and after the gate opens at 0.5 s; the 3 ranks' last, at 0.9 s,
    // resumes with the gate gone.
    let gate = r#"Scene(version: 1, name: "gate", dimension: 1,
        numerics: (particle_spacing: 0.02),
        fluid: [(shape: Box(min: (0.0, 0.0), max: (5.0, 0.0)), depth: 0.1)],
        walls: [Box(min: (-0.1, 0.0), max: (0.0, 0.0)), Box(min: (10.0, 0.0), max: (10.1, 0.0))],
        gates: [(shape: Box(min: (5.0, 0.0), max: (5.1, 0.0)), opens_at: 0.5)],
        end_time: 0.9,
        outputs: (frame_interval: 0.3, keyframe_interval: 0.4))"#;
    same_log_on_any_number_of_ranks("gate", gate, common::parse(gate), 1.2);
    let mut piston = common::with(common::scene("piston_bore_1d.ron"), Some(0.04), Some(0.6));
    piston.outputs.keyframe_interval = Some(0.25);
    let text = scene_text("piston_bore_1d.ron");
    same_log_on_any_number_of_ranks("piston", &text, piston, 0.9);
}

#[test]
fn open_boundaries_log_the_same_bytes_on_any_number_of_ranks() {
    // Columns come in at a level and leave through a non-reflecting end; the mass budget
    // is in every keyframe.
    let file = "open_channel_level_1d.ron";
    let mut scene = common::with(common::scene(file), Some(0.02), Some(2.0));
    scene.outputs.keyframe_interval = Some(0.7);
    same_log_on_any_number_of_ranks("level", &scene_text(file), scene, 3.0);
    let file = "hydrograph_channel_2d.ron";
    let mut scene = common::with(common::scene(file), Some(0.2), Some(1.0));
    scene.outputs.keyframe_interval = Some(0.4);
    same_log_on_any_number_of_ranks("hydrograph", &scene_text(file), scene, 1.5);
}

#[test]
fn split_and_merged_columns_log_the_same_bytes_on_any_number_of_ranks() {
    let file = "dam_break_dry_1d_refined.ron";
    let mut scene = common::with(common::scene(file), Some(0.02), Some(2.0));
    scene.outputs.keyframe_interval = Some(0.7);
    let summary = same_log_on_any_number_of_ranks("splitting", &scene_text(file), scene, 3.0);
    let refined = summary.refinement.expect("a refinement report");
    println!(
        "splitting: {} splits, {} merges",
        refined.splits, refined.merges
    );
    assert!(refined.splits > 0);
    let text = common::film("resolution: (split_above: 100, merge_below: 0.5),");
    let mut scene = common::with(common::parse(&text), None, Some(0.5));
    scene.outputs.keyframe_interval = Some(0.2);
    let summary = same_log_on_any_number_of_ranks("merging", &text, scene, 0.8);
    let refined = summary.refinement.expect("a refinement report");
    println!(
        "merging: {} splits, {} merges",
        refined.splits, refined.merges
    );
    assert!(refined.merges > 0);
}

#[test]
fn a_custom_source_term_logs_the_same_bytes_on_any_number_of_ranks() {
    // A dam break in a closed box, pushed sideways by the program's own term.
    let text = r#"Scene(version: 1, name: "push", dimension: 2,
        numerics: (particle_spacing: 0.02),
        fluid: [(shape: Box(min: (0.0, 0.0), max: (0.5, 0.5)), depth: 0.1)],
        walls: [
            Box(min: (-0.1, -0.1), max: (1.1, 0.0)), Box(min: (-0.1, 0.5), max: (1.1, 0.6)),
            Box(min: (-0.1, 0.0), max: (0.0, 0.5)), Box(min: (1.0, 0.0), max: (1.1, 0.5)),
        ],
        source_terms: [LinearFriction(k: 0.1), Custom(name: "push", params: (x: 0.5, y: 0.2))],
        end_time: 0.4,
        outputs: (frame_interval: 0.1, keyframe_interval: 0.15))"#;
    let terms = common::push_term(|_| {});
    same_log_with_terms("push", text, common::parse(text), 0.6, &terms);
}

fn scene_text(file: &str) -> String {
    std::fs::read_to_string(Path::new("scenes").join(file)).unwrap()
}

/// A program's plugin that counts the steps, as its keyframe section.
struct StepCount;

#[derive(swesph::bevy_ecs::prelude::Resource, Default)]
struct Steps(u64);

impl swesph::engine::schedule::Plugin for StepCount {
    fn build(&self, world: &mut swesph::bevy_ecs::world::World) {
        world.init_resource::<Steps>();
    }
    fn state(&self) -> Option<&dyn swesph::engine::schedule::PluginState> {
        Some(self)
    }
}

impl swesph::engine::schedule::PluginState for StepCount {
    fn name(&self) -> &'static str {
        "step_count"
    }
    fn save(&self, world: &mut swesph::bevy_ecs::world::World) -> serde_json::Value {
        serde_json::json!(world.resource::<Steps>().0)
    }
    fn restore(
        &self,
        world: &mut swesph::bevy_ecs::world::World,
        saved: &serde_json::Value,
    ) -> Result<(), String> {
        world.resource_mut::<Steps>().0 = saved.as_u64().ok_or("a count")?;
        Ok(())
    }
}

#[test]
fn a_program_plugin_with_state_on_ranks_is_refused_in_one_line() {
    let scene = common::with(common::scene("dam_break_dry_1d.ron"), Some(0.02), Some(0.5));
    let dir = scratch("distributed_log_plugin");
    let mut opts = options(&dir.join("out"));
    opts.plugins = vec![Arc::new(StepCount)];
    let errors: Vec<String> = common::on_thread_ranks(2, |t| {
        format!(
            "{:#}",
            run_scene_on_ranks(scene.clone(), "", &opts, t).unwrap_err()
        )
    });
    println!("{}", errors[0]);
    assert!(errors[0].contains("keeps state of its own") && !errors[0].contains('\n'));
    assert!(!dir.join("out").exists(), "nothing written");
}

#[test]
fn flood_maps_and_run_up_on_ranks_are_one_process_bytes() {
    let dir = scratch("distributed_log_maps");
    let cases = [
        (
            "dem_example.ron",
            0.05,
            0.3,
            "the raster scene's six flood maps",
        ),
        (
            "solitary_wave_beach.ron",
            0.04,
            4.0,
            "the run-up on a beach",
        ),
    ];
    for (file, dx, until, name) in cases {
        let scene = common::with(common::scene(file), Some(dx), Some(until));
        let text = scene_text(file);
        let one = dir.join(format!("{file}-one"));
        let summary = run_scene(scene.clone(), &text, &options(&one)).unwrap();
        let three = dir.join(format!("{file}-three"));
        let opts = options(&three);
        let on = on_ranks(3, |t| run_scene_on_ranks(scene.clone(), &text, &opts, t));
        common::same_logs(&one.join("run.mcap"), &three.join("run.mcap"));
        assert_eq!(common::json(&on.runup), common::json(&summary.runup));
        assert_eq!(common::json(&on.maps), common::json(&summary.maps));
        let files: Vec<&String> = summary.maps.iter().flat_map(|m| &m.files).collect();
        for f in &files {
            let read = |d: &Path| std::fs::read(d.join(f)).unwrap();
            assert!(read(&one) == read(&three), "{name}: {f} differs");
        }
        println!(
            "{name} on 3 ranks: the same log, {} map files byte for byte, run-up {:?}",
            files.len(),
            on.runup
                .iter()
                .map(|r| r.reached.map(|p| p.elevation))
                .collect::<Vec<_>>()
        );
    }
}
