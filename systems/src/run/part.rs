//! Where a run's steps are taken: all in this process, or this rank's share of a run on
//! several (E15), rank 0 holding the whole run for the outputs.

use std::sync::Arc;

use crate::distributed::{Ranks, Transport, gather_whole, split_among_ranks};
use crate::simulation::{Due, Simulation};

/// This process's part of a run.
pub(super) enum Part {
    /// The whole run.
    One,
    /// A rank's share; on rank 0, the whole run as well, set from all ranks' before each
    /// output ([`gather_whole`]).
    Ranks { whole: Option<Box<Simulation>> },
}

impl Part {
    /// Splits `sim` among the ranks of `transport`, or keeps it whole without one;
    /// `whole()` builds rank 0's whole run.
    pub(super) fn of(
        sim: &mut Simulation,
        transport: Option<Arc<dyn Transport>>,
        whole: impl FnOnce() -> anyhow::Result<Simulation>,
    ) -> anyhow::Result<Self> {
        let Some(transport) = transport else {
            return Ok(Self::One);
        };
        let whole = if transport.rank() == 0 {
            Some(Box::new(whole()?))
        } else {
            None
        };
        split_among_ranks(sim, transport).map_err(anyhow::Error::msg)?;
        Ok(Self::Ranks { whole })
    }

    /// Whether this process writes the run's files.
    pub(super) fn writes(&self) -> bool {
        matches!(self, Self::One | Self::Ranks { whole: Some(_) })
    }

    /// Whether any rank says so, of each, in one reduction (this process, without ranks).
    pub(super) fn any<const N: usize>(&self, sim: &Simulation, yes: [bool; N]) -> [bool; N] {
        match self {
            Self::One => yes,
            Self::Ranks { .. } => sim.world.resource::<Ranks>().any_of(yes),
        }
    }

    /// The whole run, for outputs `due`: `sim` itself, or on ranks, rank 0's whole run
    /// set from all ranks' (every rank calls this at once; none but rank 0 gets one).
    pub(super) fn view<'a>(
        &'a mut self,
        sim: &'a mut Simulation,
        due: Due,
    ) -> Option<&'a mut Simulation> {
        match self {
            Self::One => Some(sim),
            Self::Ranks { whole } => {
                gather_whole(sim, whole.as_deref_mut(), due.keyframe);
                whole.as_deref_mut()
            }
        }
    }

    /// The fluid columns of the whole run.
    pub(super) fn columns(&self, sim: &mut Simulation) -> usize {
        match self {
            Self::One => sim.fluid_count(),
            Self::Ranks { .. } => sim.world.resource::<Ranks>().columns(),
        }
    }

    /// One step; on ranks, all stop where any goes unstable, each with the message one
    /// process gives.
    pub(super) fn step(&self, sim: &mut Simulation) -> Result<(), String> {
        let result = sim.step();
        match self {
            Self::One => result,
            Self::Ranks { .. } => {
                let ranks = sim.world.resource::<Ranks>();
                match ranks.any(result.is_err()) {
                    true => Err(ranks.first_fault(result.err().as_deref())),
                    false => Ok(()),
                }
            }
        }
    }
}
