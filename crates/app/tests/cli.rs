//! The `onde` binary's command line: bad input gives a message and a
//! non-zero exit, and a headless run writes what it was asked to.

mod common;

use common::onde;

#[test]
fn unknown_level_lists_the_available_ones() {
    let (code, _, err) = onde(&["--level", "no_such_level", "--headless", "--frames", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("dam_break") && err.contains("pool") && err.contains("canal"),
        "{err}"
    );
}

#[test]
fn bad_arguments_are_refused_by_name() {
    let (code, _, err) = onde(&["--headless"]);
    assert_eq!(code, 2);
    assert!(err.contains("--frames"), "{err}");
    let (code, _, err) = onde(&["--headless", "--frames", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("--frames"), "{err}");
    let (code, _, err) = onde(&["--export-dir", "/tmp/x"]);
    assert_eq!(code, 2);
    assert!(err.contains("--headless"), "{err}");
    let (code, _, err) = onde(&["--color", "pink"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--color") && err.contains("speed, density, water, pressure"),
        "{err}"
    );
}

/// `--sim` and `ONDE_SIM`: a bad value is refused by name with the values
/// allowed, before any device opens; `--sim cpu` and `--sim gpu` say where
/// the run simulated; the flag wins over the variable.
#[test]
fn sim_picks_the_backend_and_refuses_unknown_ones() {
    let (code, _, err) = onde(&["--sim", "fast", "--headless", "--frames", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--sim") && err.contains("auto, gpu or cpu"),
        "{err}"
    );
    let tmp = std::env::temp_dir();
    let args = common::small_run(&[]);
    let out = common::run_in(&tmp, &args, &[("ONDE_SIM", "fast")]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ONDE_SIM") && err.contains("auto, gpu or cpu"),
        "{err}"
    );
    for (sim, says) in [
        ("cpu", "simulated on the CPU"),
        ("gpu", "simulated on the GPU"),
    ] {
        let with = common::small_run(&["--sim", sim]);
        let out = common::run_in(&tmp, &with, &[("ONDE_SIM", "fast")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{err}");
        assert!(err.contains(says), "--sim {sim}: {err}");
    }
}

#[test]
fn unwritable_export_folder_fails_and_writes_nothing() {
    let stats = std::env::temp_dir().join(format!("onde-cli-{}.jsonl", std::process::id()));
    let (code, _, err) = onde(&[
        "--headless",
        "--level",
        "pool",
        "--particles",
        "1000",
        "--frames",
        "3",
        "--export-dir",
        "/proc/onde-no",
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--export-dir"), "{err}");
    assert!(!stats.exists());
}

#[test]
fn headless_run_writes_stats_and_a_summary() {
    let dir = std::env::temp_dir().join(format!("onde-cli-run-{}", std::process::id()));
    let stats = dir.join("stats.jsonl");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, out, err) = onde(&[
        "--headless",
        "--level",
        "canal",
        "--particles",
        "1000",
        "--frames",
        "4",
        "--export-dir",
        dir.join("ply").to_str().unwrap(),
        "--export-every",
        "2",
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("4 frames") && out.contains("2 PLY files"),
        "{out}"
    );
    let lines = std::fs::read_to_string(&stats).unwrap();
    assert_eq!(lines.lines().count(), 4);
    // DFSPH by default: every line says what the solves did, and the
    // settling water has a pressure
    for line in lines.lines() {
        for key in [
            "\"density_iterations\":",
            "\"divergence_iterations\":",
            "\"substeps\":",
        ] {
            assert!(line.contains(key), "{key} missing: {line}");
        }
    }
    let last = lines.lines().last().unwrap();
    let at = last.find("\"max_pressure\":").unwrap() + "\"max_pressure\":".len();
    let max_pressure: f64 = last[at..].split(',').next().unwrap().parse().unwrap();
    assert!(max_pressure > 0.0, "{last}");
    assert!(dir.join("ply/frame_000004.ply").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Width and height of a PNG, from its IHDR chunk (bytes 16..24, big-endian).
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn screenshot_writes_a_png_of_the_requested_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shot.png");
    let (code, stdout, err) = onde(&[
        "--level",
        "pool",
        "--particles",
        "1000",
        "--frames",
        "2",
        "--width",
        "200",
        "--height",
        "120",
        "--screenshot",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("200x120"), "{stdout}");
    assert_eq!(png_size(&out), (200, 120));
}

#[test]
fn sequence_every_writes_every_kth_frame() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clip.png");
    let (code, stdout, err) = onde(&[
        "--level",
        "canal",
        "--particles",
        "1000",
        "--frames",
        "6",
        "--sequence-every",
        "2",
        "--width",
        "96",
        "--height",
        "64",
        "--screenshot",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wrote 3 frames"), "{stdout}");
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["clip_000002.png", "clip_000004.png", "clip_000006.png"]
    );
    for n in names {
        assert_eq!(png_size(&dir.path().join(n)), (96, 64));
    }
}

#[test]
fn soak_level_picks_the_levels_and_refuses_unknown_ones() {
    let (code, _, err) = onde(&["--headless", "--soak", "--soak-level", "no_such_level"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--soak-level") && err.contains("no_such_level") && err.contains("pool"),
        "{err}"
    );
    let (code, out, err) = onde(&[
        "--headless",
        "--soak",
        "--soak-level",
        "pool",
        "--soak-substeps",
        "8",
        "--particles",
        "1000",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().filter(|l| l.starts_with("soak ")).collect();
    assert_eq!(lines.len(), 1, "{out}");
    // the summary names the level by its own name ("Pool")
    assert!(
        lines[0].to_lowercase().starts_with("soak pool:") && lines[0].contains("NaN 0"),
        "{out}"
    );
}
