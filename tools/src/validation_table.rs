//! `swesph bench --validation`: every validation case of the library
//! (`swesph::validation`) at 2-4 resolutions, tabulated as Markdown and JSON and drawn as
//! error against wall time.

use std::path::Path;

use anyhow::{Context, Result};
use swesph::engine::parallel::in_worker_pool;
use swesph::engine::scene::{BedModel, Scene};
use swesph::scenes::{
    BENCH_SCENE, DAMPING_ZONE, DEFAULT_SCENE, INERTIAL_CIRCLE, INVERSE_BAROMETER, LAKE_EMERGED,
    LAKE_IMMERSED, NORMAL_FLOW, PISTON, PROUDMAN, ROSSBY, SAMPSON_1D, SOLITARY_BEACH,
    SOLITARY_BEACH_BREAKING, THACKER_1D, THACKER_1D_MILD, THACKER_2D, WET_DAM_BREAK, WIND_SETUP,
};
use swesph::validation::{
    CaseResult, beach_profiles, builtin_scene, dam_break, damping_zone, inertial_circle,
    lake_at_rest, normal_flow, piston, proudman, radial_dam_break, radial_reference,
    rossby_adjustment, sampson, solitary_beach, thacker, tilted_basin,
};

use crate::plot::{Panel, Series, distinct_colour, log_log_panels};
use crate::replay::write_new;
use crate::validation_docs::{Table, write_docs};

/// Where the validation cases' measured and reference data are.
pub struct ValidationData<'a> {
    /// The radial dam break's digitised profiles.
    pub radial: &'a Path,
    /// The solitary wave's laboratory profiles (NTHMP BP4).
    pub beach: &'a Path,
}

/// Every validation case at 2-4 resolutions: error and wall time.
pub fn validation_table(data: &ValidationData, threads: Option<usize>) -> Result<Vec<CaseResult>> {
    in_worker_pool(threads, || {
        let mut rows = Vec::new();
        for scene in [DEFAULT_SCENE, WET_DAM_BREAK] {
            for dx in [0.02, 0.01, 0.005, 0.0025] {
                rows.push(dam_break(builtin_scene(scene)?, dx)?);
            }
        }
        let fv = radial_reference(&[0.3]);
        for dx in [0.02, 0.01, 0.005] {
            rows.push(radial_dam_break(
                builtin_scene(BENCH_SCENE)?,
                dx,
                &fv,
                data.radial,
            )?);
        }
        for lake in [LAKE_IMMERSED, LAKE_EMERGED] {
            for dx in [0.05, 0.025, 0.0125] {
                rows.push(lake_at_rest(builtin_scene(lake)?, dx)?);
            }
        }
        for model in [BedModel::Classical, BedModel::FollowingBed] {
            for dx in [0.02, 0.01, 0.005, 0.0025] {
                rows.push(thacker(
                    with_model(builtin_scene(THACKER_1D)?, model),
                    dx,
                    3,
                )?);
            }
            for dx in [0.1, 0.05] {
                rows.push(thacker(
                    with_model(builtin_scene(THACKER_1D_MILD)?, model),
                    dx,
                    3,
                )?);
            }
        }
        for dx in [0.04, 0.03, 0.02] {
            rows.push(thacker(builtin_scene(THACKER_2D)?, dx, 1)?);
        }
        for dx in [0.1, 0.05, 0.02] {
            rows.push(normal_flow(builtin_scene(NORMAL_FLOW)?, dx)?);
        }
        for dx in [0.04, 0.02, 0.01] {
            rows.push(piston(builtin_scene(PISTON)?, dx)?);
        }
        // Lab run-up near H/d = 0.0185 and 0.3 (BP4_Lab_runup.txt; tests/solitary_wave.rs).
        let profiles = beach_profiles(data.beach, "0_0185", &[30, 40, 50, 60, 70])?;
        for dx in [0.04, 0.02, 0.01] {
            rows.push(solitary_beach(
                builtin_scene(SOLITARY_BEACH)?,
                dx,
                19.85,
                0.0758,
                &profiles,
            )?);
        }
        let profiles = beach_profiles(data.beach, "0_3", &[15, 20, 25, 30])?;
        for dx in [0.02, 0.01] {
            rows.push(solitary_beach(
                builtin_scene(SOLITARY_BEACH_BREAKING)?,
                dx,
                19.85,
                0.545,
                &profiles,
            )?);
        }
        // The source terms (E13): one resolution each where the figure is set by the time
        // step or the balance, three for Sampson's bowl.
        rows.push(inertial_circle(builtin_scene(INERTIAL_CIRCLE)?, 0.01)?);
        rows.push(rossby_adjustment(builtin_scene(ROSSBY)?, 0.2)?);
        for basin in [WIND_SETUP, INVERSE_BAROMETER] {
            rows.push(tilted_basin(builtin_scene(basin)?, 0.02)?);
        }
        rows.push(proudman(builtin_scene(PROUDMAN)?, 0.1)?);
        for dx in [80.0, 40.0, 20.0] {
            rows.push(sampson(builtin_scene(SAMPSON_1D)?, dx)?);
        }
        rows.push(damping_zone(builtin_scene(DAMPING_ZONE)?, 0.4)?);
        Ok(rows)
    })?
}

/// Four significant figures, in scientific notation below 0.01.
fn number(x: f64) -> String {
    if x != 0.0 && x.abs() < 0.01 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

/// A row's error: a ratio in % to three decimals (in scientific notation below 0.01 %),
/// another as `number` gives it.
pub fn error_text(r: &CaseResult) -> String {
    let percent = 100.0 * r.error;
    match r.error_measure.relative {
        true if percent != 0.0 && percent.abs() < 0.01 => format!("{percent:.3e} %"),
        true => format!("{percent:.3} %"),
        false => number(r.error),
    }
}

/// `scene` under bed model `model`, named for it.
fn with_model(mut scene: Scene, model: BedModel) -> Scene {
    if model != scene.bed.model {
        scene.name = format!("{}-{model:?}", scene.name);
        scene.bed.model = model;
    }
    scene
}

/// Error against wall time, a line per case through its resolutions: relative errors on
/// one panel, absolute ones (lakes at rest: speeds and surface deviations) on another.
pub fn validation_plot(rows: &[CaseResult], threads: usize) -> Result<Vec<u8>> {
    let mut cases: Vec<(&str, bool)> = Vec::new();
    for r in rows {
        if !cases.contains(&(r.case.as_str(), r.error_measure.relative)) {
            cases.push((r.case.as_str(), r.error_measure.relative));
        }
    }
    let panel = |relative: bool, title: String| Panel {
        title,
        series: (cases.iter().filter(|c| c.1 == relative).enumerate())
            .map(|(k, &(case, _))| Series {
                label: case.to_string(),
                colour: distinct_colour(k),
                points: (rows.iter())
                    .filter(|r| r.case == case && r.error != 0.0)
                    .map(|r| {
                        (
                            r.wall_seconds,
                            r.error.abs() * if relative { 100.0 } else { 1.0 },
                        )
                    })
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel(
            true,
            format!("relative error (%) against wall time, {threads} threads"),
        ),
        panel(
            false,
            format!("absolute error against wall time, {threads} threads"),
        ),
    ];
    log_log_panels(&panels, ("wall time (s)", "error"))?.png()
}

/// The table as Markdown.
pub fn validation_markdown(rows: &[CaseResult], threads: usize) -> String {
    let mut md = format!(
        "| case | dx (m) | fluid particles | steps | error | measure | other figures | safeguards (times/columns) | wall time ({threads} threads) | particle-steps/s |\n|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let extra: Vec<String> = r
            .figures
            .iter()
            .map(|f| {
                format!("{} {} {}", f.name, number(f.value), f.unit)
                    .trim_end()
                    .to_string()
            })
            .collect();
        let error = error_text(r);
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} s | {:.2e} |\n",
            r.case,
            r.particle_spacing,
            r.fluid_particles,
            r.steps,
            error,
            r.error_measure.name.replace('|', "\\|"),
            extra.join("; ").replace('|', "\\|"),
            swesph::safeguards::cell(&r.safeguards),
            r.wall_seconds,
            r.particle_steps_per_second
        ));
    }
    md
}

/// Runs the table and writes DIR/validation.md, .json and .png, refusing to replace them
/// unless `force`; with `docs` (the repository's root), also rewrites the generated
/// blocks of its README.md and docs/validation.md and puts the JSON and the plot in its
/// docs/.
pub fn write_validation_table(
    dir: &Path,
    data: &ValidationData,
    threads: Option<usize>,
    force: bool,
    docs: Option<&Path>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let (md_path, json_path, png_path) = (
        dir.join("validation.md"),
        dir.join("validation.json"),
        dir.join("validation.png"),
    );
    for path in [&md_path, &json_path, &png_path] {
        if path.exists() && !force {
            anyhow::bail!("{}: exists; pass --force to replace it", path.display());
        }
    }
    let rows = validation_table(data, threads)?;
    let used = threads.unwrap_or_else(rayon::current_num_threads);
    let md = validation_markdown(&rows, used);
    print!("{md}");
    write_new(&md_path, &md, force)?;
    let table = Table {
        threads: used,
        processor: crate::bench::machine(),
        rows,
    };
    let json = serde_json::to_string_pretty(&table)? + "\n";
    write_new(&json_path, &json, force)?;
    let png = validation_plot(&table.rows, used)?;
    write_new(&png_path, &png, force)?;
    println!(
        "wrote {}, {} and {}",
        md_path.display(),
        json_path.display(),
        png_path.display()
    );
    if let Some(root) = docs {
        write_docs(root, &table.rows, used)?;
        for (name, bytes) in [
            ("validation.json", json.as_bytes()),
            ("validation.png", &png),
        ] {
            let path = root.join("docs").join(name);
            std::fs::write(&path, bytes)
                .with_context(|| format!("{}: cannot write", path.display()))?;
        }
        println!(
            "wrote {0}/docs/validation.json and {0}/docs/validation.png",
            root.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph::validation::Measure;

    fn row(case: &str, relative: bool, wall_seconds: f64, error: f64) -> CaseResult {
        CaseResult {
            case: case.into(),
            particle_spacing: 0.01,
            fluid_particles: 100,
            steps: 10,
            wall_seconds,
            particle_steps_per_second: 1000.0 / wall_seconds,
            error,
            error_measure: Measure {
                name: "test".into(),
                relative,
            },
            mass_change: 0.0,
            safeguards: Default::default(),
            figures: Vec::new(),
        }
    }

    #[test]
    fn the_validation_table_gives_each_case_its_particle_steps_per_second() {
        let md = validation_markdown(&[row("a", true, 0.5, 0.01)], 2);
        let lines: Vec<&str> = md.lines().collect();
        assert!(lines[0].ends_with(
            "| safeguards (times/columns) | wall time (2 threads) | particle-steps/s |"
        ));
        // 100 particles x 10 steps in 0.5 s.
        assert_eq!(
            lines[2],
            "| a | 0.01 | 100 | 10 | 1.000 % | test |  | none | 0.50 s | 2.00e3 |"
        );
    }

    #[test]
    fn the_validation_plot_draws_every_case_with_an_error() {
        let rows = [
            row("a", true, 0.1, 0.01),
            row("a", true, 1.0, 0.002),
            row("lake", false, 0.5, 1e-3),
            // A zero error has no place on log axes; it is left out, not drawn at 0.
            row("lake", false, 2.0, 0.0),
        ];
        // Pixels of strong colour: the series' lines, dots and legend swatches (axes,
        // grid and text are grey or black).
        let coloured = |rows: &[CaseResult]| {
            let png = validation_plot(rows, 2).unwrap();
            let mut reader = png::Decoder::new(std::io::Cursor::new(png))
                .read_info()
                .unwrap();
            let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
            reader.next_frame(&mut rgb).unwrap();
            (rgb.chunks(3))
                .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
                .count()
        };
        let drawn = coloured(&rows);
        let blank = coloured(&[]);
        assert!(
            drawn > 1_000 && blank < 50,
            "{drawn} coloured pixels, {blank} blank"
        );
    }
}
