//! The bad-input trials of the hardening issue, each written as the trial
//! that found the defect: files written safely, sizes checked, levels found
//! from anywhere and checked, and clear errors.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{onde, run_in, small_run};

fn leftovers(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".part"))
        .collect()
}

fn pool_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../levels/pool.ron"))
        .unwrap()
}

#[test]
fn stats_through_a_symlink_replace_its_target_and_keep_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("real.jsonl");
    let link = dir.path().join("link.jsonl");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (code, _, err) = onde(&small_run(&["--stats", link.to_str().unwrap()]));
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap().lines().count(), 2);
    assert!(leftovers(dir.path()).is_empty());
}

#[test]
fn stats_to_a_full_device_fail_and_leave_the_device() {
    let (code, _, err) = onde(&small_run(&["--stats", "/dev/full"]));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--stats") && err.contains("No space left"),
        "{err}"
    );
    use std::os::unix::fs::FileTypeExt;
    let kind = std::fs::metadata("/dev/full").unwrap().file_type();
    assert!(kind.is_char_device(), "/dev/full was replaced");
}

#[test]
fn stats_to_a_folder_fail_before_the_run_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("out");
    std::fs::create_dir(&folder).unwrap();
    let (code, out, err) = onde(&small_run(&["--stats", folder.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is a folder"), "{err}");
    assert!(!out.contains("frames"), "the run started: {out}");
    assert!(leftovers(dir.path()).is_empty() && leftovers(&folder).is_empty());
}

#[test]
fn stats_go_to_standard_output() {
    for name in ["-", "/proc/self/fd/1"] {
        let (code, out, err) = onde(&small_run(&["--stats", name]));
        assert_eq!(code, 0, "{name}: {err}");
        let lines = out.lines().filter(|l| l.starts_with("{\"frame\":")).count();
        assert_eq!(lines, 2, "{name}: {out}");
    }
}

#[test]
fn sigterm_during_a_run_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let stats = dir.path().join("stats.jsonl");
    let ply = dir.path().join("ply");
    let mut child = Command::new(env!("CARGO_BIN_EXE_onde"))
        .args([
            "--headless",
            "--level",
            "pool",
            "--particles",
            "1000",
            "--frames",
            "100000",
            "--export-dir",
            ply.to_str().unwrap(),
            "--stats",
            stats.to_str().unwrap(),
        ])
        .env("XDG_RUNTIME_DIR", "/tmp")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait for the run to be under way: a PLY frame written, stats pending
    let started = std::time::Instant::now();
    while !ply.join("frame_000002.ply").exists() {
        assert!(
            started.elapsed().as_secs() < 120,
            "the run never wrote a frame"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(!leftovers(dir.path()).is_empty(), "no pending stats file");
    // the shell's own kill: no procps needed
    let killed = Command::new("sh")
        .args(["-c", &format!("kill -TERM {}", child.id())])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert!(
        leftovers(dir.path()).is_empty(),
        "{:?}",
        leftovers(dir.path())
    );
    assert!(leftovers(&ply).is_empty(), "{:?}", leftovers(&ply));
    assert!(!stats.exists(), "a partial stats file");
    // frames already written are whole
    let first = std::fs::read(ply.join("frame_000001.ply")).unwrap();
    let (ps, _) = onde_sph::export::read_ply(std::io::Cursor::new(first)).unwrap();
    assert!(ps.len() > 500);
}

#[test]
fn a_screenshot_not_named_png_is_refused_before_rendering_and_keeps_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["jpg", "bmp"] {
        let file = dir.path().join(format!("x.{ext}"));
        std::fs::write(&file, b"keep me").unwrap();
        let (code, _, err) = onde(&["--screenshot", file.to_str().unwrap()]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains("PNG") && !err.contains("offscreen on"),
            "{err}"
        );
        assert_eq!(std::fs::read(&file).unwrap(), b"keep me");
    }
}

#[test]
fn sizes_past_any_adapter_are_refused_by_name() {
    for (flag, value) in [
        ("--width", "20000"),
        ("--width", "100000"),
        ("--height", "0"),
    ] {
        let (code, _, err) = onde(&["--screenshot", "/tmp/onde-never.png", flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(flag), "{err}");
        // and in a window, before one opens
        let (code, _, err) = onde(&[flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
    }
}

#[test]
fn level_names_with_control_characters_are_refused_and_escaped() {
    let dir = tempfile::tempdir().unwrap();
    for (i, bad) in ["Po\\u{0}ol", "Po\\u{1b}[31mol", "Po\\u{202e}ol"]
        .iter()
        .enumerate()
    {
        let file = dir.path().join(format!("bad{i}.ron"));
        let text = pool_text().replace("name: \"Pool\"", &format!("name: \"{bad}\""));
        std::fs::write(&file, text).unwrap();
        let (code, _, err) = onde(&[
            "--level",
            file.to_str().unwrap(),
            "--headless",
            "--frames",
            "1",
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains("name:") && err.contains("control character"),
            "{err}"
        );
        assert!(
            !err.chars()
                .any(|c| c == '\u{1b}' || c == '\0' || c == '\u{202e}'),
            "{err:?}"
        );
    }
    // an unknown level name is printed escaped too
    let (code, _, err) = onde(&["--level", "x\u{1b}[2J", "--headless", "--frames", "1"]);
    assert_eq!(code, 2);
    assert!(
        !err.contains('\u{1b}') && err.contains("\\u{1b}"),
        "{err:?}"
    );
}

#[test]
fn shipped_levels_are_found_from_any_folder_and_by_a_moved_binary() {
    let dir = tempfile::tempdir().unwrap();
    // a folder with a levels/ of its own
    std::fs::create_dir(dir.path().join("levels")).unwrap();
    std::fs::write(dir.path().join("levels/mine.ron"), "not a level").unwrap();
    let out = run_in(dir.path(), &small_run(&[]), &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // a copy of the binary elsewhere
    let moved = dir.path().join("onde");
    std::fs::copy(env!("CARGO_BIN_EXE_onde"), &moved).unwrap();
    // a child forked by a parallel test may briefly hold the copy's write
    // descriptor ("text file busy"): try again
    let out = (0..50)
        .find_map(|_| {
            match Command::new(&moved)
                .args(["--list-levels"])
                .current_dir(dir.path())
                .output()
            {
                Err(e) if e.raw_os_error() == Some(26) => {
                    std::thread::sleep(std::time::Duration::from_millis(100));
                    None
                }
                other => Some(other.unwrap()),
            }
        })
        .expect("the copied binary stayed busy");
    let list = String::from_utf8_lossy(&out.stdout);
    for name in ["canal", "dam_break", "pool"] {
        assert!(list.contains(name), "{list}");
    }
}

#[test]
fn a_levels_folder_adds_and_overrides_levels_and_the_list_says_where_from() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(
        mine.join("harbour.ron"),
        pool_text().replace("\"Pool\"", "\"Harbour\""),
    )
    .unwrap();
    std::fs::write(
        mine.join("pool.ron"),
        pool_text().replace("\"Pool\"", "\"My pool\""),
    )
    .unwrap();
    let list = |args: &[&str], env: &[(&str, &str)]| {
        let out = run_in(dir.path(), args, env);
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let by_flag = list(
        &["--levels-dir", mine.to_str().unwrap(), "--list-levels"],
        &[],
    );
    let by_env = list(
        &["--list-levels"],
        &[("ONDE_LEVELS", mine.to_str().unwrap())],
    );
    for l in [&by_flag, &by_env] {
        assert!(
            l.contains("harbour") && l.contains("mine/harbour.ron"),
            "{l}"
        );
        assert!(l.contains("replaces the shipped one"), "{l}");
        assert!(
            l.lines()
                .any(|x| x.starts_with("canal") && x.contains("shipped")),
            "{l}"
        );
    }
    let out = run_in(
        dir.path(),
        &[
            "--levels-dir",
            mine.to_str().unwrap(),
            "--level",
            "harbour",
            "--headless",
            "--frames",
            "1",
            "--particles",
            "1000",
        ],
        &[],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("Harbour"));
}

#[test]
fn absurd_camera_and_entity_values_are_refused_by_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("yaw_deg: -4.0", "yaw_deg: NaN", "camera.yaw_deg"),
        ("yaw_deg: -4.0", "yaw_deg: inf", "camera.yaw_deg"),
        (
            "camera: (position: (0.2, 1.75, 2.45)",
            "camera: (position: (1e30, 1.75, 2.45)",
            "camera.position",
        ),
        (
            "position: (0.0, -0.04, 0.0)",
            "position: (0.0, -0.04, 1e30)",
            "position",
        ),
        (
            "position: (0.0, -0.04, 0.0)",
            "position: (0.0, -0.04, 0.0), rotation_deg: (1e30, 0.0, 0.0)",
            "rotation_deg",
        ),
    ];
    for (i, (from, to, field)) in cases.iter().enumerate() {
        let text = pool_text();
        assert!(text.contains(from), "{from}");
        let file = dir.path().join(format!("c{i}.ron"));
        std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
        let (code, _, err) = onde(&[
            "--level",
            file.to_str().unwrap(),
            "--headless",
            "--frames",
            "1",
        ]);
        assert_eq!(code, 1, "{to}: {err}");
        assert!(
            err.contains(file.to_str().unwrap()) && err.contains(field),
            "{to}: {err}"
        );
    }
}

#[test]
fn folders_fifos_and_link_loops_as_levels_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.ron");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let (a, b) = (dir.path().join("a.ron"), dir.path().join("b.ron"));
    std::os::unix::fs::symlink(&b, &a).unwrap();
    std::os::unix::fs::symlink(&a, &b).unwrap();
    for (path, says) in [
        (dir.path().to_path_buf(), "is a folder"),
        (fifo, "not a regular file"),
        (a, "symbolic links"),
    ] {
        let (code, _, err) = onde(&[
            "--level",
            path.to_str().unwrap(),
            "--headless",
            "--frames",
            "1",
        ]);
        assert_ne!(code, 0);
        assert!(
            err.contains(says) && !err.contains("unknown level"),
            "{err}"
        );
    }
}

#[test]
fn a_level_with_a_byte_order_mark_loads() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bom.ron");
    std::fs::write(&file, format!("\u{feff}{}", pool_text())).unwrap();
    let (code, _, err) = onde(&[
        "--level",
        file.to_str().unwrap(),
        "--headless",
        "--frames",
        "1",
        "--particles",
        "1000",
    ]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn particle_counts_outside_the_documented_range_name_the_flag() {
    for n in ["3000000", "1"] {
        let (code, _, err) = onde(&["--particles", n, "--headless", "--frames", "1"]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("--particles") && err.contains("2000000"),
            "{err}"
        );
    }
}

#[test]
fn a_headless_frame_simulates_a_sixtieth_of_a_second_even_when_sub_steps_are_capped() {
    // the dam break at its own spacing needs more sub-steps at first than
    // one step takes (max_substeps)
    let (code, out, err) = onde(&["--headless", "--level", "dam_break", "--frames", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("2 frames") && out.contains("0.033 s simulated"),
        "{out}"
    );
}

#[test]
fn a_backend_this_system_lacks_is_named_with_the_ones_it_has() {
    let out = run_in(
        &std::env::temp_dir(),
        &small_run(&[]),
        &[("ONDE_BACKEND", "dx12")],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ONDE_BACKEND") && err.contains("vulkan or gl"),
        "{err}"
    );
}
