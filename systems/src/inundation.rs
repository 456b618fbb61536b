//! What a flood or a tsunami reaches, over every step of a run:
//! - the maximum run-up: the highest bed elevation under any fluid column inside each of
//!   the scene's run-up zones. Every column is water, so on a beach the landward-most
//!   column marks the shoreline and its bed is the run-up;
//! - the wet/dry edge along each run-up line: the column furthest from the line's
//!   seaward end within its corridor, its bed elevation, and the furthest reach of the run;
//! - the flood maps of [`crate::maps`].

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use swesph_engine::components::{BedSample, FluidColumn, Position};
use swesph_engine::record::InundationState;
use swesph_engine::scene::{Discretisation, RunupLine, RunupZone, Scene};

use crate::maps::FloodMaps;
use crate::simulation::Simulation;

/// Where and when the water stood highest in a zone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunupPoint {
    /// Bed elevation under the column (m).
    pub elevation: f64,
    /// x of the column (m).
    pub x: f64,
    /// y of the column (m).
    pub y: f64,
    /// When (s).
    pub time: f64,
}

/// The maximum run-up of one zone; `reached` is none where water never entered it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Runup {
    /// The zone's name.
    pub zone: String,
    /// None where water never entered the zone.
    pub reached: Option<RunupPoint>,
}

/// The running maxima of a run's zones.
pub struct RunupTracker {
    zones: Vec<RunupZone>,
    dimension: usize,
    best: Vec<Option<RunupPoint>>,
}

impl RunupTracker {
    /// The run-up zones of `scene`, none reached yet.
    pub fn new(scene: &Scene) -> Self {
        Self {
            zones: scene.outputs.runup.clone(),
            dimension: scene.dimension,
            best: vec![None; scene.outputs.runup.len()],
        }
    }

    /// True for a scene without run-up zones.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// The zones' maxima so far.
    pub fn runup(&self) -> Vec<Runup> {
        (self.zones.iter().zip(&self.best))
            .map(|(z, b)| Runup {
                zone: z.name.clone(),
                reached: *b,
            })
            .collect()
    }
}

impl Simulation {
    /// Takes the fluid's state now into the tracker's maxima.
    pub fn observe_runup(&mut self, tracker: &mut RunupTracker) {
        if tracker.is_empty() {
            return;
        }
        let time = self.clock().time;
        let mut q =
            (self.world).query_filtered::<(&Position, Option<&BedSample>), With<FluidColumn>>();
        for (x, bed) in q.iter(&self.world) {
            let elevation = bed.map_or(0.0, |b| b.0.elevation);
            for (zone, best) in tracker.zones.iter().zip(&mut tracker.best) {
                if best.is_some_and(|b| b.elevation >= elevation)
                    || !zone.region.contains(x.0, tracker.dimension)
                {
                    continue;
                }
                *best = Some(RunupPoint {
                    elevation,
                    x: x.0.x,
                    y: x.0.y,
                    time,
                });
            }
        }
    }
}

/// The wet/dry edge on a run-up line: how far along the line it is (m from `from`), the
/// column there and its bed elevation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Distance along the line from its seaward end (m).
    pub distance: f64,
    /// x of the column (m).
    pub x: f64,
    /// y of the column (m).
    pub y: f64,
    /// Bed elevation under it (m).
    pub elevation: f64,
    /// When (s).
    pub time: f64,
}

/// The furthest reach of the water along one run-up line; none where no column entered
/// its corridor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reach {
    /// The line's name.
    pub line: String,
    /// None where water never reached the line's corridor.
    pub reached: Option<Edge>,
}

/// The edges of a run's run-up lines: the furthest reach over every step, and the edge
/// at each gauge time as CSV rows.
pub struct ReachTracker {
    lines: Vec<RunupLine>,
    spacing: f64,
    furthest: Vec<Option<Edge>>,
    /// The edges of the state being observed.
    now: Vec<Option<Edge>>,
    csv: String,
}

impl ReachTracker {
    /// The run-up lines of `scene`, whose corridors default to the particle spacing dx.
    pub fn new(scene: &Scene, dx: f64) -> Self {
        Self {
            lines: scene.outputs.runup_lines.clone(),
            spacing: dx,
            furthest: vec![None; scene.outputs.runup_lines.len()],
            now: vec![None; scene.outputs.runup_lines.len()],
            csv: "t,line,distance,x,y,elevation\n".into(),
        }
    }

    /// True for a scene without run-up lines.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Takes a column into the edges now: the furthest column along each line within its
    /// corridor.
    fn take(&mut self, x: DVec2, elevation: f64, time: f64) {
        for (line, edge) in self.lines.iter().zip(&mut self.now) {
            let length = (line.to - line.from).length();
            let along = (line.to - line.from) / length;
            let q = x - line.from;
            let distance = q.dot(along);
            let inside = (0.0..=length).contains(&distance)
                && (q - distance * along).length() <= line.width.unwrap_or(self.spacing);
            if inside && edge.is_none_or(|e| e.distance < distance) {
                *edge = Some(Edge {
                    distance,
                    x: x.x,
                    y: x.y,
                    elevation,
                    time,
                });
            }
        }
    }

    /// The furthest reach of each line so far.
    pub fn reach(&self) -> Vec<Reach> {
        (self.lines.iter().zip(&self.furthest))
            .map(|(l, e)| Reach {
                line: l.name.clone(),
                reached: *e,
            })
            .collect()
    }

    /// The edge of every line at each gauge time: t,line,distance,x,y,elevation, blank
    /// where the corridor is dry.
    pub fn csv(&self) -> &str {
        &self.csv
    }
}

impl Simulation {
    /// Takes the edges now into the tracker's furthest reach, and into its series when
    /// `record`.
    pub fn observe_reach(&mut self, tracker: &mut ReachTracker, record: bool) {
        use std::fmt::Write as _;
        if tracker.is_empty() {
            return;
        }
        let time = self.clock().time;
        tracker.now.fill(None);
        let mut q =
            (self.world).query_filtered::<(&Position, Option<&BedSample>), With<FluidColumn>>();
        for (x, bed) in q.iter(&self.world) {
            tracker.take(x.0, bed.map_or(0.0, |b| b.0.elevation), time);
        }
        for (k, &edge) in tracker.now.iter().enumerate() {
            if let Some(e) = edge
                && tracker.furthest[k].is_none_or(|f| f.distance < e.distance)
            {
                tracker.furthest[k] = Some(e);
            }
            if record {
                let name = &tracker.lines[k].name;
                let _ = match edge {
                    Some(e) => writeln!(
                        tracker.csv,
                        "{time},{name},{},{},{},{}",
                        e.distance, e.x, e.y, e.elevation
                    ),
                    None => writeln!(tracker.csv, "{time},{name},,,,"),
                };
            }
        }
    }
}

/// Everything a run tracks of where the water went.
pub struct Inundation {
    /// Maximum run-up per zone.
    pub runup: RunupTracker,
    /// Furthest reach per run-up line.
    pub reach: ReachTracker,
    /// The flood maps, where the scene asks for any.
    pub maps: Option<FloodMaps>,
}

impl Inundation {
    /// The trackers `sim`'s scene asks for, empty.
    pub fn of(sim: &Simulation) -> Self {
        Self {
            runup: RunupTracker::new(&sim.scene),
            reach: ReachTracker::new(&sim.scene, sim.world.resource::<Discretisation>().spacing),
            maps: FloodMaps::of(sim),
        }
    }

    /// Whether the scene asks for any of them: run-up zones or lines, or flood maps.
    pub fn watches(&self) -> bool {
        !(self.runup.is_empty() && self.reach.is_empty() && self.maps.is_none())
    }

    /// Every maximum so far, for a keyframe.
    pub fn state(&self) -> InundationState {
        let (maps, maps_last) = self
            .maps
            .as_ref()
            .map_or((Vec::new(), None), FloodMaps::state);
        InundationState {
            maps,
            maps_last,
            runup: (self.runup.best.iter())
                .map(|b| b.map(|p| [p.elevation, p.x, p.y, p.time]))
                .collect(),
            reach: (self.reach.furthest.iter())
                .map(|e| e.map(|e| [e.distance, e.x, e.y, e.elevation, e.time]))
                .collect(),
        }
    }

    /// The maxima a keyframe kept, so that the run goes on taking them in; an error
    /// where they do not fit the scene.
    pub fn restore(&mut self, saved: &InundationState) -> Result<(), String> {
        let fits = |what: &str, saved: usize, here: usize| match saved == here {
            true => Ok(()),
            false => Err(format!(
                "the keyframe has {saved} {what}, this scene {here}"
            )),
        };
        fits("run-up zones", saved.runup.len(), self.runup.best.len())?;
        fits("run-up lines", saved.reach.len(), self.reach.furthest.len())?;
        match &mut self.maps {
            Some(maps) => maps.restore(&saved.maps, saved.maps_last)?,
            None => fits("flood map cells", saved.maps.len(), 0)?,
        }
        self.runup.best = (saved.runup.iter())
            .map(|b| {
                b.map(|[elevation, x, y, time]| RunupPoint {
                    elevation,
                    x,
                    y,
                    time,
                })
            })
            .collect();
        self.reach.furthest = (saved.reach.iter())
            .map(|e| {
                e.map(|[distance, x, y, elevation, time]| Edge {
                    distance,
                    x,
                    y,
                    elevation,
                    time,
                })
            })
            .collect();
        Ok(())
    }

    /// Takes the state after a step into every maximum: the run-up's after every step,
    /// the maps' where they are due ([`FloodMaps::due`]).
    pub fn observe(&mut self, sim: &mut Simulation) {
        sim.observe_runup(&mut self.runup);
        sim.observe_reach(&mut self.reach, false);
        if let Some(maps) = &mut self.maps
            && maps.due(sim.clock().time, sim.end_time())
        {
            sim.observe_maps(maps);
        }
    }
}
