//! Opening a device without a window: the best adapter present, or the
//! software ones on a machine without a GPU. `ONDE_BACKEND` chooses:
//! `vulkan`, `gl`, `metal`, `dx12` or `auto` (the default: the best of all).

use crate::FluidError;

/// An adapter with the device and queue opened on it.
pub struct Gpu {
    /// The adapter chosen.
    pub adapter: wgpu::Adapter,
    /// The device opened on it, with Onde's features and limits.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// "llvmpipe (LLVM 15.0.6, 256 bits) on Vulkan", say.
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} on {:?}", info.name, info.backend)
    }
}

/// The backends `ONDE_BACKEND` asks for; an unknown value, or one this
/// system has not (DirectX 12 off Windows, Metal off Apple), is an error.
pub fn backends_from_env() -> Result<wgpu::Backends, FluidError> {
    let value = std::env::var("ONDE_BACKEND").unwrap_or_default();
    let backends = parse_backends(&value)?;
    if (backends & PLATFORM_BACKENDS).is_empty() {
        return Err(FluidError::InvalidParameter {
            name: "ONDE_BACKEND",
            value: value.trim().to_string(),
            allowed: PLATFORM_ALLOWED,
        });
    }
    Ok(backends)
}

#[cfg(windows)]
const PLATFORM_BACKENDS: wgpu::Backends = wgpu::Backends::DX12
    .union(wgpu::Backends::VULKAN)
    .union(wgpu::Backends::GL);
#[cfg(windows)]
const PLATFORM_ALLOWED: &str = "auto, dx12, vulkan or gl on Windows";
#[cfg(target_vendor = "apple")]
const PLATFORM_BACKENDS: wgpu::Backends = wgpu::Backends::METAL.union(wgpu::Backends::GL);
#[cfg(target_vendor = "apple")]
const PLATFORM_ALLOWED: &str = "auto, metal or gl on this Apple system";
#[cfg(not(any(windows, target_vendor = "apple")))]
const PLATFORM_BACKENDS: wgpu::Backends = wgpu::Backends::VULKAN.union(wgpu::Backends::GL);
#[cfg(not(any(windows, target_vendor = "apple")))]
const PLATFORM_ALLOWED: &str = "auto, vulkan or gl on this system (dx12 is Windows only, metal Apple only; without a GPU, install mesa-vulkan-drivers for the software Vulkan driver)";

/// The backends a value of `ONDE_BACKEND` names, case-insensitive: empty or
/// `auto` (all), `vulkan`/`vk`, `gl`/`opengl`/`gles`, `metal` or `dx12`.
pub fn parse_backends(value: &str) -> Result<wgpu::Backends, FluidError> {
    Ok(match value.trim().to_ascii_lowercase().as_str() {
        "" | "auto" => wgpu::Backends::all(),
        "vulkan" | "vk" => wgpu::Backends::VULKAN,
        "gl" | "opengl" | "gles" => wgpu::Backends::GL,
        "metal" => wgpu::Backends::METAL,
        "dx12" => wgpu::Backends::DX12,
        other => {
            return Err(FluidError::InvalidParameter {
                name: "ONDE_BACKEND",
                value: other.to_string(),
                allowed: "auto, vulkan, gl, metal or dx12",
            });
        }
    })
}

/// wgpu's flags less the indirect-dispatch validation: it adds a compute
/// dispatch before each indirect one, and the only indirect dispatches here
/// are DFSPH's and the sort's, whose counts `dfsph::warm_start`,
/// `dfsph::solver_check`, `dfsph::dispatch_args`, `dfsph::sort_args` and
/// `RadixSort::prepare` write within the dispatch limits.
pub fn instance_flags(flags: wgpu::InstanceFlags) -> wgpu::InstanceFlags {
    flags - wgpu::InstanceFlags::VALIDATION_INDIRECT_CALL
}

/// An instance over `backends`, with [`instance_flags`].
pub fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    desc.flags = instance_flags(desc.flags);
    wgpu::Instance::new(desc)
}

fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 1,
        wgpu::DeviceType::Other => 0,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        _ => 0,
    };
    (kind, backend)
}

/// The best adapter among `backends`: a real GPU before a software one, a
/// native API before OpenGL.
pub fn best_adapter(instance: &wgpu::Instance, backends: wgpu::Backends) -> Option<wgpu::Adapter> {
    // native APIs first: OpenGL is asked only when they give nothing, which
    // also spares the EGL probe (and its log noise) on most machines
    let native = backends - wgpu::Backends::GL;
    [native, backends & wgpu::Backends::GL]
        .into_iter()
        .filter(|b| !b.is_empty())
        .find_map(|b| {
            pollster::block_on(instance.enumerate_adapters(b))
                .into_iter()
                .max_by_key(|a| rank(&a.get_info()))
        })
}

/// Features Onde uses when present: GPU timestamps for the stage timings.
pub fn wanted_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    crate::required_features() | crate::optional_features(adapter)
}

/// Opens a device with the fluid's [`crate::required_limits`] (wgpu's
/// defaults are below what it needs: 15 storage buffers per stage, large
/// buffers).
pub fn open_device(adapter: &wgpu::Adapter) -> Result<(wgpu::Device, wgpu::Queue), FluidError> {
    let desc = wgpu::DeviceDescriptor {
        label: Some("onde"),
        required_features: wanted_features(adapter),
        required_limits: crate::required_limits(adapter),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    };
    pollster::block_on(adapter.request_device(&desc))
        .map_err(|e| FluidError::RequestDevice(e.to_string()))
}

/// A device without a window, from `ONDE_BACKEND` (default: the best).
pub fn headless() -> Result<Gpu, FluidError> {
    let backends = backends_from_env()?;
    let instance = instance(backends);
    let adapter = best_adapter(&instance, backends).ok_or_else(|| FluidError::NoAdapter {
        tried: format!("backends {backends:?}"),
    })?;
    let (device, queue) = open_device(&adapter)?;
    Ok(Gpu {
        adapter,
        device,
        queue,
    })
}
