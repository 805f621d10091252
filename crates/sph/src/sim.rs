//! Where a fluid's sub-steps run: the GPU's compute passes, or the CPU
//! backend ([`crate::cpu::CpuFluid`]) with rendering left on wgpu.

use std::fmt;
use std::str::FromStr;

use crate::FluidError;

/// Where a [`crate::Fluid`]'s sub-steps run.
///
/// A software rasterizer (lavapipe, llvmpipe, SwiftShader, WARP) runs
/// compute shaders on the CPU through a shader compiler; Onde's own CPU
/// backend runs the same passes 2 to 3 times faster there. `Auto` picks it
/// on such an adapter and the GPU everywhere else.
///
/// ```
/// use onde_sph::Sim;
/// let sim: Sim = "auto".parse().unwrap();
/// assert_eq!(sim, Sim::Auto);
/// assert!("fast".parse::<Sim>().is_err());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Sim {
    /// The CPU where the adapter is a software rasterizer, else the GPU.
    #[default]
    Auto,
    /// The GPU's compute passes.
    Gpu,
    /// The CPU backend (rayon), uploading what the renderers read once a
    /// frame.
    Cpu,
}

impl Sim {
    /// The backend this choice gives on `adapter`: [`Sim::Gpu`] or
    /// [`Sim::Cpu`], never [`Sim::Auto`].
    pub fn resolve(self, adapter: &wgpu::AdapterInfo) -> Sim {
        match self {
            Sim::Auto if is_software(adapter) => Sim::Cpu,
            Sim::Auto => Sim::Gpu,
            other => other,
        }
    }

    /// `"auto"`, `"gpu"` or `"cpu"`.
    pub fn name(self) -> &'static str {
        match self {
            Sim::Auto => "auto",
            Sim::Gpu => "gpu",
            Sim::Cpu => "cpu",
        }
    }

    /// The choice `ONDE_SIM` makes (`auto` when unset), or the error
    /// naming it.
    pub fn from_env() -> Result<Sim, FluidError> {
        match std::env::var("ONDE_SIM") {
            Ok(v) => v.parse().map_err(|_| FluidError::InvalidParameter {
                name: "ONDE_SIM",
                value: v,
                allowed: "auto, gpu or cpu",
            }),
            Err(_) => Ok(Sim::Auto),
        }
    }
}

/// Whether `adapter` rasterizes in software: wgpu's `DeviceType::Cpu`, or
/// one of the known software drivers by name (some report another type).
pub fn is_software(adapter: &wgpu::AdapterInfo) -> bool {
    let name = adapter.name.to_lowercase();
    let driver = adapter.driver.to_lowercase();
    adapter.device_type == wgpu::DeviceType::Cpu
        || [
            "llvmpipe",
            "lavapipe",
            "swiftshader",
            "microsoft basic render",
        ]
        .iter()
        .any(|s| name.contains(s) || driver.contains(s))
}

impl fmt::Display for Sim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Sim {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Sim::Auto),
            "gpu" => Ok(Sim::Gpu),
            "cpu" => Ok(Sim::Cpu),
            other => Err(format!(
                "`{other}` is not a simulation backend: auto, gpu or cpu"
            )),
        }
    }
}
