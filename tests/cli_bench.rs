//! `oddrod bench` prints its tables, and refuses bad arguments with one line and exit
//! code 2.

use std::process::{Command, Output};

fn bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .arg("bench")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn prints_the_step_cost_table_and_the_near_linear_rate() {
    let output = bench(&[
        "--sizes",
        "16,32",
        "--no-reference",
        "--no-sweep",
        "--repeat",
        "2",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for n in ["16", "32"] {
        let row = stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(n))
            .unwrap_or_else(|| panic!("no row for N = {n}:\n{stdout}"));
        let cost: f64 = row.split_whitespace().nth(2).unwrap().parse().unwrap();
        assert!(cost > 0.0 && cost.is_finite(), "{row}");
        // The slowest of the repeated runs against the fastest, never below it.
        let spread = row.split_whitespace().last().unwrap();
        let percent: f64 = spread
            .strip_prefix('+')
            .and_then(|s| s.strip_suffix('%'))
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no spread in {row}"));
        assert!(percent >= 0.0, "{row}");
    }
    // The periodic tables, free and held, after the ring's.
    line(&stdout, "Step cost: periodic filament");
    line(
        &stdout,
        "Step cost: the same periodic filament with its period held",
    );
    let rate = line(&stdout, "Near the linear regime");
    assert!(number_after(rate, ": ") > 0.0, "{rate}");
}

/// `--rings` adds the many-rings table: a row per ring count, with its vertices.
#[test]
fn prints_the_many_rings_table() {
    let output = bench(&[
        "--sizes",
        "16",
        "--no-reference",
        "--no-sweep",
        "--setup-sizes",
        "0",
        "--repeat",
        "1",
        "--rings",
        "4",
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    line(&stdout, "Many rings: rings of 64 vertices");
    let row = stdout
        .lines()
        .find(|l| l.split_whitespace().take(2).eq(["4", "256"]))
        .unwrap_or_else(|| panic!("no row for 4 rings:\n{stdout}"));
    let cost: f64 = row.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(cost > 0.0 && cost.is_finite(), "{row}");
}

/// The first line of `stdout` that starts with `start`.
fn line<'a>(stdout: &'a str, start: &str) -> &'a str {
    stdout
        .lines()
        .find(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starting {start:?}:\n{stdout}"))
}

/// The number right after `marker` in `line` (up to a space or a `×`).
fn number_after(line: &str, marker: &str) -> f64 {
    line.split(marker)
        .nth(1)
        .and_then(|rest| rest.split([' ', '×']).next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number after {marker:?} in {line}"))
}

/// The sweep line: a speed-up, and what it lost to the machine and to the sweep itself.
#[test]
fn prints_the_sweep_speed_up_and_its_losses() {
    let output = bench(&["--sizes", "16", "--no-reference", "--repeat", "1"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    let sweep = line(&stdout, "Sweep of 16 points");
    let speed_up = number_after(sweep, "speed-up ");
    assert!(speed_up > 0.0 && speed_up.is_finite(), "{sweep}");
    let losses = line(&stdout, "  side by side");
    let fills: Vec<f64> = losses
        .split("filled ")
        .nth(1)
        .unwrap()
        .split('%')
        .filter_map(|part| part.split_whitespace().last()?.parse().ok())
        .collect();
    assert_eq!(fills.len(), 2, "{losses}");
    assert!(fills.iter().all(|&f| f > 0.0 && f <= 100.0), "{losses}");
}

#[test]
fn refuses_bad_arguments_with_one_line() {
    for (args, mentions) in [
        (
            &["--sizes", "4", "--no-reference", "--no-sweep"][..],
            "--sizes",
        ),
        (
            &[
                "--sizes",
                "16",
                "--no-sweep",
                "--reference",
                "no/such/file.toml",
            ][..],
            "no/such/file.toml",
        ),
        (
            &[
                "--sizes",
                "16",
                "--no-reference",
                "--no-sweep",
                "--repeat",
                "0",
            ][..],
            "--repeat",
        ),
    ] {
        let output = bench(args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr:?}");
        assert!(stderr.contains(mentions), "{stderr}");
    }
}
