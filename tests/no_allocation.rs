//! The stepping loop allocates nothing: once the integrator has seen its
//! sparsity pattern, steps that refactorise the Newton matrix and steps that reuse it
//! run without a single heap allocation — for inertial and overdamped rings with every
//! smooth force, for a clamped filament under an end load, and for a compressed periodic
//! filament with anisotropic friction.
//!
//! A counting global allocator sees every allocation of this test binary, so the binary
//! holds a single test: with several, the harness allocates on its own thread (reporting
//! one test's end) while another test counts.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;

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

/// Steps `scenario` 50 times to warm up, then 200 more, and returns the allocations
/// and factorisations of those 200 steps.
fn allocations_while_stepping(scenario: &str) -> (usize, usize) {
    let mut model = model_from(scenario);
    let mut integrator = integrator_for(&model);
    let dt = 0.01;
    for _ in 0..50 {
        integrator.step(&mut model, dt).expect("warm-up step");
    }
    let mut factorizations = 0;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..200 {
        let info = integrator.step(&mut model, dt).expect("step");
        factorizations += info.factorizations;
    }
    (ALLOCATIONS.load(Ordering::Relaxed) - before, factorizations)
}

const RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 128\n\
    perturbation = [{ mode = 2, amplitude = 0.3 }]\n\
    [material]\nzeta = 2.0\nviscosity = 0.5\n\
    [environment]\nfriction = 0.5\npressure = { chi = 1.0, target_area = 2.5 }\n\
    [time]\ndt = 0.01\nduration = 10\noutput_interval = 1\n";

#[test]
fn stepping_allocates_nothing() {
    let overdamped = RING.replace("viscosity = 0.5\n", "viscosity = 0.5\ndensity = 0.0\n");
    let clamped = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n\
        perturbation = [{ mode = 1, amplitude = 0.05 }]\n\
        [material]\nzeta = 2.0\n[environment]\nfriction = 1.0\n\
        [boundary]\nstart = { condition = \"clamped\" }\n\
        end = { condition = \"free\", force = [0.0, -0.5] }\n\
        [time]\ndt = 0.01\nduration = 10\noutput_interval = 1\n";
    let periodic = "[filament]\nshape = \"periodic\"\nlength = 6.283185307179586\nvertices = 128\n\
        perturbation = [{ mode = 2, amplitude = 0.3 }]\n\
        [material]\nzeta = 2.0\nviscosity = 0.5\n\
        [environment]\ntension = -1.5\nfriction = { tangential = 0.5, normal = 1.0 }\n\
        [time]\ndt = 0.01\nduration = 10\noutput_interval = 1\n";
    for (case, scenario) in [
        ("an inertial ring", RING),
        ("an overdamped ring", overdamped.as_str()),
        ("a clamped filament", clamped),
        ("a periodic filament", periodic),
    ] {
        let (allocations, factorizations) = allocations_while_stepping(scenario);
        assert!(factorizations > 0, "{case}: the test must refactorise");
        assert_eq!(
            allocations, 0,
            "{case}: {allocations} allocations in 200 steps ({factorizations} factorisations)"
        );
    }
}
