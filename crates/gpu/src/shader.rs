//! WGSL files, one kernel or render shader per file, each composed after
//! the shared prelude it needs. File name = pipeline label: `sph::density`
//! lives in `shaders/sph/density.wgsl` of the crate that compiles it.

/// The text of a file under the calling crate's own `shaders/` folder
/// (nothing is read from outside the crate, so it packages on its own).
#[macro_export]
macro_rules! wgsl {
    ($path:literal) => {
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $path))
    };
}

/// A [`Kernel`]: the file `$file` under the calling crate's `shaders/`,
/// labelled `$label`, compiled after `$prelude`.
#[macro_export]
macro_rules! shader_file {
    ($label:literal, $file:literal, $prelude:expr) => {
        $crate::shader::Kernel {
            label: $label,
            file: $file,
            prelude: $prelude,
            source: $crate::wgsl!($file),
        }
    };
}

/// A shader file: its pipeline label, its file under `shaders/`, the shared
/// prelude it is compiled with, and its own source. Compute kernels and
/// render shaders alike.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// The pipeline's label, `sph::density`, say.
    pub label: &'static str,
    /// The file under the crate's `shaders/`, `sph/density.wgsl`, say.
    pub file: &'static str,
    /// What the file is compiled after (its shared structs and bindings).
    pub prelude: &'static str,
    /// The file's own text.
    pub source: &'static str,
}

impl Kernel {
    /// The prelude, then the file.
    pub fn composed(&self) -> String {
        format!("{}\n{}", self.prelude, self.source)
    }

    /// The composed source as a shader module labelled like its pipeline.
    pub fn module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        module(device, self.label, self.composed())
    }
}

/// A shader module of `source`, labelled `label`.
pub fn module(device: &wgpu::Device, label: &str, source: String) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// The file `$path` under the calling crate's `shaders/`, after the
/// full-screen triangle every screen pass draws (`fullscreen_ndc`,
/// `vs_fullscreen`): a render prelude, as one string literal.
#[macro_export]
macro_rules! with_fullscreen {
    ($path:literal) => {
        concat!(
            "// the full-screen triangle (onde_gpu::with_fullscreen!): vertices 0, 1, 2 at\n",
            "// (-1, -1), (3, -1), (-1, 3) in normalised device coordinates\n",
            "fn fullscreen_ndc(vi: u32) -> vec2<f32> {\n",
            "    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));\n",
            "    return xy * 2.0 - 1.0;\n",
            "}\n",
            "@vertex\n",
            "fn vs_fullscreen(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {\n",
            "    return vec4<f32>(fullscreen_ndc(vi), 0.0, 1.0);\n",
            "}\n",
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $path))
        )
    };
}
