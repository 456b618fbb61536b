//! The checks of a parsed scene: every error names the field and says what is wrong
//! with its value, so that the loader can report `file: field: message`.

use super::open_boundary::{BoundaryCondition, OpenBoundary, Series};
use super::schema::{
    BedShape, Elevation, Roughness, SCENE_VERSION, Scene, SourceTerm, Wave, WindDrag,
};
use crate::geometry::{Shape, format_point as point};

/// A check's failure: the field and what is wrong with it.
pub(super) type Check = Result<(), (String, String)>;

/// The most points a line gauge may have.
const MAX_LINE_POINTS: usize = 100_000;

/// The most Newton iterations a density solve may be given.
const MAX_NEWTON_ITERATIONS: u32 = 1_000;

/// More flood-map cells than this is a mistake in the scene rather than a plan.
const MAX_MAP_CELLS: f64 = 5e7;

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
    require(
        v.is_finite(),
        field,
        format!("must be finite, got {}", point(v)),
    )
}

fn points_finite(points: &[glam::DVec2], field: &str) -> Check {
    (points.iter().enumerate()).try_for_each(|(i, p)| finite2(*p, &format!("{field}[{i}]")))
}

/// A gauge's name heads CSV columns and must be unique among its kind.
fn check_gauge_name<'a>(
    name: &str,
    mut earlier: impl Iterator<Item = &'a String>,
    field: &str,
) -> Check {
    require(!name.is_empty(), field, "must not be empty")?;
    require(
        !name.contains([',', '"', '\n']),
        field,
        "must not contain commas, quotes or newlines (it heads a CSV column)",
    )?;
    require(
        earlier.all(|e| e != name),
        field,
        format!("{name:?} is used twice"),
    )
}

/// A path has points, finite, with times that never go back.
fn check_path(path: &super::schema::Path, field: &str) -> Check {
    require(
        !path.0.is_empty(),
        field,
        "needs at least one point (t, (dx, dy))",
    )?;
    for (i, &(t, d)) in path.0.iter().enumerate() {
        require(
            t.is_finite(),
            format!("{field}[{i}]"),
            format!("time must be finite, got {t}"),
        )?;
        finite2(d, &format!("{field}[{i}]"))?;
    }
    check_time_order(path.0.iter().map(|p| p.0), field)
}

/// Times of a series never go back; the error names the point.
fn check_time_order(times: impl Iterator<Item = f64>, field: &str) -> Check {
    let mut before = f64::NEG_INFINITY;
    for (i, t) in times.enumerate() {
        require(
            t >= before,
            format!("{field}[{i}]"),
            format!("times must not go back: {t} s after {before} s"),
        )?;
        before = t;
    }
    Ok(())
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
            (1..=MAX_NEWTON_ITERATIONS).contains(&n.newton_max_iterations),
            "numerics.newton_max_iterations",
            format!(
                "must be 1 to {MAX_NEWTON_ITERATIONS} (a solve that does not converge runs them all, for every column), got {}",
                n.newton_max_iterations
            ),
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
            match (region.depth, region.level) {
                (Some(d), None) => positive(d, &format!("{field}.depth"))?,
                (None, Some(level)) => require(
                    level.is_finite(),
                    format!("{field}.level"),
                    format!("must be finite, got {level}"),
                )?,
                _ => {
                    return Err((
                        field,
                        "give either depth (m above the bed) or level (water surface elevation)"
                            .into(),
                    ));
                }
            }
            if let Some(slope) = region.surface_slope {
                finite2(slope, &format!("{field}.surface_slope"))?;
                require(
                    region.level.is_some(),
                    format!("{field}.surface_slope"),
                    "goes with level, not depth",
                )?;
            }
            finite2(region.velocity, &format!("{field}.velocity"))?;
            require(
                self.dimension == 2 || region.velocity.y == 0.0,
                format!("{field}.velocity"),
                format!("in 1-D it is along x: (vx, 0.0), got {}", region.velocity),
            )?;
            if let Some(wave) = &region.wave {
                let field = format!("{field}.wave");
                let heading = match *wave {
                    Wave::Solitary {
                        height,
                        depth,
                        crest,
                        heading,
                    } => {
                        positive(height, &format!("{field}.height"))?;
                        positive(depth, &format!("{field}.depth"))?;
                        finite2(crest, &format!("{field}.crest"))?;
                        heading
                    }
                    Wave::Profile {
                        origin,
                        heading,
                        ref points,
                    } => {
                        finite2(origin, &format!("{field}.origin"))?;
                        check_profile(points, &format!("{field}.points"))?;
                        heading
                    }
                };
                require(
                    heading.is_finite(),
                    format!("{field}.heading"),
                    format!("must be finite, got {heading}"),
                )?;
                require(
                    self.dimension == 2 || heading.to_radians().sin().abs() < 1e-9,
                    format!("{field}.heading"),
                    format!("in 1-D a wave runs along x: 0 or 180 degrees, got {heading}"),
                )?;
            }
            if let Some(s) = region.spacing {
                positive(s, &format!("{field}.spacing"))?;
            }
        }
        for (i, wall) in self.walls.iter().enumerate() {
            self.check_shape(wall, &format!("walls[{i}]"))?;
        }
        for (i, gate) in self.gates.iter().enumerate() {
            let field = format!("gates[{i}]");
            self.check_shape(&gate.shape, &format!("{field}.shape"))?;
            require(
                gate.opens_at.is_finite() && gate.opens_at >= 0.0,
                format!("{field}.opens_at"),
                format!("must be zero or positive, got {}", gate.opens_at),
            )?;
            require(
                gate.duration.is_finite() && gate.duration >= 0.0,
                format!("{field}.duration"),
                format!("must be zero or positive, got {}", gate.duration),
            )?;
            if let Some(slide) = gate.slide {
                finite2(slide, &format!("{field}.slide"))?;
            } else {
                require(
                    gate.duration == 0.0,
                    format!("{field}.duration"),
                    "a gate without a slide is removed at once; give a slide to open it over a duration",
                )?;
            }
        }
        for (i, wall) in self.moving_walls.iter().enumerate() {
            let field = format!("moving_walls[{i}]");
            self.check_shape(&wall.shape, &format!("{field}.shape"))?;
            check_path(&wall.path, &format!("{field}.path"))?;
        }
        for (i, boundary) in self.open_boundaries.iter().enumerate() {
            self.check_open_boundary(boundary, &format!("open_boundaries[{i}]"))?;
        }
        self.check_bed()?;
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
        if let Some(k) = o.checkpoint_every {
            positive(k, "outputs.checkpoint_every")?;
        }
        if let Some(k) = o.keyframe_interval {
            positive(k, "outputs.keyframe_interval")?;
        }
        for (i, gauge) in o.gauges.iter().enumerate() {
            let field = format!("outputs.gauges[{i}]");
            let earlier = o.gauges[..i].iter().map(|g| &g.name);
            check_gauge_name(&gauge.name, earlier, &format!("{field}.name"))?;
            finite2(gauge.position, &format!("{field}.position"))?;
        }
        for (i, line) in o.lines.iter().enumerate() {
            let field = format!("outputs.lines[{i}]");
            let earlier = o.lines[..i].iter().map(|l| &l.name);
            check_gauge_name(&line.name, earlier, &format!("{field}.name"))?;
            finite2(line.from, &format!("{field}.from"))?;
            finite2(line.to, &format!("{field}.to"))?;
            // Each sample holds every point; a billion of them (a digit too many) would
            // be allocated at the first sample.
            require(
                (2..=MAX_LINE_POINTS).contains(&line.points),
                format!("{field}.points"),
                format!(
                    "must be 2 (both ends) to {MAX_LINE_POINTS}, got {}",
                    line.points
                ),
            )?;
        }
        for (i, zone) in o.runup.iter().enumerate() {
            let field = format!("outputs.runup[{i}]");
            let earlier = o.runup[..i].iter().map(|z| &z.name);
            check_gauge_name(&zone.name, earlier, &format!("{field}.name"))?;
            self.check_shape(&zone.region, &format!("{field}.region"))?;
        }
        for (i, line) in o.runup_lines.iter().enumerate() {
            let field = format!("outputs.runup_lines[{i}]");
            let earlier = o.runup_lines[..i].iter().map(|l| &l.name);
            check_gauge_name(&line.name, earlier, &format!("{field}.name"))?;
            finite2(line.from, &format!("{field}.from"))?;
            finite2(line.to, &format!("{field}.to"))?;
            require(
                line.from != line.to,
                format!("{field}.to"),
                "must differ from `from`: the line runs from the sea inland",
            )?;
            if let Some(w) = line.width {
                positive(w, &format!("{field}.width"))?;
            }
        }
        for (i, field) in o.maps.iter().enumerate() {
            require(
                !o.maps[..i].contains(field),
                format!("outputs.maps[{i}]"),
                format!("{field:?} is listed twice"),
            )?;
        }
        for (i, field) in o.fields.iter().enumerate() {
            require(
                !o.fields[..i].contains(field),
                format!("outputs.fields[{i}]"),
                format!("{field:?} is listed twice"),
            )?;
        }
        let settings = &o.map_settings;
        positive(settings.wet_depth, "outputs.map_settings.wet_depth")?;
        if let Some(interval) = settings.interval {
            positive(interval, "outputs.map_settings.interval")?;
        }
        if let Some(g) = settings.grid {
            finite2(g.min, "outputs.map_settings.grid.min")?;
            finite2(g.max, "outputs.map_settings.grid.max")?;
            positive(g.cell, "outputs.map_settings.grid.cell")?;
            require(
                g.min.x < g.max.x && (self.dimension == 1 || g.min.y < g.max.y),
                "outputs.map_settings.grid.max",
                format!("must lie north-east of min {}", point(g.min)),
            )?;
            let cells = ((g.max - g.min) / g.cell).ceil();
            require(
                cells.x * cells.y.max(1.0) <= MAX_MAP_CELLS,
                "outputs.map_settings.grid.cell",
                format!(
                    "{} x {} cells: more than {MAX_MAP_CELLS:e}; give a coarser cell",
                    cells.x, cells.y
                ),
            )?;
        }
        self.check_source_terms()?;
        self.check_resolution()
    }

    /// The resolution's zones, split ratio and depth, and merge ratio (E14).
    fn check_resolution(&self) -> Check {
        let Some(resolution) = &self.resolution else {
            return Ok(());
        };
        for (i, zone) in resolution.zones.iter().enumerate() {
            let field = format!("resolution.zones[{i}]");
            self.check_shape(&zone.region, &format!("{field}.region"))?;
            positive(zone.spacing, &format!("{field}.spacing"))?;
        }
        let ratio = resolution.split_above;
        require(
            ratio.is_finite() && ratio >= 1.0,
            "resolution.split_above",
            format!(
                "must be at least 1 (below, columns split finer than their target), got {ratio}"
            ),
        )?;
        let depth = resolution.split_min_depth;
        require(
            depth.is_finite() && depth >= 0.0,
            "resolution.split_min_depth",
            format!("must be a depth of 0 m or more, got {depth}"),
        )?;
        match resolution.merge_below {
            Some(merge) => require(
                merge.is_finite() && merge > 0.0 && merge < 0.5 * ratio,
                "resolution.merge_below",
                format!(
                    "must be above 0 and below half of split_above ({ratio}), so that merges and splits do not undo each other; got {merge}"
                ),
            ),
            None => Ok(()),
        }
    }

    /// Each source term (E13): its parameters in range, a kind at most once (Damping
    /// zones excepted), a damping zone starting inside the domain.
    fn check_source_terms(&self) -> Check {
        let (lo, hi) = super::domain(self);
        for (i, term) in self.source_terms.iter().enumerate() {
            let field = format!("source_terms[{i}]");
            let earlier = &self.source_terms[..i];
            require(
                matches!(term, SourceTerm::Damping { .. })
                    || !earlier.iter().any(|t| t.name() == term.name()),
                field.clone(),
                format!("{} is listed twice", term.name()),
            )?;
            match *term {
                SourceTerm::Coriolis { f, latitude } => {
                    require(
                        self.dimension == 2,
                        field.clone(),
                        "Coriolis turns the flow sideways: it needs dimension 2",
                    )?;
                    match (f, latitude) {
                        (Some(f), None) => require(
                            f.is_finite(),
                            format!("{field}.f"),
                            format!("must be a finite number (1/s), got {f}"),
                        )?,
                        (None, Some(lat)) => require(
                            lat.is_finite() && lat.abs() <= 90.0,
                            format!("{field}.latitude"),
                            format!("must lie in -90 to 90 degrees, got {lat}"),
                        )?,
                        _ => require(
                            false,
                            field.clone(),
                            "give f (1/s) or latitude (degrees), one of them",
                        )?,
                    }
                }
                SourceTerm::LinearFriction { k } => require(
                    k.is_finite() && k >= 0.0,
                    format!("{field}.k"),
                    format!("a drag rate must be 0 or more (1/s), got {k}"),
                )?,
                SourceTerm::WindStress {
                    ref x,
                    ref y,
                    drag,
                    air_density,
                    fade_depth,
                } => {
                    check_series(x, &format!("{field}.x"))?;
                    check_series(y, &format!("{field}.y"))?;
                    require(
                        self.dimension == 2 || y.points().iter().all(|p| p.1 == 0.0),
                        format!("{field}.y"),
                        "must be 0 in 1-D: the columns move along x only",
                    )?;
                    if let WindDrag::Constant(c) = drag {
                        require(
                            c.is_finite() && c >= 0.0,
                            format!("{field}.drag"),
                            format!("a drag coefficient must be 0 or more, got {c}"),
                        )?;
                    }
                    positive(air_density, &format!("{field}.air_density"))?;
                    positive(fade_depth, &format!("{field}.fade_depth"))?;
                }
                SourceTerm::AtmosphericPressure { gradient, ref low } => {
                    require(
                        gradient.is_some() || low.is_some(),
                        field.clone(),
                        "give a gradient (Pa/m), a low, or both",
                    )?;
                    let along_x = |p: glam::DVec2| self.dimension == 2 || p.y == 0.0;
                    let one_d = "must lie along x in 1-D (y = 0): the columns move along x only";
                    if let Some(g) = gradient {
                        finite2(g, &format!("{field}.gradient"))?;
                        require(along_x(g), format!("{field}.gradient"), one_d)?;
                    }
                    if let Some(low) = low {
                        check_path(&low.path, &format!("{field}.low.path"))?;
                        let on_line = low.path.0.iter().all(|p| along_x(p.1));
                        require(on_line, format!("{field}.low.path"), one_d)?;
                        positive(low.radius, &format!("{field}.low.radius"))?;
                        require(
                            low.depth.is_finite(),
                            format!("{field}.low.depth"),
                            format!("must be a finite pressure (Pa), got {}", low.depth),
                        )?;
                    }
                }
                SourceTerm::Damping { from, to, rate } => {
                    finite2(from, &format!("{field}.from"))?;
                    finite2(to, &format!("{field}.to"))?;
                    require(
                        rate.is_finite() && rate >= 0.0,
                        format!("{field}.rate"),
                        format!("a damping rate must be 0 or more (1/s), got {rate}"),
                    )?;
                    require(
                        from != to,
                        format!("{field}.to"),
                        "must differ from `from`: the zone rises from one to the other",
                    )?;
                    let inside = |p: glam::DVec2| {
                        p.x >= lo.x
                            && p.x <= hi.x
                            && (self.dimension == 1 || (p.y >= lo.y && p.y <= hi.y))
                    };
                    require(
                        inside(from),
                        format!("{field}.from"),
                        format!(
                            "{} lies outside the domain, {} to {}",
                            point(from),
                            point(lo),
                            point(hi)
                        ),
                    )?;
                }
                // What the program that registered it reads (its parameters) is the
                // program's to check, before the run writes anything.
                SourceTerm::Custom { ref name, .. } => require(
                    !name.trim().is_empty(),
                    format!("{field}.name"),
                    "a custom term needs the name a program registered it under",
                )?,
            }
        }
        Ok(())
    }

    fn check_bed(&self) -> Check {
        let bed = &self.bed;
        if let Elevation::Shapes(shapes) = &bed.elevation {
            for (i, shape) in shapes.iter().enumerate() {
                check_bed_shape(shape, &format!("bed.elevation[{i}]"))?;
            }
        }
        if let Some(Roughness::Uniform(n)) = bed.manning {
            require(
                n.is_finite() && n >= 0.0,
                "bed.manning",
                format!("must be zero or positive, got {n}"),
            )?;
        }
        if let Some(s) = bed.spacing {
            positive(s, "bed.spacing")?;
        }
        if let Some(e) = bed.extent {
            finite2(e.min, "bed.extent.min")?;
            finite2(e.max, "bed.extent.max")?;
            require(
                e.max.x > e.min.x && (self.dimension == 1 || e.max.y > e.min.y),
                "bed.extent",
                format!(
                    "max must exceed min, got min {} max {}",
                    point(e.min),
                    point(e.max)
                ),
            )?;
        }
        super::bed::build_bed(self).map(|_| ())
    }

    fn check_shape(&self, shape: &Shape, field: &str) -> Check {
        match shape {
            Shape::Box { min, max } => {
                finite2(*min, &format!("{field}.min"))?;
                finite2(*max, &format!("{field}.max"))?;
                require(
                    max.x > min.x && (self.dimension == 1 || max.y > min.y),
                    field,
                    format!(
                        "max must exceed min, got min {} max {}",
                        point(*min),
                        point(*max)
                    ),
                )
            }
            Shape::Circle { centre, radius } => {
                finite2(*centre, &format!("{field}.centre"))?;
                positive(*radius, &format!("{field}.radius"))
            }
            Shape::Rectangle {
                centre,
                size,
                angle,
            } => {
                finite2(*centre, &format!("{field}.centre"))?;
                positive(size.x, &format!("{field}.size.x"))?;
                positive(size.y, &format!("{field}.size.y"))?;
                require(
                    angle.is_finite(),
                    format!("{field}.angle"),
                    format!("must be finite, got {angle}"),
                )
            }
            Shape::Polygon { points } => {
                require(
                    points.len() >= 3,
                    format!("{field}.points"),
                    format!("a polygon needs at least 3 points, got {}", points.len()),
                )?;
                points_finite(points, &format!("{field}.points"))
            }
            Shape::Polyline { points, thickness } => {
                require(
                    points.len() >= 2,
                    format!("{field}.points"),
                    format!("a polyline needs at least 2 points, got {}", points.len()),
                )?;
                points_finite(points, &format!("{field}.points"))?;
                positive(*thickness, &format!("{field}.thickness"))
            }
        }
    }
}

impl Scene {
    fn check_open_boundary(&self, b: &OpenBoundary, field: &str) -> Check {
        finite2(b.from, &format!("{field}.from"))?;
        finite2(b.inward, &format!("{field}.inward"))?;
        if self.dimension == 1 {
            require(
                b.inward.y == 0.0 && b.inward.x != 0.0 && b.from.y == 0.0,
                format!("{field}.inward"),
                format!(
                    "in 1-D a boundary is a point on x and faces +x or -x: got from {}, inward {}",
                    point(b.from),
                    point(b.inward)
                ),
            )?;
        } else {
            let to = b.to.unwrap_or(b.from);
            finite2(to, &format!("{field}.to"))?;
            require(
                (to - b.from).length() >= self.numerics.particle_spacing,
                format!("{field}.to"),
                "a 2-D boundary is a segment at least one particle spacing long",
            )?;
            let n = b.frame(2, 1.0, 1.0).normal;
            require(
                n != glam::DVec2::ZERO,
                format!("{field}.inward"),
                format!(
                    "must point off the segment, into the domain: got {}",
                    point(b.inward)
                ),
            )?;
        }
        check_condition(&b.condition, &format!("{field}.condition"))?;
        if let Some(switch) = &b.switch {
            require(
                switch.at.is_finite() && switch.at >= 0.0,
                format!("{field}.switch.at"),
                format!("must be zero or positive, got {}", switch.at),
            )?;
            check_condition(&switch.to, &format!("{field}.switch.to"))?;
        }
        Ok(())
    }
}

/// A wave profile has two points or more, finite, with s in increasing order.
fn check_profile(points: &[(f64, f64, f64)], field: &str) -> Check {
    require(
        points.len() >= 2,
        field,
        format!(
            "needs at least two points (s, eta, u), got {}",
            points.len()
        ),
    )?;
    for (i, &(s, eta, u)) in points.iter().enumerate() {
        require(
            s.is_finite() && eta.is_finite() && u.is_finite(),
            format!("{field}[{i}]"),
            format!("must be finite, got ({s}, {eta}, {u})"),
        )?;
        if i > 0 {
            let before = points[i - 1].0;
            require(
                s > before,
                format!("{field}[{i}]"),
                format!("s must increase: {s} m after {before} m"),
            )?;
        }
    }
    Ok(())
}

fn check_condition(condition: &BoundaryCondition, field: &str) -> Check {
    if let BoundaryCondition::NonReflecting { level } = condition {
        require(
            level.is_finite(),
            format!("{field}.level"),
            "must be finite",
        )?;
    }
    let Some(series) = condition.series() else {
        return Ok(());
    };
    check_series(series, field)
}

/// A series: its file's column and scale, and at least one finite point in time order.
fn check_series(series: &Series, field: &str) -> Check {
    if let Series::File { column, scale, .. } = series {
        require(
            *column >= 1,
            format!("{field}.column"),
            "value columns count from 1",
        )?;
        require(
            scale.is_finite(),
            format!("{field}.scale"),
            "must be finite",
        )?;
    }
    let points = series.points();
    require(
        !points.is_empty(),
        field,
        "the series needs at least one point (t, value)",
    )?;
    for (i, &(t, v)) in points.iter().enumerate() {
        require(
            t.is_finite() && v.is_finite(),
            format!("{field}[{i}]"),
            format!("must be finite, got ({t}, {v})"),
        )?;
    }
    check_time_order(points.iter().map(|p| p.0), field)
}

fn check_bed_shape(shape: &BedShape, field: &str) -> Check {
    let (centre, size, height) = match *shape {
        BedShape::CrossSection { ref profile, angle } => {
            require(
                angle.is_finite(),
                format!("{field}.angle"),
                "must be finite",
            )?;
            require(
                profile.len() >= 2,
                format!("{field}.profile"),
                "needs at least two points (across, elevation)",
            )?;
            points_finite(profile, &format!("{field}.profile"))?;
            return require(
                profile.windows(2).all(|w| w[1].x > w[0].x),
                format!("{field}.profile"),
                "the across coordinates must increase from point to point",
            );
        }
        BedShape::Plane { elevation, slope } => (slope, 1.0, elevation),
        BedShape::ParabolicBump {
            centre,
            radius,
            height,
        }
        | BedShape::Cone {
            centre,
            radius,
            height,
        } => (centre, radius, height),
        BedShape::GaussianBump {
            centre,
            width,
            height,
        } => (centre, width, height),
        BedShape::Bowl {
            centre,
            radius,
            depth,
        } => (centre, radius, depth),
    };
    finite2(centre, field)?;
    positive(size, &format!("{field}: radius or width"))?;
    require(
        height.is_finite(),
        field,
        format!("height, depth or elevation must be finite, got {height}"),
    )
}
