//! Reading a scene: RON parse errors carry file and line:column, validation errors the
//! file and the field.

use std::path::Path;

use super::schema::{SCENE_VERSION, Scene, Shape};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read scene")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}:{col}: {message}")]
    Parse {
        file: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{file}: {field}: {message}")]
    Invalid {
        file: String,
        field: String,
        message: String,
    },
}

/// Reads and validates the scene file at `path`.
pub fn load_scene(path: &Path) -> Result<(Scene, String), SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        file: file.clone(),
        source,
    })?;
    let scene = parse_scene(&text, &file)?;
    Ok((scene, text))
}

/// Parses and validates scene text; `file` names it in errors.
pub fn parse_scene(text: &str, file: &str) -> Result<Scene, SceneError> {
    // Optional values are written bare (`gauge_interval: 0.05`), not as `Some(0.05)`.
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let scene: Scene = options.from_str(text).map_err(|e| SceneError::Parse {
        file: file.to_string(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })?;
    scene
        .validate()
        .map_err(|(field, message)| SceneError::Invalid {
            file: file.to_string(),
            field,
            message,
        })?;
    Ok(scene)
}

type Check = Result<(), (String, String)>;

fn require(ok: bool, field: impl Into<String>, message: impl Into<String>) -> Check {
    if ok {
        Ok(())
    } else {
        Err((field.into(), message.into()))
    }
}

fn positive(value: f64, field: &str) -> Check {
    require(
        value.is_finite() && value > 0.0,
        field,
        format!("must be a positive number, got {value}"),
    )
}

fn finite2(v: glam::DVec2, field: &str) -> Check {
    require(v.is_finite(), field, format!("must be finite, got {v:?}"))
}

impl Scene {
    /// Checks every value for sense; the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        require(
            self.version == SCENE_VERSION,
            "version",
            format!(
                "this build reads scene version {SCENE_VERSION}, got {}",
                self.version
            ),
        )?;
        require(
            !self.name.is_empty()
                && self
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)),
            "name",
            format!(
                "must be letters, digits, '_', '-' or '.', got {:?}",
                self.name
            ),
        )?;
        require(
            matches!(self.dimension, 1 | 2),
            "dimension",
            format!("must be 1 or 2, got {}", self.dimension),
        )?;
        positive(self.gravity, "gravity")?;
        let n = &self.numerics;
        positive(n.particle_spacing, "numerics.particle_spacing")?;
        require(
            n.h_over_dx.is_finite() && (0.5..=4.0).contains(&n.h_over_dx),
            "numerics.h_over_dx",
            format!("must be between 0.5 and 4, got {}", n.h_over_dx),
        )?;
        require(
            n.cfl.is_finite() && n.cfl > 0.0 && n.cfl <= 1.0,
            "numerics.cfl",
            format!("must be in (0, 1], got {}", n.cfl),
        )?;
        require(
            n.newton_tolerance.is_finite() && n.newton_tolerance > 0.0 && n.newton_tolerance < 1.0,
            "numerics.newton_tolerance",
            format!("must be in (0, 1), got {}", n.newton_tolerance),
        )?;
        require(
            n.newton_max_iterations >= 1,
            "numerics.newton_max_iterations",
            "must be at least 1",
        )?;
        require(
            n.max_h_ratio.is_finite() && n.max_h_ratio >= 1.0,
            "numerics.max_h_ratio",
            format!("must be at least 1, got {}", n.max_h_ratio),
        )?;
        if let Some(v) = n.max_speed {
            positive(v, "numerics.max_speed")?;
        }
        require(!self.fluid.is_empty(), "fluid", "needs at least one region")?;
        for (i, region) in self.fluid.iter().enumerate() {
            let field = format!("fluid[{i}]");
            self.check_shape(&region.shape, &format!("{field}.shape"))?;
            positive(region.depth, &format!("{field}.depth"))?;
            finite2(region.velocity, &format!("{field}.velocity"))?;
        }
        for (i, wall) in self.walls.iter().enumerate() {
            self.check_shape(wall, &format!("walls[{i}]"))?;
        }
        positive(self.end_time, "end_time")?;
        let o = &self.outputs;
        require(
            o.frame_interval.is_finite() && o.frame_interval >= 0.0,
            "outputs.frame_interval",
            format!("must be zero or positive, got {}", o.frame_interval),
        )?;
        if let Some(g) = o.gauge_interval {
            positive(g, "outputs.gauge_interval")?;
        }
        for (i, gauge) in o.gauges.iter().enumerate() {
            let field = format!("outputs.gauges[{i}]");
            require(
                !gauge.name.is_empty(),
                format!("{field}.name"),
                "must not be empty",
            )?;
            require(
                !gauge.name.contains([',', '"', '\n']),
                format!("{field}.name"),
                "must not contain commas, quotes or newlines (it heads a CSV column)",
            )?;
            require(
                o.gauges[..i].iter().all(|g| g.name != gauge.name),
                format!("{field}.name"),
                format!("{:?} is used twice", gauge.name),
            )?;
            finite2(gauge.position, &format!("{field}.position"))?;
        }
        Ok(())
    }

    fn check_shape(&self, shape: &Shape, field: &str) -> Check {
        match *shape {
            Shape::Box { min, max } => {
                finite2(min, &format!("{field}.min"))?;
                finite2(max, &format!("{field}.max"))?;
                require(
                    max.x > min.x && (self.dimension == 1 || max.y > min.y),
                    field,
                    format!("max must exceed min, got min {min:?} max {max:?}"),
                )
            }
            Shape::Circle { centre, radius } => {
                finite2(centre, &format!("{field}.centre"))?;
                positive(radius, &format!("{field}.radius"))
            }
        }
    }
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
}
