//! The ranks of a run started by `mpirun` (built with the feature `mpi`, method E15).

use std::sync::Arc;

use anyhow::Result;
use swesph::distributed::Transport;

/// The ranks this process is one of, MPI kept running while it lives.
pub struct Launched {
    #[cfg(feature = "mpi")]
    _universe: swesph::distributed::mpi::Universe,
    pub transport: Arc<dyn Transport>,
}

/// The ranks `mpirun` started this process among; none where it runs alone or was built
/// without MPI.
#[cfg(feature = "mpi")]
pub fn launched() -> Result<Option<Launched>> {
    let (universe, transport) = swesph::distributed::mpi::join().map_err(anyhow::Error::msg)?;
    Ok((transport.ranks() > 1).then_some(Launched {
        _universe: universe,
        transport,
    }))
}

/// The ranks `mpirun` started this process among; none where it runs alone or was built
/// without MPI.
#[cfg(not(feature = "mpi"))]
pub fn launched() -> Result<Option<Launched>> {
    Ok(None)
}
