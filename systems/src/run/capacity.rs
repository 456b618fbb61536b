//! What the machine can hold, set against a scene's [`Estimate`] before its particles
//! exist: a run that would exhaust memory or the disk is refused with the figures.

use std::path::Path;

use anyhow::{Result, bail};
use swesph_engine::scene::{Estimate, Scene, human_bytes};

/// Memory a new process may take now (bytes): the kernel's `MemAvailable`, less where a
/// control group (a batch job, a container) sets a tighter limit. None where unknown.
pub fn available_memory() -> Option<f64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb = (meminfo.lines())
        .find_map(|l| l.strip_prefix("MemAvailable:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())?;
    let read = |file: &str| -> Option<f64> {
        let text = std::fs::read_to_string(Path::new("/sys/fs/cgroup").join(file)).ok()?;
        text.trim().parse().ok()
    };
    let cgroup = read("memory.max").map(|max| max - read("memory.current").unwrap_or(0.0));
    Some(cgroup.map_or(kb * 1024.0, |c| c.min(kb * 1024.0)))
}

/// Free space for an unprivileged writer on the file system of `folder`, or of its
/// nearest existing parent (bytes). None where unknown.
pub fn available_disk(folder: &Path) -> Option<f64> {
    let existing = folder.ancestors().find(|p| p.exists())?;
    #[cfg(unix)]
    {
        let stats = nix::sys::statvfs::statvfs(existing).ok()?;
        Some(stats.blocks_available() as f64 * stats.fragment_size() as f64)
    }
    #[cfg(not(unix))]
    {
        let _ = existing;
        None
    }
}

/// A particle count for people: whole below a million, else in powers of ten.
fn count(n: f64) -> String {
    if n < 1e6 {
        format!("{:.0}", n + 0.0)
    } else {
        format!("{n:.2e}")
    }
}

/// The estimate as one line: particles, memory and log size.
pub fn describe(e: &Estimate) -> String {
    let mut line = format!(
        "about {} particles ({} fluid, {} wall, {} bed), {} of memory, a log of {}",
        count(e.fluid_particles + e.wall_particles + e.bed_particles),
        count(e.fluid_particles),
        count(e.wall_particles),
        count(e.bed_particles),
        human_bytes(e.memory_bytes),
        human_bytes(e.log_bytes),
    );
    if e.frames > 1e4 {
        line += &format!(" in {} frames", count(e.frames));
    }
    line
}

/// The scene's estimate, or an error when it would not fit the memory or the disk
/// under `out`; `anyway` skips the refusal.
pub fn check_capacity(scene: &Scene, out: &Path, anyway: bool) -> Result<Estimate> {
    let e = scene
        .estimate()
        .map_err(|(field, message)| anyhow::anyhow!("scene {}: {field}: {message}", scene.name))?;
    if anyway {
        return Ok(e);
    }
    let over = |need: f64, have: Option<f64>| have.filter(|&have| need > have);
    let hint = "give a coarser --dx (or a longer outputs.frame_interval), or pass --no-size-check to run anyway";
    if let Some(have) = over(e.memory_bytes, available_memory()) {
        bail!(
            "scene {} at dx = {} m: {}: more memory than the {} available; {hint}",
            scene.name,
            scene.numerics.particle_spacing,
            describe(&e),
            human_bytes(have)
        );
    }
    if let Some(have) = over(e.log_bytes, available_disk(out)) {
        bail!(
            "scene {} at dx = {} m: {}: more than the {} free under {}; {hint}",
            scene.name,
            scene.numerics.particle_spacing,
            describe(&e),
            human_bytes(have),
            out.display()
        );
    }
    Ok(e)
}
