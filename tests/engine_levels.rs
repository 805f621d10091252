//! The shipped levels parse, validate and build; malformed files give the
//! documented errors; unknown names list what exists.

use std::path::PathBuf;

use onde_engine::Scene;
use onde_engine::level::{self, LevelError, MeshKind, available_levels, load_level, resolve_level};

fn temp_level(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("onde-engine-levels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const GOOD: &str = r#"(
    name: "Tiny",
    container: (min: (0.0, 0.0, 0.0), max: (1.0, 1.0, 1.0)),
    fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (0.4, 0.4, 0.4))],
    camera: (position: (0.5, 0.5, 3.0)),
    entities: [
        (name: "floor", mesh: Plane(half_size: (2.0, 2.0)), position: (0.5, 0.0, 0.5)),
    ],
)
"#;

#[test]
fn every_shipped_level_parses_and_builds_a_scene() {
    let levels = available_levels();
    let names: Vec<&str> = levels.iter().map(|(n, _)| n.as_str()).collect();
    for required in ["dam_break", "pool", "canal"] {
        assert!(
            names.contains(&required),
            "{required} missing from {names:?}"
        );
    }
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted, "available_levels is sorted");
    for (name, path) in &levels {
        let level = load_level(path).unwrap_or_else(|e| panic!("{e}"));
        let scene = Scene::from_level(&level);
        assert_eq!(scene.entities.len(), level.entities.len());
        assert!(!level.name.is_empty());
        let n = level.particle_count();
        // a level with emitters may start small: the river starts with 974
        let least = if level.emitters.is_empty() {
            3_000
        } else {
            500
        };
        assert!((least..=12_000).contains(&n), "{name}: {n} particles");
        assert_eq!(level.particles().len(), n);
        for p in level.particles() {
            assert!(
                level.container.contains(p.position),
                "{name}: particle outside the container"
            );
        }
        let params = level.fluid_params();
        assert_eq!(params.container, level.container.aabb());
        params.derive().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            level
                .entities
                .iter()
                .any(|e| matches!(e.mesh, MeshKind::Plane { .. })),
            "{name}: has a floor plane"
        );
        assert!(!scene.colliders().is_empty(), "{name}: has a collider");
        // a dragged collider or a dynamic body (both movable colliders)
        assert!(
            scene.entities.iter().any(|e| e.movable && e.collider),
            "{name}: has a movable collider"
        );
        // the camera starts outside the container and looks at it
        let cam = onde_engine::Camera::from_start(&level.camera);
        let c = level.container;
        assert!(
            !c.contains(cam.position),
            "{name}: camera inside the container"
        );
        let to_centre = ((c.min + c.max) / 2.0 - cam.position).normalize();
        assert!(
            cam.forward().dot(to_centre) > 0.9,
            "{name}: the camera faces the container"
        );
    }
    assert!(
        names.iter().any(
            |n| load_level(&levels[names.iter().position(|x| x == n).unwrap()].1)
                .unwrap()
                .entities
                .iter()
                .any(|e| matches!(e.mesh, MeshKind::Sphere { .. }) && e.movable)
        ),
        "some level has a movable sphere"
    );
}

#[test]
fn resolve_by_name_with_or_without_extension_or_path() {
    let p = resolve_level("dam_break").unwrap();
    assert_eq!(p, level::builtin_path("dam_break"));
    assert_eq!(resolve_level("dam_break.ron").unwrap(), p);
    let good = temp_level("good.ron", GOOD);
    assert_eq!(resolve_level(good.to_str().unwrap()).unwrap(), good);
    let l = load_level(&good).unwrap();
    assert_eq!(l.name, "Tiny");
    assert_eq!(l.entities[0].color, (0.8, 0.8, 0.8), "default colour");
    assert!(!l.entities[0].collider && !l.entities[0].movable);
    assert_eq!(
        l.fluid.particle_spacing,
        onde_sph::FluidParams::default().particle_spacing
    );
    assert_eq!(l.particle_count(), 1000);
}

/// Every file of `levels/` is shipped in the binary, as it is on disk.
#[test]
fn the_embedded_levels_are_the_files_of_levels() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("levels");
    let mut on_disk: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_str().unwrap().to_string();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    on_disk.sort();
    let embedded: Vec<(String, String)> = level::BUILTIN_LEVELS
        .iter()
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect();
    assert_eq!(embedded, on_disk);
}

#[test]
fn unknown_level_lists_the_available_ones() {
    let err = resolve_level("no_such_level").unwrap_err();
    match &err {
        LevelError::Unknown { name, available } => {
            assert_eq!(name, "no_such_level");
            assert!(available.iter().any(|n| n == "dam_break"), "{available:?}");
            assert!(available.iter().any(|n| n == "pool"));
        }
        other => panic!("expected Unknown, got {other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("no_such_level") && text.contains("dam_break") && text.contains("canal"),
        "{text}"
    );
}

#[test]
fn syntax_and_shape_errors_give_line_and_column() {
    // a missing comma after line 2: reported where the next field starts
    let bad = GOOD.replace("name: \"Tiny\",", "name: \"Tiny\"");
    let path = temp_level("missing_comma.ron", &bad);
    match load_level(&path).unwrap_err() {
        LevelError::Parse {
            file,
            line,
            col,
            message,
        } => {
            assert_eq!(file, path);
            assert_eq!((line, col), (3, 5), "{message}");
            assert!(message.to_lowercase().contains("comma"), "{message}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    // an unknown mesh kind on line 7
    let bad = GOOD.replace("Plane(half_size: (2.0, 2.0))", "Cone(radius: 1.0)");
    let path = temp_level("bad_mesh.ron", &bad);
    let err = load_level(&path).unwrap_err();
    let LevelError::Parse {
        line,
        col,
        ref message,
        ..
    } = err
    else {
        panic!("expected Parse, got {err:?}");
    };
    assert_eq!(line, 7);
    assert_eq!(col, bad.lines().nth(6).unwrap().find("Cone").unwrap() + 1);
    assert!(
        message.contains("Cone") && message.contains("Sphere"),
        "{message}"
    );
    let shown = err.to_string();
    assert!(
        shown.starts_with(&format!("{}:7:{col}: ", path.display())),
        "Display reads file:line:col: message, got {shown}"
    );
    // a misspelt field
    let bad = GOOD.replace("camera:", "camra:");
    let path = temp_level("typo.ron", &bad);
    let LevelError::Parse { line, message, .. } = load_level(&path).unwrap_err() else {
        panic!("expected Parse");
    };
    assert_eq!(line, 5);
    assert!(
        message.contains("camra") && message.contains("camera"),
        "{message}"
    );
    // a wrong type: a string where a number goes
    let bad = GOOD.replace("max: (1.0, 1.0, 1.0)", "max: (1.0, \"one\", 1.0)");
    let path = temp_level("type.ron", &bad);
    assert!(matches!(
        load_level(&path).unwrap_err(),
        LevelError::Parse { line: 3, .. }
    ));
}

fn invalid_message(name: &str, text: &str) -> String {
    let path = temp_level(name, text);
    match load_level(&path).unwrap_err() {
        LevelError::Invalid { file, message } => {
            assert_eq!(file, path);
            message
        }
        other => panic!("{name}: expected Invalid, got {other:?}"),
    }
}

#[test]
fn semantic_errors_are_invalid_with_a_message() {
    let m = invalid_message(
        "inverted.ron",
        &GOOD.replace("max: (1.0, 1.0, 1.0)", "max: (1.0, -1.0, 1.0)"),
    );
    assert!(m.contains("container"), "{m}");
    let m = invalid_message(
        "outside.ron",
        &GOOD.replace("max: (0.4, 0.4, 0.4)", "max: (0.4, 1.5, 0.4)"),
    );
    assert!(m.contains("fluid_blocks[0]") && m.contains("inside"), "{m}");
    let m = invalid_message(
        "fluid.ron",
        &GOOD.replace(
            "fluid_blocks:",
            "fluid: (viscosity: -1.0),\n    fluid_blocks:",
        ),
    );
    assert!(m.contains("viscosity"), "{m}");
    let m = invalid_message(
        "sigma.ron",
        &GOOD.replace(
            "fluid_blocks:",
            "fluid: (surface_tension: -0.07),\n    fluid_blocks:",
        ),
    );
    assert!(m.contains("surface_tension"), "{m}");
    let m = invalid_message(
        "size.ron",
        &GOOD.replace("half_size: (2.0, 2.0)", "half_size: (2.0, 0.0)"),
    );
    assert!(m.contains("floor") && m.contains("> 0"), "{m}");
    let m = invalid_message(
        "plane_collider.ron",
        &GOOD.replace(
            "position: (0.5, 0.0, 0.5))",
            "position: (0.5, 0.0, 0.5), collider: true)",
        ),
    );
    assert!(m.contains("plane"), "{m}");
    let m = invalid_message(
        "no_fluid.ron",
        &GOOD.replace("(min: (0.0, 0.0, 0.0), max: (0.4, 0.4, 0.4))", ""),
    );
    assert!(m.contains("fluid_blocks"), "{m}");
    // the Display names the file
    let path = temp_level(
        "inverted2.ron",
        &GOOD.replace("max: (1.0, 1.0, 1.0)", "max: (0.0, 1.0, 1.0)"),
    );
    let shown = load_level(&path).unwrap_err().to_string();
    assert!(
        shown.starts_with(&format!("{}: ", path.display())),
        "{shown}"
    );
    // and a missing file is an Io error, not a panic
    assert!(matches!(
        level::load_level("/nonexistent/level.ron"),
        Err(LevelError::Io { .. })
    ));
}

/// One outward face: (axis, side, plane coordinate, the face's extent
/// along the other two axes).
type Face = (usize, i8, f32, [(f32, f32); 2]);

/// An unrotated box's (or plane's) outward faces.
fn box_faces(e: &level::EntityDesc) -> Vec<Face> {
    let half = match e.mesh {
        MeshKind::Box { half_extents } => half_extents,
        MeshKind::Plane { half_size } => glam::Vec3::new(half_size.0, 0.0, half_size.1),
        MeshKind::Sphere { .. } => return Vec::new(),
    };
    if e.rotation_deg != glam::Vec3::ZERO {
        return Vec::new();
    }
    let (lo, hi) = (e.position - half, e.position + half);
    let mut faces = Vec::new();
    for axis in 0..3 {
        let [a, b] = [(axis + 1) % 3, (axis + 2) % 3];
        let extent = [(lo[a], hi[a]), (lo[b], hi[b])];
        for (side, at) in [(-1, lo[axis]), (1, hi[axis])] {
            let plane_side = matches!(e.mesh, MeshKind::Plane { .. }) && (axis != 1 || side < 0);
            if !plane_side {
                faces.push((axis, side, at, extent));
            }
        }
    }
    faces
}

/// Two differently coloured faces that share a plane and an area: a seam
/// that z-fights, or a strip of the one showing under the other.
fn coplanar_faces(level: &level::Level) -> Option<String> {
    let faces: Vec<_> = level.entities.iter().map(|e| (e, box_faces(e))).collect();
    for (i, (e1, f1)) in faces.iter().enumerate() {
        for (e2, f2) in &faces[i + 1..] {
            if e1.color == e2.color {
                continue;
            }
            // faces that look down sit on the ground, never seen
            let seen = |&&(axis, side, ..): &&Face| !(axis == 1 && side < 0);
            for (axis, side, at, r1) in f1.iter().filter(seen) {
                for (axis2, side2, at2, r2) in f2.iter().filter(seen) {
                    let shared = |k: usize| r1[k].1.min(r2[k].1) - r1[k].0.max(r2[k].0);
                    let coplanar = axis == axis2 && side == side2 && (at - at2).abs() < 1e-5;
                    if coplanar && shared(0) > 1e-5 && shared(1) > 1e-5 {
                        return Some(format!(
                            "{}: {} and {} share a face plane on axis {axis}",
                            level.name, e1.name, e2.name
                        ));
                    }
                }
            }
        }
    }
    None
}

/// The pool's blue fringe under its front wall: the floor's outer faces
/// lay in the rims' planes and reached below them, so a 2 cm band of the
/// floor's blue showed along every wall's foot (z-fighting where the faces
/// met); the other levels had the same seams in darker colours. No level
/// has two differently coloured faces in one plane, and the pool's walls
/// reach the lawn.
#[test]
fn no_level_has_coplanar_faces_of_two_colours_and_the_pools_walls_meet_the_lawn() {
    for (name, path) in available_levels() {
        let level = load_level(&path).unwrap();
        assert_eq!(coplanar_faces(&level), None, "{name}");
    }
    let levels = available_levels();
    let (_, path) = levels.iter().find(|(n, _)| n == "pool").unwrap();
    let level = load_level(path).unwrap();
    let lawn = level.entities.iter().find(|e| e.name == "lawn").unwrap();
    for rim in level.entities.iter().filter(|e| e.name.starts_with("rim")) {
        let MeshKind::Box { half_extents } = rim.mesh else {
            panic!()
        };
        let bottom = rim.position.y - half_extents.y;
        assert!(
            (bottom - lawn.position.y).abs() < 1e-4,
            "{} floats at {bottom} m",
            rim.name
        );
    }
}
