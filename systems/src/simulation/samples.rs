//! What a simulation shows between steps: its fluid as a frame, its point and line
//! gauges.

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use swesph_engine::bed::BedFit;
use swesph_engine::components::{
    BedSample, Density, FluidColumn, Mass, Position, SmoothingLength, Velocity,
};
use swesph_engine::record::{GaugeSample, LineSample, ParticleFrame};
use swesph_engine::resources::Physics;

use super::Simulation;
use crate::interpolate::FrameIndex;

impl Simulation {
    /// The fluid state as a frame.
    pub fn frame(&mut self) -> ParticleFrame {
        let clock = self.clock();
        let rho_w = self.world.resource::<Physics>().water_density;
        let mut q = self.world.query_filtered::<(
            &Position,
            &Velocity,
            &Density,
            &SmoothingLength,
            &Mass,
            Option<&BedSample>,
        ), With<FluidColumn>>();
        let mut f = ParticleFrame {
            time: clock.time,
            step: clock.step,
            x: Vec::new(),
            y: Vec::new(),
            depth: Vec::new(),
            vx: Vec::new(),
            vy: Vec::new(),
            h: Vec::new(),
            mass: Vec::new(),
            bed: Vec::new(),
        };
        for (x, v, rho, h, m, bed) in q.iter(&self.world) {
            f.x.push(x.0.x);
            f.y.push(x.0.y);
            f.depth.push(rho.0 / rho_w);
            f.vx.push(v.0.x);
            f.vy.push(v.0.y);
            f.h.push(h.0);
            f.mass.push(m.0);
            f.bed.push(bed.map_or(0.0, |b| b.0.elevation));
        }
        f
    }

    /// Depth and velocity at each point gauge, and every line gauge sampled alike, from
    /// one frame: the Shepard-normalised SPH interpolation of
    /// [`crate::interpolate::shepard_sample`], the points in parallel.
    pub fn gauge_samples(&mut self) -> (GaugeSample, Vec<LineSample>) {
        let frame = self.frame();
        let sample = self.sampler(&frame);
        let samples: Vec<_> = (self.scene.outputs.gauges.par_iter())
            .map(|g| sample(g.position))
            .collect();
        let points = GaugeSample {
            time: frame.time,
            depth: samples.iter().map(|s| s.depth).collect(),
            vx: samples.iter().map(|s| s.velocity.x).collect(),
            vy: samples.iter().map(|s| s.velocity.y).collect(),
        };
        (points, self.line_samples(&frame, sample))
    }

    /// Every line gauge through `sample`. The water surface is interpolated as a whole
    /// (so a lake at rest reads level up to its shore), and is the bed, as the fluid
    /// sees it (E6), where the line is dry or the interpolated surface would lie below
    /// it.
    fn line_samples(
        &self,
        frame: &ParticleFrame,
        sample: impl Fn(DVec2) -> crate::interpolate::PointSample + Sync,
    ) -> Vec<LineSample> {
        let fit = self.world.get_resource::<BedFit>();
        let bed_at = |p| fit.and_then(|f| f.at(p)).map_or(0.0, |b| b.elevation);
        (self.scene.outputs.lines.iter().enumerate())
            .map(|(i, line)| {
                let mut out = LineSample {
                    time: frame.time,
                    line: i as u32,
                    x: Vec::new(),
                    y: Vec::new(),
                    depth: Vec::new(),
                    surface: Vec::new(),
                    vx: Vec::new(),
                    vy: Vec::new(),
                };
                let points: Vec<DVec2> = line.positions().collect();
                let samples: Vec<_> = points.par_iter().map(|&p| sample(p)).collect();
                for (p, s) in points.into_iter().zip(samples) {
                    out.x.push(p.x);
                    out.y.push(p.y);
                    out.depth.push(s.depth);
                    out.surface.push(s.surface.max(bed_at(p)));
                    out.vx.push(s.velocity.x);
                    out.vy.push(s.velocity.y);
                }
                out
            })
            .collect()
    }

    /// Depth and velocity at a point of `frame`, read through a [`FrameIndex`] of it.
    fn sampler<'f>(
        &self,
        frame: &'f ParticleFrame,
    ) -> impl Fn(DVec2) -> crate::interpolate::PointSample + Sync + 'f {
        let physics = *self.world.resource::<Physics>();
        let index = FrameIndex::new(frame);
        move |p| index.sample(&physics.kernel, physics.water_density, p)
    }
}
