//! Foam, spray and bubbles: diffuse particles (Ihmsen et al. 2012) born on
//! the GPU where the fluid traps air and moves fast (`sph::foam_spawn`),
//! carried by it once a frame (`sph::foam_advect`), dying after their
//! lifetime. They do not act on the fluid. They live in a ring of
//! [`FoamSettings::capacity`] slots, so their number is capped and the
//! oldest give way. Renderers draw them straight from
//! [`crate::Fluid::foam_buffers`].

use glam::Vec3;

use onde_gpu::bindings;

use crate::FluidError;
/// The foam passes' uniform (its layout is the GPU's, next to the others).
pub use crate::gpu_types::FoamParams;
use crate::layout::{self, Binding};
use crate::shaders::{self, compute_pipeline};

/// How diffuse particles are born, move and die.
///
/// ```
/// let foam = onde_sph::FoamSettings { capacity: 20_000, ..Default::default() };
/// assert!(foam.validate().is_ok());
/// // fluid.set_foam(Some(foam))?
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoamSettings {
    /// Slots in the ring: the most that live at once.
    pub capacity: u32,
    /// The longest a diffuse particle lives (s); each gets 50–100 % of it.
    pub lifetime: f32,
    /// Born per fluid particle per second where both potentials are full.
    pub rate: f32,
    /// The trapped-air potential's clamp range (m/s): below the first
    /// nothing is born, above the second the most.
    pub trapped_air: [f32; 2],
    /// The kinetic energy per unit mass's clamp range (J/kg).
    pub kinetic: [f32; 2],
    /// Bubbles rise at this many g.
    pub buoyancy: f32,
    /// Share of the fluid's velocity a bubble takes per frame (0–1).
    pub drag: f32,
    /// Fewer fluid neighbours than this: spray.
    pub spray_below: u32,
    /// More than this: a bubble; else foam.
    pub bubble_above: u32,
}

impl Default for FoamSettings {
    fn default() -> Self {
        Self {
            capacity: 32_768,
            lifetime: 2.5,
            rate: 40.0,
            // a front closing in at 1-2 m/s sums to a few m/s over ~30
            // neighbours; a fluid at rest to nothing
            trapped_air: [3.0, 12.0],
            // 1.4 to 3.5 m/s: a dam break's surge, not a paddle's wave
            kinetic: [1.0, 6.0],
            buoyancy: 2.0,
            drag: 0.5,
            spray_below: 6,
            bubble_above: 20,
        }
    }
}

impl FoamSettings {
    /// Every field in range, or the field and its allowed range.
    pub fn validate(&self) -> Result<(), FluidError> {
        let check = |ok: bool, name: &'static str, value: String, allowed: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(FluidError::InvalidParameter {
                    name,
                    value,
                    allowed,
                })
            }
        };
        let c = self.capacity;
        check(
            (1..=1 << 20).contains(&c),
            "foam.capacity",
            c.to_string(),
            "1 to 1048576",
        )?;
        let l = self.lifetime;
        check(
            l > 0.0 && l <= 60.0,
            "foam.lifetime",
            l.to_string(),
            "(0, 60] s",
        )?;
        let r = self.rate;
        check(
            (0.0..=10_000.0).contains(&r),
            "foam.rate",
            r.to_string(),
            "[0, 10000] per second",
        )?;
        for (r, name) in [
            (self.trapped_air, "foam.trapped_air"),
            (self.kinetic, "foam.kinetic"),
        ] {
            check(
                r[0].is_finite() && r[1].is_finite() && 0.0 <= r[0] && r[0] < r[1],
                name,
                format!("{r:?}"),
                "[min, max] with 0 <= min < max",
            )?;
        }
        let b = self.buoyancy;
        check(
            (0.0..=100.0).contains(&b),
            "foam.buoyancy",
            b.to_string(),
            "[0, 100] g",
        )?;
        let d = self.drag;
        check(
            (0.0..=1.0).contains(&d),
            "foam.drag",
            d.to_string(),
            "[0, 1]",
        )?;
        check(
            self.spray_below <= self.bubble_above,
            "foam.spray_below",
            self.spray_below.to_string(),
            "at most foam.bubble_above",
        )
    }
}

impl FoamParams {
    /// The uniform for a frame of `dt` seconds under `gravity` (m/s²), from
    /// the settings `s` and the frame's `seed`.
    pub fn new(s: &FoamSettings, gravity: Vec3, dt: f32, seed: u32) -> Self {
        Self {
            gravity: gravity.to_array(),
            dt,
            capacity: s.capacity,
            seed,
            lifetime: s.lifetime,
            rate: s.rate,
            trapped_air: s.trapped_air,
            kinetic: s.kinetic,
            buoyancy: s.buoyancy,
            drag: s.drag,
            spray_below: s.spray_below,
            bubble_above: s.bubble_above,
        }
    }
}

/// What a diffuse particle is, by its fluid neighbours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffuseKind {
    /// Fewer than [`FoamSettings::spray_below`] fluid neighbours: moves
    /// under gravity alone.
    Spray,
    /// Between the two counts: moves with the fluid.
    Foam,
    /// More than [`FoamSettings::bubble_above`] fluid neighbours: rises
    /// against gravity, dragged by the fluid.
    Bubble,
}

/// One slot of the ring, as read back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseParticle {
    /// Position (m).
    pub position: Vec3,
    /// Seconds left; ≤ 0: a free slot.
    pub life: f32,
    /// Velocity (m/s).
    pub velocity: Vec3,
    /// Spray, foam or bubble, as last classified.
    pub kind: DiffuseKind,
}

impl DiffuseParticle {
    /// Whether the slot holds a living particle (`life` > 0).
    pub fn alive(&self) -> bool {
        self.life > 0.0
    }

    /// From the shaders' `foam_pos` and `foam_vel` entries.
    pub fn from_gpu(p: [f32; 4], v: [f32; 4]) -> Self {
        Self {
            position: Vec3::new(p[0], p[1], p[2]),
            life: p[3],
            velocity: Vec3::new(v[0], v[1], v[2]),
            kind: match v[3] as u32 {
                0 => DiffuseKind::Spray,
                2 => DiffuseKind::Bubble,
                _ => DiffuseKind::Foam,
            },
        }
    }
}

/// The fluid's buffers the foam passes read, at their
/// `shaders/sph/common.wgsl` binding numbers.
pub(crate) struct Inputs<'a> {
    pub params: &'a wgpu::Buffer,
    pub sorted_pos: &'a wgpu::Buffer,
    pub sorted_vel: &'a wgpu::Buffer,
    pub cell_start: &'a wgpu::Buffer,
}

pub(crate) struct Foam {
    spawn: wgpu::ComputePipeline,
    advect: wgpu::ComputePipeline,
    group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    pub positions: wgpu::Buffer,
    pub velocities: wgpu::Buffer,
    pub head: wgpu::Buffer,
    pub settings: FoamSettings,
    frame: u32,
}

impl Foam {
    pub fn new(device: &wgpu::Device, settings: FoamSettings, inputs: Inputs) -> Self {
        let slots = settings.capacity as u64 * 16;
        let buffer = |label: &str, size: u64, vertex: bool| {
            let mut usage = wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC;
            if vertex {
                usage |= wgpu::BufferUsages::VERTEX;
            }
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        // zeroed: every slot starts free (life 0)
        let positions = buffer("sph::foam positions", slots, true);
        let velocities = buffer("sph::foam velocities", slots, true);
        let head = buffer("sph::foam head", 16, false);
        let uniform =
            bindings::uniform_buffer(device, "sph::foam params", size_of::<FoamParams>() as u64);
        let stored = [
            (Binding::SortedPos, inputs.sorted_pos),
            (Binding::SortedVel, inputs.sorted_vel),
            (Binding::CellStart, inputs.cell_start),
            (Binding::FoamParams, &uniform),
            (Binding::FoamPos, &positions),
            (Binding::FoamVel, &velocities),
            (Binding::FoamHead, &head),
        ];
        let (entries, resources) = layout::buffer_group(inputs.params, &stored);
        let layout = bindings::layout(device, "sph::foam", &entries);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sph::foam"),
            layout: &layout,
            entries: &resources,
        });
        let pipeline_layout = bindings::pipeline_layout(device, "sph::foam", &[&layout]);
        Self {
            spawn: compute_pipeline(device, &pipeline_layout, &shaders::FOAM_SPAWN),
            advect: compute_pipeline(device, &pipeline_layout, &shaders::FOAM_ADVECT),
            group,
            uniform,
            positions,
            velocities,
            head,
            settings,
            frame: 0,
        }
    }

    /// The parameters of the next frame (its seed is the frame's number).
    pub fn next_params(&mut self, gravity: Vec3, dt: f32) -> FoamParams {
        self.frame = self.frame.wrapping_add(1);
        FoamParams::new(&self.settings, gravity, dt, self.frame)
    }

    /// One frame: the living move (`sph::foam_advect`), then the newborn
    /// join (`sph::foam_spawn`), against the fluid of the sub-step whose
    /// parameters sit at `offset` (its sorted particles and cells).
    pub fn encode(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        offset: u32,
        fp: &FoamParams,
        particles: u32,
        groups: impl Fn(u32) -> (u32, u32),
    ) {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(fp));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sph::foam"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, &self.group, &layout::sim_params_offsets(offset));
        pass.set_pipeline(&self.advect);
        let (x, y) = groups(fp.capacity);
        pass.dispatch_workgroups(x, y, 1);
        pass.set_pipeline(&self.spawn);
        let (x, y) = groups(particles);
        pass.dispatch_workgroups(x, y, 1);
    }
}
