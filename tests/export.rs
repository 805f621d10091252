//! PLY export reads back to what was written; stage timings come from the
//! adapter's timestamp queries exactly when it has them.

mod common;

use common::gpu;
use onde_sph::Fluid;
use onde_sph::FluidParams;
use onde_sph::export::{Summary, read_ply, write_ply, write_ply_file};
use onde_sph::setup::dam_break;

#[test]
fn exported_ply_reads_back_to_the_particles() {
    let g = gpu();
    let (params, particles) = dam_break(2000);
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let mut enc = g.device.create_command_encoder(&Default::default());
    fluid.step(&mut enc, 1.0 / 60.0);
    g.queue.submit([enc.finish()]);
    let ps = fluid.read_particles().unwrap();
    let dir = std::env::temp_dir().join(format!("onde-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("frame_000001.ply");
    write_ply_file(&path, &ps, fluid.time()).unwrap();
    assert!(
        !dir.join("frame_000001.ply.part").exists(),
        "temporary file left behind"
    );
    let bytes = std::fs::read(&path).unwrap();
    let header_end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    assert_eq!(
        bytes.len() - header_end,
        ps.len() * 8 * 4,
        "8 floats per vertex"
    );
    let (back, time) = read_ply(std::io::BufReader::new(&bytes[..])).unwrap();
    assert!((time - fluid.time()).abs() < 1e-9);
    assert_eq!(back.len(), ps.len());
    for (a, b) in back.iter().zip(&ps) {
        assert_eq!(
            (a.position, a.velocity, a.density),
            (b.position, b.velocity, b.density)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ply_to_an_unwritable_place_fails_cleanly() {
    let path = std::path::Path::new("/proc/onde-no-such-dir/frame.ply");
    assert!(write_ply_file(path, &[], 0.0).is_err());
    let mut sink = Vec::new();
    write_ply(&mut sink, &[], 0.5).unwrap();
    assert!(String::from_utf8_lossy(&sink).contains("element vertex 0"));
}

#[test]
fn summary_agrees_with_the_particles() {
    let (params, particles) = dam_break(500);
    let d = params.derive().unwrap();
    let mut ps: Vec<onde_sph::ParticleState> = particles
        .iter()
        .map(|p| onde_sph::ParticleState {
            position: p.position,
            velocity: p.velocity,
            density: 1000.0,
            pressure: 0.0,
        })
        .collect();
    ps[0].density = 1100.0;
    ps[1].velocity = glam::Vec3::new(3.0, 4.0, 0.0);
    let s = Summary::of(&ps, d.mass, 1000.0);
    assert_eq!(s.count, ps.len());
    assert!((s.max_density_error - 0.1).abs() < 1e-6);
    assert!((s.mean_density_error - 0.1 / ps.len() as f64).abs() < 1e-9);
    assert!((s.max_speed - 5.0).abs() < 1e-6);
    assert!((s.kinetic_energy - 0.5 * d.mass as f64 * 25.0).abs() < 1e-9);
}

/// With and without surface tension: the timings exist exactly where the
/// adapter has timestamp queries, every pass that ran took time, and the
/// surface tension pass is not run at σ = 0 (its stage an empty pass).
#[test]
fn stage_timings_exist_exactly_with_timestamp_queries() {
    let g = gpu();
    let (params, particles) = dam_break(4000);
    for sigma in [0.0728, 0.0] {
        let params = FluidParams {
            surface_tension: sigma,
            ..params
        };
        let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
        for _ in 0..4 {
            let mut enc = g.device.create_command_encoder(&Default::default());
            fluid.step(&mut enc, 1.0 / 60.0);
            g.queue.submit([enc.finish()]);
            fluid.fetch_timings();
            g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        }
        let has = g
            .device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY);
        let timings = fluid.stage_timings();
        assert_eq!(
            timings.is_some(),
            has,
            "timings {timings:?}, timestamp queries {has}"
        );
        let Some(ms) = timings else { continue };
        assert_eq!(ms.len(), fluid.stages().len());
        assert_eq!(fluid.stages(), &onde_sph::DFSPH_STAGES[..]);
        // every pass that ran took time (timestamps are in ns); σ 0 leaves
        // surface tension's an empty pass, whose timestamps still straddle
        // a barrier (0.054 ms seen on lavapipe): well under a neighbour
        // loop's time (the viscosity's; surface tension runs two)
        let at = |name| fluid.stages().iter().position(|s| *s == name).unwrap();
        let viscosity = ms[at("viscosity")];
        for (stage, t) in fluid.stages().iter().zip(&ms) {
            assert!(t.is_finite(), "{stage}: {t}");
            if *stage == "surface_tension" && sigma == 0.0 {
                assert!(
                    *t < 0.25 * viscosity,
                    "σ 0, the surface tension stage took {t} ms, viscosity {viscosity} ms"
                );
            } else {
                assert!(*t > 0.0, "σ {sigma}: {stage} took no time: {ms:?}");
            }
        }
    }
}

/// The file's bytes against the format, decoded by hand rather than by
/// `read_ply`: the header line by line, then 8 little-endian floats a
/// particle.
#[test]
fn ply_bytes_match_the_format_by_hand() {
    use glam::Vec3;
    let ps = [
        onde_sph::ParticleState {
            position: Vec3::new(1.0, -2.5, 0.125),
            velocity: Vec3::new(0.5, 0.0, -3.0),
            density: 1000.5,
            pressure: 9810.0,
        },
        onde_sph::ParticleState {
            position: Vec3::new(0.0, 1e-3, 7.0),
            velocity: Vec3::ZERO,
            density: 999.0,
            pressure: 0.0,
        },
    ];
    let mut bytes = Vec::new();
    write_ply(&mut bytes, &ps, 1.5).unwrap();
    let header = "ply\nformat binary_little_endian 1.0\ncomment onde time 1.500000000\nelement vertex 2\n\
        property float x\nproperty float y\nproperty float z\nproperty float vx\nproperty float vy\n\
        property float vz\nproperty float density\nproperty float pressure\nend_header\n";
    assert_eq!(&bytes[..header.len()], header.as_bytes());
    let body = &bytes[header.len()..];
    assert_eq!(body.len(), 2 * 8 * 4);
    let f = |i: usize| f32::from_le_bytes(body[4 * i..4 * i + 4].try_into().unwrap());
    let expected = [
        1.0, -2.5, 0.125, 0.5, 0.0, -3.0, 1000.5, 9810.0, 0.0, 1e-3, 7.0, 0.0, 0.0, 0.0, 999.0, 0.0,
    ];
    for (i, e) in expected.iter().enumerate() {
        assert_eq!(f(i), *e, "float {i}");
    }
}

/// Broken files give an error, never a panic or a wrong read.
#[test]
fn read_ply_refuses_broken_files() {
    let ps = [onde_sph::ParticleState {
        position: glam::Vec3::ONE,
        velocity: glam::Vec3::ZERO,
        density: 1000.0,
        pressure: 0.0,
    }];
    let mut good = Vec::new();
    write_ply(&mut good, &ps, 0.0).unwrap();
    let text = String::from_utf8_lossy(&good).to_string();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("truncated body", good[..good.len() - 3].to_vec()),
        (
            "no end_header",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 1\n".to_vec(),
        ),
        ("not a PLY", b"solid cube\nendsolid\n".to_vec()),
        (
            "ascii format",
            text.replace("binary_little_endian", "ascii").into_bytes(),
        ),
        (
            "huge count",
            text.replace("element vertex 1", "element vertex 4000000000")
                .into_bytes(),
        ),
    ];
    for (what, bytes) in cases {
        let r = read_ply(std::io::Cursor::new(bytes));
        assert!(r.is_err(), "{what}: read as {:?}", r.map(|(p, _)| p.len()));
    }
}
