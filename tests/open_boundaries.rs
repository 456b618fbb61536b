//! Open boundaries (issue 7): an imposed level reaches still water at that level, a
//! discharge runs through the channel, a boundary switches to non-reflecting, and the
//! mass budget of the particles made and removed closes to round-off.

mod common;

use swesph::open_boundaries::OpenBoundaries;
use swesph::simulation::Simulation;
use swesph_engine::record::GaugeSample;
use swesph_engine::resources::MassBudget;
use swesph_engine::scene::{BoundaryCondition, Scene, Switch};

/// Runs `scene` to its end, sampling the gauges every `every` seconds from `from` on;
/// checks the mass budget at every sample.
fn run_sampling(scene: Scene, from: f64, every: f64) -> (Simulation, Vec<GaugeSample>) {
    let mut sim = Simulation::new(scene);
    let (initial, _) = sim.totals();
    let mut samples = Vec::new();
    let mut next = from;
    let mut worst: f64 = 0.0;
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        if sim.clock().time >= next {
            next += every;
            samples.push(sim.gauge_samples().0);
            let (now, _) = sim.totals();
            let b = *sim.world.resource::<MassBudget>();
            worst = worst.max((now - (initial + b.created - b.removed)).abs() / initial);
        }
    }
    let b = *sim.world.resource::<MassBudget>();
    println!(
        "mass budget: {:.4} kg in ({} particles), {:.4} kg out ({} particles), worst relative imbalance {worst:.2e}",
        b.created, b.particles_created, b.removed, b.particles_removed
    );
    assert!(worst < 1e-12, "the mass budget must close: {worst:e}");
    (sim, samples)
}

/// The largest |depth - d| and |velocity| over the samples and gauges.
fn departure(samples: &[GaugeSample], d: f64) -> (f64, f64) {
    samples.iter().fold((0.0f64, 0.0f64), |(dd, dv), s| {
        let depth = s.depth.iter().map(|h| (h - d).abs()).fold(dd, f64::max);
        let speed = (s.vx.iter().zip(&s.vy))
            .map(|(vx, vy)| vx.hypot(*vy))
            .fold(dv, f64::max);
        (depth, speed)
    })
}

#[test]
fn an_imposed_level_fills_the_channel_to_still_water_at_that_level() {
    let (sim, late) = run_sampling(common::scene("open_channel_level_1d.ron"), 15.0, 0.5);
    let (depth, speed) = departure(&late, 0.12);
    println!("t = 15-20 s: |d - 0.12| <= {depth:.2e} m, |v| <= {speed:.2e} m/s");
    assert!(depth < 1e-4 && speed < 1e-3, "{depth} {speed}");
    let b = *sim.world.resource::<MassBudget>();
    assert!(
        b.particles_created > 50 && b.particles_removed > 20,
        "{b:?}"
    );
}

/// At h/dx 1.0 the channel settles only where the columns that enter weigh what those
/// already there do: the interface between columns of different mass is what keeps it
/// moving (with the scene's spacing throughout, |d - 0.12| reaches 3.0e-4 m and |v|
/// 2.6e-3 m/s over t = 15-20 s). Spaced 12 mm, the 0.10 m of water at the start weighs
/// per column what 0.12 m at the buffer's 10 mm does.
#[test]
fn at_h_over_dx_one_an_imposed_level_settles_where_the_columns_weigh_the_same() {
    let mut scene = common::scene("open_channel_level_1d.ron");
    scene.numerics.h_over_dx = 1.0;
    scene.fluid[0].spacing = Some(0.012);
    let (_, late) = run_sampling(scene, 15.0, 0.5);
    let (depth, speed) = departure(&late, 0.12);
    println!(
        "h/dx 1.0, equal column masses, t = 15-20 s: |d - 0.12| <= {depth:.2e} m, |v| <= {speed:.2e} m/s"
    );
    assert!(depth < 1e-5 && speed < 5e-4, "{depth} {speed}");
}

#[test]
fn still_water_at_the_imposed_level_stays_still() {
    let mut scene = common::scene("open_channel_level_1d.ron");
    scene.fluid[0].depth = Some(0.12);
    let (_, samples) = run_sampling(scene, 0.5, 0.5);
    let (depth, speed) = departure(&samples, 0.12);
    println!("t = 0.5-20 s: |d - 0.12| <= {depth:.2e} m, |v| <= {speed:.2e} m/s");
    assert!(depth < 1e-5 && speed < 1e-4, "{depth} {speed}");
}

#[test]
fn a_discharge_runs_through_the_channel() {
    let scene = common::scene("open_channel_discharge_1d.ron");
    let (sim, late) = run_sampling(scene, 15.0, 0.5);
    let worst = (late.iter().flat_map(|s| s.depth.iter().zip(&s.vx)))
        .map(|(d, u)| (d * u / 0.02 - 1.0).abs())
        .fold(0.0, f64::max);
    println!("t = 15-20 s: q within {:.2} % of 0.02 m^2/s", 100.0 * worst);
    assert!(worst < 0.02, "{worst}");
    // In over 20 s, by depth: 0.02 m^2/s, ramped over the first second.
    let b = &sim.world.resource::<OpenBoundaries>().buffers[0];
    let (inflow, expected) = (sim.water_volume(b.inflow), 0.02 * (20.0 - 0.5));
    let error = inflow / expected - 1.0;
    println!(
        "inflow {inflow:.6} m^2 against {expected} m^2 ({:+.3} %)",
        100.0 * error
    );
    // Measured -0.06 %, a quarter of a column.
    assert!(error.abs() < 0.0018, "{inflow} {expected}");
}

/// What the first boundary of `scene` delivered by each time of `at`.
struct Delivery {
    time: f64,
    /// delivered / asked - 1.
    error: f64,
    /// delivered - asked, in buffer layers one dx deep (the water a layer of buffer
    /// particles across the segment carries at its depth then).
    layers: f64,
}

/// The water the first boundary of `scene` delivered, by depth, against what its
/// discharge asked, up to each time of `at`.
fn delivery(scene: Scene, at: &[f64]) -> Vec<Delivery> {
    let boundary = scene.open_boundaries[0].clone();
    let (dx, dimension) = (scene.numerics.particle_spacing, scene.dimension);
    let frame = boundary.frame(dimension, dx, scene.numerics.h_over_dx);
    let width = if dimension == 1 { 1.0 } else { frame.length };
    let mut sim = Simulation::new(scene);
    (at.iter())
        .map(|&t| {
            while sim.clock().time < t {
                sim.due_outputs();
                sim.step().unwrap_or_else(|e| panic!("{e}"));
            }
            let b = &sim.world.resource::<OpenBoundaries>().buffers[0];
            let (delivered, layer) = (
                sim.water_volume(b.inflow - b.outflow),
                dx * width * b.state.depth,
            );
            let asked = boundary.asked_volume(0.0, sim.clock().time).unwrap();
            Delivery {
                time: sim.clock().time,
                error: delivered / asked - 1.0,
                layers: (delivered - asked) / layer,
            }
        })
        .collect()
}

/// Delivers `scene` at each of `dxs` to the times `at`; checks that the water delivered
/// is within a buffer layer of what was asked at every time, and within `bound` of it
/// from `from` on (the hydrograph's rise's end).
fn delivers_what_it_asks(scene: &str, dxs: [f64; 2], at: &[f64], from: f64, bound: f64) {
    for dx in dxs {
        let until = at.last().copied();
        let samples = delivery(common::with(common::scene(scene), Some(dx), until), at);
        let shown: Vec<String> = (samples.iter())
            .map(|d| {
                format!(
                    "{:+.3} % ({:+.2} layers) at {} s",
                    100.0 * d.error,
                    d.layers,
                    d.time
                )
            })
            .collect();
        println!(
            "{scene}, dx = {dx} m: delivered against asked {}",
            shown.join(", ")
        );
        for d in &samples {
            assert!(
                d.layers.abs() < 1.0,
                "dx {dx}, t {}: {} layers",
                d.time,
                d.layers
            );
            assert!(
                d.time < from || d.error.abs() < bound,
                "dx {dx}, t {}: {}",
                d.time,
                d.error
            );
        }
    }
}

/// A flood hydrograph read from a file (0 to 3 m^3/s over 2 s, back to 1 m^3/s by 5 s)
/// into a 5 m wide channel: the water delivered by depth against the integral of the
/// discharge over the rise, at two resolutions. Measured at the rise's end: +0.26 % at
/// dx 0.1 m, -0.28 % at 0.05 m; counting masses rather than water by depth was 1.5 %
/// short, and the span's length rather than the lattice's width 0.7 % over.
#[test]
fn a_hydrograph_from_a_file_delivers_the_water_it_asks() {
    let at = [0.5, 1.0, 1.5, 2.0];
    delivers_what_it_asks("hydrograph_channel_2d.ron", [0.1, 0.05], &at, 2.0, 0.005);
}

/// The same in 1-D, the discharge ramped over the first second. Measured from 2 s on:
/// +0.35 % and +0.36 % at dx 0.01 and 0.005 m, a tenth and a fifth of a column.
#[test]
fn a_ramped_discharge_delivers_the_water_it_asks_in_1d() {
    let at = [0.5, 1.0, 2.0, 5.0];
    delivers_what_it_asks(
        "open_channel_discharge_1d.ron",
        [0.01, 0.005],
        &at,
        2.0,
        0.005,
    );
}

#[test]
fn a_level_switched_to_non_reflecting_lets_the_channel_drain() {
    let mut scene = common::scene("open_channel_level_1d.ron");
    scene.end_time = 25.0;
    scene.open_boundaries[0].switch = Some(Switch {
        at: 5.0,
        to: BoundaryCondition::NonReflecting { level: 0.1 },
    });
    scene.open_boundaries[1].condition = BoundaryCondition::NonReflecting { level: 0.1 };
    let (sim, late) = run_sampling(scene, 20.0, 0.5);
    let (depth, speed) = departure(&late, 0.1);
    println!("t = 20-25 s: |d - 0.10| <= {depth:.2e} m, |v| <= {speed:.2e} m/s");
    assert!(depth < 1e-3 && speed < 5e-3, "{depth} {speed}");
    let b = *sim.world.resource::<MassBudget>();
    assert!(b.removed > b.created, "the raised water left again: {b:?}");
}

#[test]
fn an_imposed_level_in_plan_view_reaches_still_water() {
    let (_, late) = run_sampling(common::scene("open_channel_level_2d.ron"), 16.0, 0.5);
    let (depth, speed) = departure(&late, 0.12);
    println!("t = 16-20 s: |d - 0.12| <= {depth:.2e} m, |v| <= {speed:.2e} m/s");
    // The columns that came in at 0.12 m meet those spawned at 0.10 m, 1.2 times
    // lighter and compressed off their lattice, with a step of about 0.6 mm in the SPH
    // depth; the 1-D channel, whose lattice cannot disorder, has none.
    assert!(depth < 1.5e-3 && speed < 5e-3, "{depth} {speed}");
}

/// A run with open boundaries resumed from a keyframe ends as the uninterrupted run does,
/// bit for bit: the buffers, the particles made and removed, and the mass budget.
#[test]
fn a_run_with_open_boundaries_resumes_bit_for_bit() {
    use swesph::run::{RunOptions, resume, run_scene};
    use swesph_engine::record::RunLog;
    let scene = common::with(common::scene("open_channel_level_2d.ron"), Some(0.04), None);
    let dir = std::env::temp_dir().join(format!("swesph-open-resume-{}", std::process::id()));
    let options = |name: &str, until: f64| RunOptions {
        out: dir.join(name),
        until: Some(until),
        force: true,
        ..Default::default()
    };
    let whole = run_scene(scene.clone(), "", &options("whole", 3.0)).unwrap();
    let short = run_scene(scene, "", &options("short", 1.5)).unwrap();
    let resumed = resume(&dir.join("short/run.mcap"), &options("resumed", 3.0))
        .unwrap_or_else(|e| panic!("{e:#}"));
    let last = |name: &str| {
        let log = RunLog::read(&dir.join(name).join("run.mcap")).unwrap();
        log.frames.last().unwrap().clone()
    };
    let (a, b) = (last("whole"), last("resumed"));
    assert_eq!(a.time, 3.0);
    assert!(a == b, "the resumed run ends elsewhere");
    // The resumed run's budget covers its own steps, and closes over them.
    let [wb, sb, rb] = [&whole, &short, &resumed].map(|s| s.mass_budget.clone().unwrap());
    println!(
        "resumed at 1.5 s: {} particles at 3 s as uninterrupted; in {:.6} = {:.6} + {:.6} kg, out {:.6} = {:.6} + {:.6} kg; unaccounted {:.1e} kg",
        a.x.len(),
        wb.inflow,
        sb.inflow,
        rb.inflow,
        wb.outflow,
        sb.outflow,
        rb.outflow,
        rb.imbalance
    );
    assert!(rb.particles_in > 0 && rb.particles_out > 0, "{rb:?}");
    assert_eq!(wb.particles_in, sb.particles_in + rb.particles_in);
    assert!((wb.inflow - sb.inflow - rb.inflow).abs() < 1e-12 * wb.inflow);
    assert!((wb.outflow - sb.outflow - rb.outflow).abs() < 1e-12 * wb.outflow);
    assert!(rb.imbalance.abs() < 1e-12 * resumed.mass_initial, "{rb:?}");
    // Each boundary's share too, since the run resumed.
    for (i, w) in wb.boundaries.iter().enumerate() {
        let (s, r) = (sb.boundaries[i], rb.boundaries[i]);
        assert!((w.volume_in - s.volume_in - r.volume_in).abs() <= 1e-12 * w.volume_in);
        assert!((w.volume_out - s.volume_out - r.volume_out).abs() <= 1e-12 * w.volume_out);
    }
    std::fs::remove_dir_all(&dir).ok();
}
