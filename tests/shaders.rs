//! Every `.wgsl` under `shaders/` validates with naga, without a device, and
//! the Rust mirrors of the WGSL structs have naga's layout.

use std::path::{Path, PathBuf};

use onde_sph::gpu_types::{GpuCollider, SimParams, SortParams};
use onde_sph::shaders;

fn validate(label: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(source)));
    module
}

fn wgsl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            wgsl_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "wgsl") {
            out.push(path);
        }
    }
}

/// Kernels compile with their prelude; shared files and render shaders
/// stand alone. A file nobody knows about still has to validate.
#[test]
fn every_wgsl_file_validates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files = Vec::new();
    wgsl_files(&root, &mut files);
    assert!(
        files.len() >= shaders::ALL.len() + 2,
        "found only {} shaders",
        files.len()
    );
    for path in files {
        let rel = path
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(&path).unwrap();
        match shaders::ALL.iter().find(|k| k.file == rel) {
            Some(k) => {
                assert_eq!(k.source, text, "{rel}: embedded source is stale");
                let module = validate(k.label, &k.composed());
                assert!(
                    module.entry_points.iter().any(|e| e.name == "main"),
                    "{rel}: no `main` entry point"
                );
                let expected = k.label.replace("::", "/") + ".wgsl";
                assert_eq!(expected, rel, "pipeline label and file name differ");
            }
            None => match shaders::PRELUDES.iter().find(|(f, _)| *f == rel) {
                // a shared file stands alone as the prelude it belongs to
                Some((_, prelude)) => {
                    assert!(prelude.ends_with(&text), "{rel}: embedded prelude is stale");
                    validate(&rel, prelude);
                }
                None => {
                    validate(&rel, &text);
                }
            },
        }
    }
}

fn struct_layout(source: &str, name: &str) -> (u32, Vec<(String, u32)>) {
    let module = validate(name, source);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("struct {name} not found"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    assert_eq!(layouter[handle].size, *span);
    let fields = members
        .iter()
        .map(|m| (m.name.clone().unwrap(), m.offset))
        .collect();
    (*span, fields)
}

fn offset(fields: &[(String, u32)], name: &str) -> usize {
    fields
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no field {name}"))
        .1 as usize
}

#[test]
fn sim_params_layout_matches_wgsl() {
    let (size, f) = struct_layout(shaders::SPH_COMMON, "SimParams");
    assert_eq!(size as usize, size_of::<SimParams>());
    macro_rules! same {
        ($($field:ident),*) => {$(
            assert_eq!(offset(&f, stringify!($field)), std::mem::offset_of!(SimParams, $field), stringify!($field));
        )*};
    }
    same!(
        box_min,
        cell_size,
        box_max,
        h,
        gravity,
        dt,
        grid_dims,
        num_particles,
        mass,
        rest_density,
        stiffness,
        viscosity,
        restitution,
        friction,
        max_speed,
        num_colliders,
        pointer_origin,
        pointer_radius,
        pointer_dir,
        pointer_strength,
        substep_alpha,
        spacing,
        min_iterations,
        max_neighbours,
        density_tolerance,
        divergence_tolerance,
        warm_density,
        warm_divergence,
        max_iterations,
        max_iterations_density,
        wall_union
    );
}

#[test]
fn collider_layout_matches_wgsl() {
    let (size, f) = struct_layout(shaders::SPH_COMMON, "Collider");
    assert_eq!(size as usize, size_of::<GpuCollider>());
    macro_rules! same {
        ($($field:ident),*) => {$(
            assert_eq!(offset(&f, stringify!($field)), std::mem::offset_of!(GpuCollider, $field), stringify!($field));
        )*};
    }
    same!(center, kind, half_extents, rotation, prev_center, velocity);
}

#[test]
fn sort_params_layout_matches_wgsl() {
    let (size, f) = struct_layout(shaders::SORT_COMMON, "SortParams");
    assert_eq!(size as usize, size_of::<SortParams>());
    assert_eq!(offset(&f, "n"), std::mem::offset_of!(SortParams, n));
    assert_eq!(offset(&f, "shift"), std::mem::offset_of!(SortParams, shift));
    assert_eq!(
        offset(&f, "num_tiles"),
        std::mem::offset_of!(SortParams, num_tiles)
    );
}
