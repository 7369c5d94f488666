//! `oddrod dispersion` and `oddrod phase` on the command line: JSON of DESIGN §5,
//! files written, and one-line errors with a non-zero exit for invalid ranges.

use std::process::Command;

fn oddrod(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn ring_json_lists_both_roots_larger_real_part_first() {
    let (code, stdout, stderr) = oddrod(&[
        "dispersion",
        "ring",
        "--radius",
        "1",
        "--zeta",
        "4",
        "--beta",
        "15",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let entries = v.as_array().unwrap();
    let modes: Vec<u64> = entries.iter().map(|e| e["m"].as_u64().unwrap()).collect();
    assert_eq!(modes, (2..=8).collect::<Vec<u64>>());
    for e in entries {
        let roots = e["roots"].as_array().unwrap();
        assert_eq!(roots.len(), 2);
        assert!(roots[0][0].as_f64().unwrap() >= roots[1][0].as_f64().unwrap());
    }
    // m = 3 grows at β = 15 (the paper's friction-selected mode) and travels (Im λ < 0).
    let m3 = &entries[1]["roots"][0];
    assert!(m3[0].as_f64().unwrap() > 0.4 && m3[1].as_f64().unwrap() < 0.0);
}

/// `dispersion flat --vertices N` adds the discrete periodic filament's rates, which
/// approach the continuum's at second order in Δs.
#[test]
fn flat_json_adds_the_discrete_periodic_spectrum() {
    let (code, stdout, stderr) = oddrod(&[
        "dispersion",
        "flat",
        "--zeta",
        "3",
        "--tension",
        "-1",
        "--q",
        "1:3:3",
        "--vertices",
        "32",
        "--vertices",
        "64",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for e in v.as_array().unwrap() {
        let re = |r: &serde_json::Value| r[0][0].as_f64().unwrap();
        let im = |r: &serde_json::Value| r[0][1].as_f64().unwrap();
        let continuum = &e["roots"];
        let error = |n: &str| {
            let d = &e["discrete"][n];
            (re(d) - re(continuum)).hypot(im(d) - im(continuum))
        };
        let order = (error("32") / error("64")).log2();
        assert!((1.9..2.1).contains(&order), "q = {}: order {order}", e["q"]);
    }
    let (code, _, stderr) = oddrod(&["dispersion", "flat", "--vertices", "64", "--length", "0"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--length"), "{stderr}");
}

#[test]
fn flat_json_and_files() {
    let dir = std::env::temp_dir().join(format!("oddrod-disp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, stdout, stderr) = oddrod(&[
        "dispersion",
        "flat",
        "--zeta",
        "1",
        "--q",
        "0:2:5",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 5);
    assert_eq!(v[2]["q"].as_f64(), Some(1.0));
    // q = ζ is marginal: Re λ₊ = 0.
    assert!(v[2]["roots"][0][0].as_f64().unwrap().abs() < 1e-12);
    for f in ["dispersion.csv", "dispersion.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let (code, _, stderr) = oddrod(&[
        "phase",
        "--radius",
        "1",
        "--zeta",
        "0:8:9",
        "--beta",
        "0:30:4",
        "--out",
        dir.join("phase").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let csv = std::fs::read_to_string(dir.join("phase/phase.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("zeta,beta,mode"));
    assert_eq!(csv.lines().count(), 1 + 9 * 4);
    assert!(
        csv.lines().any(|l| l == "4,0,2"),
        "ζ = 4, β = 0 selects m = 2"
    );
    assert!(dir.join("phase/phase.png").exists());
}

#[test]
fn invalid_ranges_fail_with_one_line() {
    let bad: &[&[&str]] = &[
        &[
            "phase",
            "--zeta",
            "2:1:5",
            "--beta",
            "0:1:3",
            "--out",
            "/tmp/never",
        ],
        &[
            "phase",
            "--zeta",
            "0:1:0",
            "--beta",
            "0:1:3",
            "--out",
            "/tmp/never",
        ],
        &[
            "phase",
            "--zeta",
            "0:1:3",
            "--beta",
            "0:x:3",
            "--out",
            "/tmp/never",
        ],
        &[
            "phase",
            "--zeta",
            "0:1:3",
            "--beta",
            "-1:1:3",
            "--out",
            "/tmp/never",
        ],
        &[
            "phase",
            "--zeta",
            "0:1:3",
            "--beta",
            "0:1:3",
            "--radius",
            "0",
            "--out",
            "/tmp/never",
        ],
        &["dispersion", "flat", "--q", "0:1"],
        &["dispersion", "flat", "--q", "-1:1:3"],
        &["dispersion", "ring", "--m", "1:4"],
        &["dispersion", "ring", "--m", "5:3"],
        &["dispersion", "ring", "--vertices", "2"],
        &["dispersion", "flat", "--vertices", "2"],
        &["dispersion", "flat", "--zeta", "nan"],
        &["dispersion", "peak", "--zetas", "1", "--beta", "3:1:2"],
    ];
    for args in bad {
        let (code, _, stderr) = oddrod(args);
        assert_eq!(code, 2, "{args:?}: exit {code}, {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr:?}");
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr:?}");
    }
    assert!(!std::path::Path::new("/tmp/never").exists());
}
