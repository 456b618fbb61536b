//! The step does not allocate per step: lists, grids and solver workspaces keep their
//! capacity from step to step and grow only when the flow needs more (new smoothing
//! length levels, a wider extent), which is rare. Counted with a global allocator that
//! tallies every call.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use swesph::simulation::Simulation;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Steps run inside the run's worker pool, as `swesph run` does; from outside a pool
/// every parallel loop would queue its jobs through rayon's injector, which allocates.
#[test]
fn warm_steps_allocate_only_to_grow() {
    swesph::engine::parallel::in_worker_pool(Some(2), count_warm_allocations).unwrap();
}

fn count_warm_allocations() {
    for (file, dx, until) in [
        ("dam_break_wet_1d.ron", 0.01, 6.0),
        ("radial_dam_break.ron", 0.02, 20.0),
    ] {
        let mut scene = common::with(common::scene(file), Some(dx), Some(until));
        scene.outputs.frame_interval = 0.0;
        scene.outputs.gauges.clear();
        let mut sim = Simulation::new(scene);
        sim.due_outputs();
        for _ in 0..100 {
            sim.step().unwrap();
        }
        let steps = 100;
        let mut counts = Vec::new();
        for _ in 0..3 {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            for _ in 0..steps {
                sim.step().unwrap();
            }
            counts.push(ALLOCATIONS.load(Ordering::Relaxed) - before);
        }
        assert!(
            !sim.finished(),
            "{file}: the windows must fall inside the run"
        );
        println!("{file}: allocations in three windows of {steps} warm steps: {counts:?}");
        // A per-step allocation would give at least `steps` in every window; growth dies
        // out as the capacities reach what the flow needs.
        assert!(counts.iter().all(|&c| c * 4 < steps), "{file}: {counts:?}");
        assert!(counts[2] <= counts[0], "{file}: not dying out: {counts:?}");
    }
}
