//! The library builds without its default features — the command-line tool's crates
//! (clap, indicatif) and the plots' (plotters, dejavu) — as the Python module and other
//! programs embedding oddrod build it.

use std::process::Command;

fn cargo(args: &[&str]) -> std::process::Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    Command::new(cargo)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        // A target directory of its own: the suite's build is not disturbed, and the
        // check reuses it on the next run.
        .env(
            "CARGO_TARGET_DIR",
            std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-default-features"),
        )
        .output()
        .expect("cargo runs")
}

#[test]
fn the_library_builds_without_the_cli_and_the_plots() {
    let tree = cargo(&[
        "tree",
        "--offline",
        "--no-default-features",
        "--edges",
        "normal",
        "--prefix",
        "none",
    ]);
    assert!(
        tree.status.success(),
        "{}",
        String::from_utf8_lossy(&tree.stderr)
    );
    let tree = String::from_utf8_lossy(&tree.stdout);
    for excluded in [
        "clap ",
        "clap_complete ",
        "indicatif ",
        "plotters ",
        "dejavu ",
    ] {
        assert!(
            !tree.lines().any(|l| l.starts_with(excluded)),
            "{excluded}is a dependency of the library without default features"
        );
    }
    let check = cargo(&[
        "check",
        "--offline",
        "--lib",
        "--no-default-features",
        "--quiet",
    ]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}
