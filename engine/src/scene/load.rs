//! Reading a scene: RON parse errors carry file and line:column, validation errors the
//! file and the field.

use std::path::Path;
use std::sync::Arc;

use super::open_boundary::Series;
use super::raster::Raster;
use super::schema::{Elevation, RasterFormat, Roughness, Scene, SourceTerm};
use super::validate::Check;
use super::{compose, ron_tree};

/// Why a scene cannot be read: each names the file, and the line or the field.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file cannot be read.
    #[error("{file}: cannot read scene")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not a scene.
    #[error("{file}:{line}:{col}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// Line (from 1).
        line: usize,
        /// Column (from 1).
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is out of bounds or inconsistent.
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// The file the field sits in.
        file: String,
        /// The field, as `fluid[0].depth`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

/// Reads and validates the scene file at `path`, with its text.
pub fn load_scene(path: &Path) -> Result<(Scene, String), SceneError> {
    load_scene_with(path, &[])
}

/// Reads the scene file at `path` with its base, includes and `sets` (`path=value`)
/// applied (`compose`), and validates it. The text returned is the file's own where it
/// uses none of them, or else the scene as resolved; errors name the file where the
/// field sits. Rasters and series are read relative to `path`'s folder.
pub fn load_scene_with(path: &Path, sets: &[String]) -> Result<(Scene, String), SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        file: file.clone(),
        source,
    })?;
    let resolved = compose::resolve(path, &text, sets)?;
    if !resolved.composed {
        return Ok((parse_scene(&text, &file)?, text));
    }
    let (printed, origins) = ron_tree::print(&resolved.tree);
    let scene = parse_scene_layout(&printed, &file).map_err(|e| match e {
        SceneError::Parse { line, message, .. } => {
            let at = &origins[line.saturating_sub(1).min(origins.len() - 1)];
            SceneError::Parse {
                file: at.file.clone(),
                line: at.line,
                col: at.col,
                message,
            }
        }
        other => other,
    })?;
    let folder = path.parent().unwrap_or(Path::new(""));
    let scene = checked(scene, folder, |field| {
        compose::locate(&resolved.tree, field).file.clone()
    })?;
    Ok((scene, printed))
}

/// Scene text as written, neither validated nor with its rasters read: the layout of a
/// recorded scene (walls, gauges) for pictures and reports.
pub fn parse_scene_layout(text: &str, file: &str) -> Result<Scene, SceneError> {
    // Optional values are written bare (`gauge_interval: 0.05`), not as `Some(0.05)`.
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options.from_str(text).map_err(|e| SceneError::Parse {
        file: file.to_string(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })
}

/// Parses and validates scene text; `file` names it in errors, and rasters are read
/// relative to its folder.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    let scene = parse_scene_layout(text, file)?;
    let folder = Path::new(file).parent().unwrap_or(Path::new(""));
    checked(scene, folder, |_| file.to_string())
}

/// `scene` with its rasters and series read from `folder`, validated; `file_of` names
/// the file an error's field sits in.
fn checked(
    mut scene: Scene,
    folder: &Path,
    file_of: impl Fn(&str) -> String,
) -> Result<Scene, SceneError> {
    read_rasters(&mut scene, folder)
        .and_then(|()| read_series(&mut scene, folder))
        .and_then(|()| scene.validate())
        .map_err(|(field, message)| SceneError::Invalid {
            file: file_of(&field),
            field,
            message,
        })?;
    Ok(scene)
}

/// Reads the raster files the bed names, relative to `folder`.
fn read_rasters(scene: &mut Scene, folder: &Path) -> Check {
    let slots = [
        match &mut scene.bed.elevation {
            Elevation::Raster {
                file,
                format,
                positive_down,
                grid,
            } => Some(("bed.elevation", file, *format, *positive_down, grid)),
            _ => None,
        },
        match &mut scene.bed.manning {
            Some(Roughness::Raster { file, grid }) => {
                Some(("bed.manning", file, RasterFormat::EsriAscii, false, grid))
            }
            _ => None,
        },
    ];
    for (field, file, format, positive_down, grid) in slots.into_iter().flatten() {
        let path = folder.join(&*file);
        let raster = match format {
            RasterFormat::EsriAscii => Raster::read(&path),
            RasterFormat::Xyz => Raster::read_xyz(&path),
        }
        .map_err(|e| (field.to_string(), format!("{file}: {e}")))?;
        *grid = Some(Arc::new(if positive_down {
            raster.negated()
        } else {
            raster
        }));
    }
    Ok(())
}

/// Reads the time series files the open boundaries and the wind name, relative to
/// `folder`.
fn read_series(scene: &mut Scene, folder: &Path) -> Check {
    let mut named: Vec<(String, &mut Series)> = Vec::new();
    for (i, boundary) in scene.open_boundaries.iter_mut().enumerate() {
        let switched = boundary.switch.as_mut().map(|s| (".switch.to", &mut s.to));
        let conditions = std::iter::once((".condition", &mut boundary.condition)).chain(switched);
        for (slot, condition) in conditions {
            if let Some(series) = condition.series_mut() {
                named.push((format!("open_boundaries[{i}]{slot}"), series));
            }
        }
    }
    for (i, term) in scene.source_terms.iter_mut().enumerate() {
        if let SourceTerm::WindStress { x, y, .. } = term {
            named.push((format!("source_terms[{i}].x"), x));
            named.push((format!("source_terms[{i}].y"), y));
        }
    }
    for (field, series) in named {
        if let Series::File {
            file,
            column,
            scale,
            points,
        } = series
        {
            let text = std::fs::read_to_string(folder.join(&*file))
                .map_err(|e| (field.clone(), format!("{file}: cannot read: {e}")))?;
            let read = Series::parse(&text, *column, *scale)
                .map_err(|e| (field, format!("{file}: {e}")))?;
            *points = Some(Arc::new(read));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"Scene(
    version: 1,
    name: "t",
    dimension: 1,
    numerics: (particle_spacing: 0.01),
    fluid: [(shape: Box(min: (0.0, 0.0), max: (1.0, 0.0)), depth: 0.1)],
    end_time: 1.0,
)"#;

    #[test]
    fn reads_a_minimal_scene_with_defaults() {
        let s = parse_scene(GOOD, "t.ron").unwrap();
        assert_eq!(s.gravity, 9.81);
        assert_eq!(s.numerics.h_over_dx, 1.2);
        assert_eq!(s.numerics.cfl, 0.2);
    }

    #[test]
    fn unknown_field_names_line_and_column() {
        let bad = GOOD.replace("end_time", "end_tme");
        let e = parse_scene(&bad, "t.ron").unwrap_err().to_string();
        assert!(e.starts_with("t.ron:7:"), "{e}");
        assert!(e.contains("end_tme"), "{e}");
    }

    #[test]
    fn truncated_scene_is_a_parse_error() {
        let e = parse_scene(&GOOD[..GOOD.len() / 2], "t.ron").unwrap_err();
        assert!(matches!(e, SceneError::Parse { .. }), "{e}");
    }

    #[test]
    fn negative_depth_names_the_field() {
        let bad = GOOD.replace("depth: 0.1", "depth: -0.1");
        let e = parse_scene(&bad, "t.ron").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.ron: fluid[0].depth: must be a positive number, got -0.1"
        );
    }

    #[test]
    fn a_map_interval_of_zero_names_the_field() {
        let bad = GOOD.replace(
            "end_time",
            "outputs: (frame_interval: 0.1, maps: [MaxDepth], map_settings: (interval: 0.0)), end_time",
        );
        let e = parse_scene(&bad, "t.ron").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.ron: outputs.map_settings.interval: must be a positive number, got 0"
        );
    }

    #[test]
    fn a_path_that_goes_back_in_time_names_the_point() {
        let bad = GOOD.replace(
            "end_time",
            "moving_walls: [(shape: Box(min: (-0.1, 0.0), max: (0.0, 0.0)), \
             path: [(0.0, (0.0, 0.0)), (2.0, (1.0, 0.0)), (1.0, (2.0, 0.0))])], end_time",
        );
        let e = parse_scene(&bad, "t.ron").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.ron: moving_walls[0].path[2]: times must not go back: 1 s after 2 s"
        );
    }

    #[test]
    fn open_boundaries_with_nonsense_name_the_field() {
        let with = |boundary: &str| {
            let text = GOOD.replace(
                "end_time",
                &format!("open_boundaries: [{boundary}], end_time"),
            );
            parse_scene(&text, "t.ron").unwrap_err().to_string()
        };
        assert_eq!(
            with("(from: (0.0, 0.0), inward: (0.0, 1.0), condition: Outflow)"),
            "t.ron: open_boundaries[0].inward: in 1-D a boundary is a point on x and faces +x or -x: got from (0, 0), inward (0, 1)"
        );
        assert_eq!(
            with(
                "(from: (0.0, 0.0), inward: (1.0, 0.0), condition: Level(Table([(1.0, 0.1), (0.5, 0.2)])))"
            ),
            "t.ron: open_boundaries[0].condition[1]: times must not go back: 0.5 s after 1 s"
        );
        assert_eq!(
            with("(from: (0.0, 0.0), inward: (1.0, 0.0), condition: Discharge(Table([])))"),
            "t.ron: open_boundaries[0].condition: the series needs at least one point (t, value)"
        );
        let missing = with(
            r#"(from: (0.0, 0.0), inward: (1.0, 0.0), condition: Outflow, switch: (at: 1.0, to: Level(File(file: "nowhere.txt"))))"#,
        );
        assert!(
            missing.starts_with("t.ron: open_boundaries[0].switch.to: nowhere.txt: cannot read:"),
            "{missing}"
        );
        let plan = (GOOD.replace("dimension: 1", "dimension: 2"))
            .replace("max: (1.0, 0.0)", "max: (1.0, 1.0)")
            .replace(
            "end_time",
            "open_boundaries: [(from: (0.0, 0.0), to: (0.0, 1.0), inward: (0.0, 2.0), condition: Outflow)], end_time",
        );
        assert_eq!(
            parse_scene(&plan, "t.ron").unwrap_err().to_string(),
            "t.ron: open_boundaries[0].inward: must point off the segment, into the domain: got (0, 2)"
        );
    }

    #[test]
    fn a_wave_profile_interpolates_its_table_and_vanishes_outside_it() {
        use super::super::schema::Wave;
        use glam::DVec2;
        let wave = Wave::Profile {
            origin: DVec2::new(1.0, 0.0),
            heading: 180.0,
            points: vec![(0.0, 0.0, 0.0), (1.0, 0.02, -0.1), (2.0, 0.0, 0.0)],
        };
        // 180 degrees: s grows towards -x, so x = 0.5 is s = 0.5.
        let (eta, v) = wave.at(DVec2::new(0.5, 0.0), 9.81, 1);
        assert!((eta - 0.01).abs() < 1e-15 && (v - DVec2::new(0.05, 0.0)).length() < 1e-15);
        assert_eq!(wave.at(DVec2::new(1.5, 0.0), 9.81, 1), (0.0, DVec2::ZERO));
        let text = GOOD.replace(
            "depth: 0.1)",
            "depth: 0.1, wave: Profile(origin: (0.0, 0.0), heading: 0.0, points: [(0.0, 0.0, 0.0), (0.0, 0.01, 0.0)]))",
        );
        assert_eq!(
            parse_scene(&text, "t.ron").unwrap_err().to_string(),
            "t.ron: fluid[0].wave.points[1]: s must increase: 0 m after 0 m"
        );
    }

    #[test]
    fn a_path_is_linear_between_its_points_and_held_outside_them() {
        use glam::DVec2;
        let path = super::super::schema::Path(vec![
            (1.0, DVec2::ZERO),
            (3.0, DVec2::new(1.0, 0.0)),
            (3.0, DVec2::new(1.0, 2.0)),
        ]);
        assert_eq!(path.at(0.0), (DVec2::ZERO, DVec2::ZERO));
        assert_eq!(path.at(2.0), (DVec2::new(0.5, 0.0), DVec2::new(0.5, 0.0)));
        assert_eq!(path.at(3.0), (DVec2::new(1.0, 2.0), DVec2::ZERO));
        assert_eq!(path.at(9.0), (DVec2::new(1.0, 2.0), DVec2::ZERO));
    }
}
