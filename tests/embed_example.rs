//! The embedding example (`examples/embed/`: its own device, ground, box
//! and fluid, the water from `onde_water`) writes a screenshot in which the
//! water shows over its ground. Its scene has no blue of its own (sand
//! ground, terracotta box, grey sky), so blue-green pixels are water.

use std::path::PathBuf;
use std::process::Command;

fn example() -> PathBuf {
    // target/<profile>/deps/embed_example-… → target/<profile>/examples/embed
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().unwrap().parent().unwrap();
    profile
        .join("examples")
        .join(format!("embed{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn the_embedding_example_draws_water_over_its_own_ground() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("embed.png");
    let backend = std::env::var("ONDE_BACKEND").unwrap_or_default();
    let mut cmd = Command::new(example());
    cmd.args(["--frames", "30", "--screenshot"]).arg(&png);
    if !backend.is_empty() && backend != "auto" {
        cmd.env("WGPU_BACKEND", backend);
    }
    let out = cmd.output().expect("examples are built by cargo test");
    let log =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the example failed:\n{log}");
    assert!(log.contains("particles"), "{log}");
    let image = image::open(&png).unwrap().to_rgb8();
    let (w, h) = image.dimensions();
    let (mut water, mut ground, mut water_low) = (0u32, 0u32, 0u32);
    for (_, y, p) in image.enumerate_pixels() {
        let [r, g, b] = p.0.map(i32::from);
        if g - r > 20 && b - r > 20 {
            water += 1;
            water_low += u32::from(y > h / 3);
        }
        if r - b > 25 && (r - g).abs() < 40 {
            ground += 1;
        }
    }
    let total = w * h;
    // measured at 30 frames: 2.1 % water and 63 % ground on lavapipe, 2.3 and 63 % on llvmpipe (GL)
    assert!(water > total / 100, "{water} water pixels of {total}");
    assert!(ground > total / 3, "{ground} ground pixels of {total}");
    // the water lies on the ground, below the horizon
    assert!(
        water_low * 10 > water * 9,
        "{water_low} of {water} below the top third"
    );
}
