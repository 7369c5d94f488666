//! The Python package (`python/`): built with maturin into a virtual environment under
//! `target/`, then tested with pytest (`python/tests`) against this build's CLI — its
//! runs against the CLI's files bit for bit, its dispersion relations against
//! `oddrod dispersion --json`, its refusals, Ctrl-C, the released interpreter lock, and
//! the quickstart example.
//!
//! Needs `python3` (≥ 3.9, with `venv` and `pip`; `ODDROD_PYTHON` names another) and,
//! the first time, the package index for maturin, numpy, pytest and matplotlib.

use std::path::Path;
use std::process::Command;

/// Runs `command`, failing the test with its output if it fails.
fn check(command: &mut Command, what: &str) {
    let out = command
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start {command:?}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({command:?}):\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_python_package_passes_its_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let venv = root.join("target").join("python-venv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let system = std::env::var("ODDROD_PYTHON").unwrap_or_else(|_| "python3".into());
        check(
            Command::new(&system).args(["-m", "venv"]).arg(&venv),
            "creating a virtual environment (python3 -m venv; ODDROD_PYTHON names another python)",
        );
    }
    check(
        Command::new(&python).args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "maturin>=1.16,<2",
            "numpy",
            "pytest",
            "matplotlib",
        ]),
        "installing maturin, numpy, pytest and matplotlib (for the quickstart example)",
    );
    // The build shares this crate's build directory (the workspace's target/), and finds
    // maturin on the environment's path.
    let path = std::env::join_paths(std::iter::once(venv.join("bin")).chain(
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
    ))
    .expect("a path");
    check(
        Command::new(&python)
            .env("PATH", &path)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .args(["--no-build-isolation", "--force-reinstall", "--no-deps"])
            .arg(root),
        "building and installing the package (pip install .)",
    );
    check(
        Command::new(&python)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(root.join("python").join("tests"))
            .env("ODDROD_CLI", env!("CARGO_BIN_EXE_oddrod"))
            .current_dir(root),
        "the Python tests (pytest python/tests)",
    );
}
