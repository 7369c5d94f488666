//! Every scenario shipped in `examples/` loads, validates and runs its first steps.

use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

#[test]
fn shipped_scenarios_load_and_run() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let scenario = Scenario::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            let mut short = scenario.clone();
            short.time.duration = 20.0 * short.time.dt;
            short.time.output_interval = 10.0 * short.time.dt;
            let mut sim = Simulation::new(short).unwrap();
            let status = sim.run(&mut Recorder::new(true), |_| {});
            assert_eq!(status, RunStatus::Completed, "{}", path.display());
            count += 1;
        }
    }
    assert!(count > 0, "no scenarios in examples/");
}
