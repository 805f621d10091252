//! Every `.wgsl` under a crate's `shaders/` validates with naga, without a device, and
//! the Rust mirrors of the WGSL structs have naga's layout.

use std::path::{Path, PathBuf};

use onde_engine::fluid::spheres::FluidStyle;
use onde_engine::render::shaders as render_shaders;
use onde_engine::render::{CameraUniform, ObjectUniform};
use onde_sph::gpu_types::{GpuCollider, SimParams, SortParams};
use onde_sph::shaders::{self, Kernel};
use onde_water::FluidView;
use onde_water::shaders as water_shaders;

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

type Registry = (&'static [Kernel], &'static [(&'static str, &'static str)]);

/// Each crate's `shaders/` folder and its registry: the compute kernels,
/// the engine's render shaders, the water's.
fn registries() -> [(&'static str, Registry); 3] {
    [
        ("crates/sph", (shaders::ALL, shaders::PRELUDES)),
        (
            "crates/engine",
            (render_shaders::ALL, render_shaders::PRELUDES),
        ),
        (
            "crates/water",
            (water_shaders::ALL, water_shaders::PRELUDES),
        ),
    ]
}

/// Shaders compile with their prelude, shared files stand alone as the
/// prelude they belong to, and every file under a crate's `shaders/` is in
/// its registry: a file nobody loads is an error.
#[test]
fn every_wgsl_file_validates() {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"));
    assert!(
        !workspace.join("shaders").exists(),
        "shaders live in the crates that compile them"
    );
    for (krate, (registry, preludes)) in registries() {
        check_folder(&workspace.join(krate).join("shaders"), registry, preludes);
    }
}

fn check_folder(root: &Path, registry: &[Kernel], preludes: &[(&str, &str)]) {
    let mut files = Vec::new();
    wgsl_files(root, &mut files);
    assert_eq!(
        files.len(),
        registry.len() + preludes.len(),
        "files under {} and registered shaders and preludes differ",
        root.display()
    );
    for path in files {
        let rel = path
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(&path).unwrap();
        if let Some(k) = registry.iter().find(|k| k.file == rel) {
            assert_eq!(k.source, text, "{rel}: embedded source is stale");
            let module = validate(k.label, &k.composed());
            let expected = k.label.replace("::", "/") + ".wgsl";
            assert_eq!(expected, rel, "pipeline label and file name differ");
            let stages: Vec<naga::ShaderStage> =
                module.entry_points.iter().map(|e| e.stage).collect();
            if rel.starts_with("render/") || rel.starts_with("water/") {
                assert!(
                    stages.contains(&naga::ShaderStage::Fragment),
                    "{rel}: no fragment entry point"
                );
            } else {
                assert!(
                    module.entry_points.iter().any(|e| e.name == "main"),
                    "{rel}: no `main` entry point"
                );
            }
        } else {
            let (_, prelude) = preludes
                .iter()
                .find(|(f, _)| *f == rel)
                .unwrap_or_else(|| panic!("{rel} is in no registry"));
            assert!(prelude.ends_with(&text), "{rel}: embedded prelude is stale");
            validate(&rel, prelude);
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
    assert_eq!(offset(&f, "shift"), std::mem::offset_of!(SortParams, shift));
}

/// The sort's length as `sort::dims_words` writes it (and `dfsph::sort_args`
/// on the GPU): n, its tiles, then the indirect dispatch at byte 16.
#[test]
fn sort_dims_layout_matches_wgsl() {
    let (size, f) = struct_layout(shaders::SORT_COMMON, "SortDims");
    assert_eq!(size as u64, onde_sph::sort::DIMS_BYTES);
    let words = onde_sph::sort::dims_words(3000);
    let word = |field| words[offset(&f, field) / 4];
    assert_eq!((word("n"), word("num_tiles")), (3000, 3));
    assert_eq!(offset(&f, "groups"), 16);
    assert_eq!(words[4..7], [3, 1, 1], "the dispatch of 3 tiles");
}

/// Offsets of every field of a `#[repr(C)]` mirror against naga's layout of
/// the WGSL struct of the same shape.
macro_rules! same_layout {
    ($source:expr, $wgsl:literal, $rust:ty, [$($field:ident),*]) => {{
        let (size, f) = struct_layout($source, $wgsl);
        assert_eq!(size as usize, size_of::<$rust>(), "{} size", $wgsl);
        $(
            assert_eq!(
                offset(&f, stringify!($field)),
                std::mem::offset_of!($rust, $field),
                "{}.{}", $wgsl, stringify!($field)
            );
        )*
        assert_eq!(f.len(), [$(stringify!($field)),*].len(), "{} field count", $wgsl);
    }};
}

#[test]
fn camera_uniform_layout_matches_wgsl() {
    same_layout!(
        render_shaders::COMMON,
        "Camera",
        CameraUniform,
        [
            view,
            proj,
            view_proj,
            inv_view_proj,
            position,
            viewport,
            sun_dir,
            sun_color
        ]
    );
}

#[test]
fn object_uniform_layout_matches_wgsl() {
    same_layout!(
        render_shaders::OBJECT_COMMON,
        "Object",
        ObjectUniform,
        [model, normal, color, params]
    );
}

#[test]
fn fluid_view_layout_matches_wgsl() {
    same_layout!(
        water_shaders::COMMON,
        "FluidView",
        FluidView,
        [
            view,
            proj,
            inv_proj,
            viewport,
            target_size,
            absorption,
            radius,
            mode,
            rest_density,
            filter_radius,
            filter_range,
            particle_volume,
            debug,
            _pad,
            sun_dir,
            sun_color
        ]
    );
}

/// The surface's shaders read the main pass's depth: composed for a
/// multisampled main pass, and for OpenGL (no depth loads), they validate
/// too, and say what they were composed for.
#[test]
fn surface_shaders_validate_for_a_multisampled_main_pass() {
    use onde_water::composed_for;
    for shader in [
        water_shaders::SPLAT,
        water_shaders::FILTER,
        water_shaders::NORMALS,
        water_shaders::COMPOSITE,
        water_shaders::FOAM,
    ] {
        for loads in [true, false] {
            let source = composed_for(&shader, 4, loads);
            assert!(
                source.contains("alias SceneDepth = texture_depth_multisampled_2d;"),
                "{}: the depth type was not swapped",
                shader.label
            );
            assert_eq!(
                source.contains("return textureLoad(t, p, 0);"),
                loads,
                "{}: the depth load was not swapped",
                shader.label
            );
            validate(shader.label, &source);
        }
    }
}

#[test]
fn fluid_style_layout_matches_wgsl() {
    same_layout!(
        &render_shaders::PARTICLES.composed(),
        "FluidStyle",
        FluidStyle,
        [radius, mode, speed_scale, rest_density]
    );
}
