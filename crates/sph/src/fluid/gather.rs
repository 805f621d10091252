//! DFSPH's gather textures: what the neighbour loops read of other slots
//! (the lists, positions, velocities, this iteration's κ, the warm-start κ
//! and the density), mirrored from the buffers into 2-D textures, and the
//! bind groups (group 1 of every DFSPH kernel) that expose them.
//!
//! Why: Mesa's llvmpipe compiles each storage-buffer load into a loop over
//! the SIMD lanes with a branch per lane, while a texel fetch is gathered in
//! SIMD. A loop over 33 neighbours' positions of 8 232 particles read 5.5 ms
//! from a buffer and 1.2 ms from textures (`examples/gather_probe.rs`). The
//! buffers stay the state; kernels read their own slot there and write both.
//!
//! A texture cannot be sampled and written by the same dispatch, so there is
//! one layout and group per texture a kernel writes ([`Writes`]): that one as
//! a write-only storage texture at its `out` binding, the others sampled.

use onde_gpu::bindings;

/// Texels a row (`GATHER_WIDTH` in `shaders/dfsph/common.wgsl`).
pub(crate) const GATHER_WIDTH: u32 = 8192;

/// Which gather texture a kernel writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Writes {
    /// None: `dfsph::viscosity`, `dfsph::solver_check`.
    Nothing,
    /// The lists: `sph::neighbours`.
    Neighbours,
    /// The warm-start κ and the density: `dfsph::density`.
    Warm,
    /// The velocities: `dfsph::warm_start`, `dfsph::pressure_solve`.
    Velocity,
    /// This iteration's κ: the error passes.
    Kappa,
    /// The surface normals: `dfsph::normals`.
    Normal,
}

/// Every [`Writes`], in declaration order (`w as usize` indexes it).
const VARIANTS: [Writes; 6] = [
    Writes::Nothing,
    Writes::Neighbours,
    Writes::Warm,
    Writes::Velocity,
    Writes::Kappa,
    Writes::Normal,
];

/// One gather texture: its format, the binding it is sampled at, the
/// binding it is written at (if a kernel writes it) and the kernel group.
struct Slot {
    label: &'static str,
    format: wgpu::TextureFormat,
    read: u32,
    write: Option<(u32, Writes)>,
}

const SLOTS: [Slot; 6] = [
    Slot {
        label: "dfsph::nbr_tex",
        format: wgpu::TextureFormat::R32Uint,
        read: 0,
        write: Some((5, Writes::Neighbours)),
    },
    Slot {
        label: "dfsph::pos_tex",
        format: wgpu::TextureFormat::Rgba32Float,
        read: 1,
        write: None,
    },
    Slot {
        label: "dfsph::vel_tex",
        format: wgpu::TextureFormat::Rgba32Float,
        read: 2,
        write: Some((6, Writes::Velocity)),
    },
    Slot {
        label: "dfsph::kappa_tex",
        format: wgpu::TextureFormat::R32Float,
        read: 3,
        write: Some((7, Writes::Kappa)),
    },
    Slot {
        label: "dfsph::warm_tex",
        format: wgpu::TextureFormat::Rgba32Float,
        read: 4,
        write: Some((8, Writes::Warm)),
    },
    Slot {
        label: "dfsph::normal_tex",
        format: wgpu::TextureFormat::Rgba32Float,
        read: 9,
        write: Some((10, Writes::Normal)),
    },
];

/// Where the lists, positions and velocities are in [`SLOTS`].
const LISTS: usize = 0;
const POSITIONS: usize = 1;
const VELOCITIES: usize = 2;

/// Textures a kernel samples at most, and writes at most (checked against
/// the device by `check_device`).
pub(crate) const SAMPLED: u32 = SLOTS.len() as u32;
pub(crate) const WRITTEN: u32 = 1;

impl Slot {
    /// Where variant `w` binds this texture, and whether as storage.
    fn binding(&self, w: Writes) -> (u32, bool) {
        match self.write {
            Some((binding, by)) if by == w => (binding, true),
            _ => (self.read, false),
        }
    }
}

/// Rows of a gather texture holding `entries` texels.
pub(crate) fn rows(entries: u64) -> u32 {
    entries.div_ceil(GATHER_WIDTH as u64).max(1) as u32
}

/// Entries of each gather texture for `n` particles (the lists: a count and
/// `max_neighbours` slots each).
fn entries(n: u32, max_neighbours: u32) -> [u64; 6] {
    let n = n as u64;
    [n * (1 + max_neighbours as u64), n, n, n, n, n]
}

/// The tallest gather texture `n` particles need (checked against the
/// device's `max_texture_dimension_2d`).
pub(crate) fn max_rows(n: u32, max_neighbours: u32) -> u32 {
    entries(n, max_neighbours)
        .map(rows)
        .into_iter()
        .max()
        .unwrap_or(1)
}

pub(crate) struct Gather {
    textures: [wgpu::Texture; 6],
    layouts: [wgpu::BindGroupLayout; 6],
    groups: [wgpu::BindGroup; 6],
}

impl Gather {
    pub fn new(device: &wgpu::Device, n: u32, max_neighbours: u32) -> Self {
        let textures = std::array::from_fn(|t| {
            let slot = &SLOTS[t];
            let mut usage = wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::COPY_SRC;
            if slot.write.is_some() {
                usage |= wgpu::TextureUsages::STORAGE_BINDING;
            }
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(slot.label),
                size: wgpu::Extent3d {
                    width: GATHER_WIDTH,
                    height: rows(entries(n, max_neighbours)[t]),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: slot.format,
                usage,
                view_formats: &[],
            })
        });
        let views: [wgpu::TextureView; 6] =
            std::array::from_fn(|t| textures[t].create_view(&Default::default()));
        let layouts = VARIANTS.map(|w| {
            let entries: Vec<_> = SLOTS
                .iter()
                .map(|slot| match slot.binding(w) {
                    (binding, true) => storage_entry(binding, slot.format),
                    (binding, false) => sampled_entry(binding, slot.format),
                })
                .collect();
            bindings::layout(device, "dfsph::gather", &entries)
        });
        let groups = std::array::from_fn(|g| {
            let entries: Vec<_> = SLOTS
                .iter()
                .zip(&views)
                .map(|(slot, view)| wgpu::BindGroupEntry {
                    binding: slot.binding(VARIANTS[g]).0,
                    resource: wgpu::BindingResource::TextureView(view),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("dfsph::gather"),
                layout: &layouts[g],
                entries: &entries,
            })
        });
        Self {
            textures,
            layouts,
            groups,
        }
    }

    pub fn layout(&self, w: Writes) -> &wgpu::BindGroupLayout {
        &self.layouts[w as usize]
    }

    pub fn group(&self, w: Writes) -> &wgpu::BindGroup {
        &self.groups[w as usize]
    }

    /// After `sph::reorder`: the `n` sorted positions and velocities into
    /// their textures, the whole rows then the last one's part.
    pub fn publish(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        n: u32,
        sorted_pos: &wgpu::Buffer,
        sorted_vel: &wgpu::Buffer,
    ) {
        let (full, rest) = (n / GATHER_WIDTH, n % GATHER_WIDTH);
        let copies = [(0, full, GATHER_WIDTH), (full, 1, rest)];
        for (buffer, texture) in [
            (sorted_pos, &self.textures[POSITIONS]),
            (sorted_vel, &self.textures[VELOCITIES]),
        ] {
            for (row, height, width) in copies.into_iter().filter(|c| c.1 * c.2 > 0) {
                let mut layout = row_layout(16);
                layout.offset = 16 * GATHER_WIDTH as u64 * row as u64;
                encoder.copy_buffer_to_texture(
                    wgpu::TexelCopyBufferInfo { buffer, layout },
                    wgpu::TexelCopyTextureInfo {
                        origin: wgpu::Origin3d { x: 0, y: row, z: 0 },
                        ..texture.as_image_copy()
                    },
                    wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
    }

    /// Records a copy of the neighbour lists into `buffer` (at least
    /// [`Gather::lists_bytes`]), for read-back.
    pub fn copy_lists(&self, encoder: &mut wgpu::CommandEncoder, buffer: &wgpu::Buffer) {
        let texture = &self.textures[LISTS];
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: row_layout(4),
            },
            texture.size(),
        );
    }

    /// Bytes of the lists' texture, whole rows.
    pub fn lists_bytes(&self) -> u64 {
        4 * GATHER_WIDTH as u64 * self.textures[LISTS].height() as u64
    }
}

fn row_layout(texel_bytes: u32) -> wgpu::TexelCopyBufferLayout {
    wgpu::TexelCopyBufferLayout {
        offset: 0,
        bytes_per_row: Some(texel_bytes * GATHER_WIDTH),
        rows_per_image: None,
    }
}

fn sampled_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    let sample_type = match format {
        wgpu::TextureFormat::R32Uint => wgpu::TextureSampleType::Uint,
        _ => wgpu::TextureSampleType::Float { filterable: false },
    };
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn storage_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wgsl_rows_match() {
        // the shaders index texels with a mask and a shift of these
        let wgsl = crate::shaders::DFSPH_COMMON;
        assert!(GATHER_WIDTH.is_power_of_two());
        assert!(wgsl.contains(&format!("const GATHER_WIDTH: u32 = {GATHER_WIDTH}u;")));
        let shift = GATHER_WIDTH.trailing_zeros();
        assert!(wgsl.contains(&format!("const GATHER_SHIFT: u32 = {shift}u;")));
    }

    #[test]
    fn each_variant_writes_at_most_one_texture() {
        for w in VARIANTS {
            assert_eq!(VARIANTS[w as usize], w);
            let written = SLOTS.iter().filter(|s| s.binding(w).1).count() as u32;
            assert!(written <= WRITTEN, "{w:?} writes {written}");
        }
    }
}
