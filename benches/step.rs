//! Criterion benchmarks (`cargo bench --bench step`):
//! - `step/N`: one integrator step of the step-cost workload of `oddrod bench` (a ring
//!   carrying a large m = 2 wave) for 64 … 16384 vertices, with throughput in vertices
//!   so that linear scaling reads as a constant rate;
//! - `near_linear/128`: one step of the near-linear workload (the set-up example's ring
//!   with a small seed: steps that reuse one factorisation for hundreds of steps);
//! - `reference`: time to solution of `examples/bench_reference.toml`.
//!
//! The rod keeps moving across iterations, so the step cost is averaged over the
//! transient into the travelling wave.

use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use oddrod::bench::{
    NEAR_LINEAR_DT, NEAR_LINEAR_VERTICES, STEP_COST_DT, near_linear_text, step_cost_scenario,
};
use oddrod::integrator::Integrator;
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

fn step_cost(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for vertices in [64, 256, 1024, 4096, 16384] {
        let scenario = step_cost_scenario(vertices, 1).expect("workload");
        let mut model = oddrod::scenario::build(&scenario).expect("model");
        let mut integrator = Integrator::new(&model, Default::default()).expect("integrator");
        group.throughput(Throughput::Elements(vertices as u64));
        group.bench_function(BenchmarkId::from_parameter(vertices), |b| {
            b.iter(|| integrator.step(&mut model, STEP_COST_DT).expect("step"))
        });
    }
    group.finish();
}

fn reference(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/bench_reference.toml");
    let text = std::fs::read_to_string(path).expect("reference scenario");
    let mut group = c.benchmark_group("reference");
    group.sample_size(10);
    group.bench_function("ring_128_to_t200", |b| {
        b.iter(|| {
            let scenario = Scenario::parse(&text, &[]).expect("scenario");
            let mut sim = Simulation::new(scenario).expect("simulation");
            let status = sim.run(&mut Recorder::new(false), |_| {});
            assert!(matches!(status, RunStatus::Completed));
        })
    });
    group.finish();
}

fn near_linear(c: &mut Criterion) {
    let scenario = Scenario::parse(&near_linear_text(1), &[]).expect("workload");
    let mut group = c.benchmark_group("near_linear");
    group.sample_size(10);
    group.bench_function(BenchmarkId::from_parameter(NEAR_LINEAR_VERTICES), |b| {
        // Restart from the seed every 10⁴ steps (t = 10), before the wave grows out of
        // the near-linear regime; only the steps are timed.
        b.iter_custom(|iterations| {
            let mut elapsed = Duration::ZERO;
            let mut remaining = iterations;
            while remaining > 0 {
                let chunk = remaining.min(10_000);
                let mut model = oddrod::scenario::build(&scenario).expect("model");
                let mut integrator =
                    Integrator::new(&model, Default::default()).expect("integrator");
                let clock = Instant::now();
                for _ in 0..chunk {
                    integrator.step(&mut model, NEAR_LINEAR_DT).expect("step");
                }
                elapsed += clock.elapsed();
                remaining -= chunk;
            }
            elapsed
        })
    });
    group.finish();
}

criterion_group!(benches, step_cost, near_linear, reference);
criterion_main!(benches);
