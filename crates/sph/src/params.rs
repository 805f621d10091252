use glam::{UVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::error::check_range;
use crate::{FluidError, OpenFaces, kernel};

/// Most sub-steps one `step` may take; the uniform buffer has a slot each.
pub const MAX_SUBSTEPS: u32 = 64;
/// Most iterations a DFSPH solve may be given.
pub const MAX_ITERATIONS: u32 = 1000;
/// Most grid cells: cell keys must sort in at most 24 bits (6 radix passes).
pub const MAX_CELLS: u64 = 1 << 24;

/// Grid cells per kernel support 2h: cells of side h, so a search walks
/// 25 runs of 5 cells (~125 candidates) rather than 9 runs of 3 cells of
/// side 2h (~216). Measured on salva's dam break at 8 232 particles
/// (lavapipe, BENCHMARKS.md 2026-12-17): DFSPH's neighbour lists 24.4 →
/// 18.7 ms a sub-step, WCSPH's density and forces 49.6 → 37.5 ms, the
/// ranges pass (8× the cells) 0.4 → 1.8 ms.
pub const CELL_REACH: u32 = 2;

/// Axis-aligned box (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// The corner with the least x, y and z (m).
    pub min: Vec3,
    /// The corner with the greatest x, y and z (m).
    pub max: Vec3,
}

impl Aabb {
    /// The box from corner `min` to corner `max`.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }
    /// Side lengths, `max − min` (m).
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// The pressure solver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Solver {
    /// Weakly compressible SPH, the seed's method: p = k(ρ − ρ0), an
    /// acoustic time step λh/√k.
    Wcsph,
    /// Divergence-free SPH (Bender & Koschier 2015/2017): iterative
    /// constant-density and divergence-free solves, a time step set by the
    /// flow's speed.
    #[default]
    Dfsph,
}

/// Physical and numerical parameters of a fluid, in SI units.
///
/// ```
/// use glam::Vec3;
/// use onde_sph::{Aabb, FluidParams};
/// let params = FluidParams {
///     particle_spacing: 0.02,
///     container: Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.6, 0.5)),
///     ..FluidParams::default()
/// };
/// let derived = params.derive().unwrap(); // a bad value is named here
/// assert!(derived.mass > 0.0); // kg per particle
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FluidParams {
    /// Distance between particles at rest (m); the particle mass follows.
    pub particle_spacing: f32,
    /// Smoothing length h over spacing; the kernel reaches 2h.
    pub smoothing_ratio: f32,
    /// ρ0 (kg/m³).
    pub rest_density: f32,
    /// k in p = k(ρ − ρ0) (Pa·m³/kg = m²/s²); √k is the speed of sound.
    pub stiffness: f32,
    /// Dynamic viscosity η (Pa·s).
    pub viscosity: f32,
    /// m/s².
    pub gravity: Vec3,
    /// The box the fluid never leaves.
    pub container: Aabb,
    /// Fraction of normal speed kept when bouncing off a solid, 0..=1.
    pub restitution: f32,
    /// Fraction of tangential speed lost on contact with a solid, 0..=1.
    pub friction: f32,
    /// Courant number λ: dt ≤ λ h / c for WCSPH, dt ≤ λ s / v_max for
    /// DFSPH (s the spacing, v_max the fastest particle).
    pub cfl: f32,
    /// Which pressure solver runs.
    pub solver: Solver,
    /// DFSPH: the constant-density solve stops once the mean predicted
    /// compression (ρ* − ρ0)/ρ0 is below this (fraction; 0.0005 = 0.05 %).
    pub density_tolerance: f32,
    /// DFSPH: the divergence-free solve stops once the mean compression
    /// rate times dt, (Dρ/Dt) dt / ρ0, is below this (fraction per step).
    pub divergence_tolerance: f32,
    /// DFSPH: iterations each solve runs at least.
    pub min_iterations: u32,
    /// DFSPH: iterations each solve runs at most.
    pub max_iterations: u32,
    /// Upper bound on sub-steps per `step`; beyond it the fluid slows down
    /// (simulated time lags wall time) instead of taking unsafe steps.
    pub max_substeps: u32,
    /// Surface tension σ (N/m; water at 20 °C: 0.0728): Akinci et al.
    /// 2013's cohesion and curvature forces, scaled so that a drop's
    /// Laplace pressure is 2σ/R at any spacing (docs/physics.md, Surface
    /// tension). 0 turns it off. DFSPH only.
    pub surface_tension: f32,
    /// How much the water sticks to the container, the colliders and the
    /// bodies, 0..=1: the work of adhesion as a share of the water's own
    /// work of cohesion 2σ (Young–Dupré: cos θ = 2·adhesion − 1 ideally;
    /// the measured contact angles are in docs/physics.md). Needs
    /// `surface_tension` > 0; 0 turns it off.
    pub adhesion: f32,
    /// The most particles the fluid may hold (its buffers' size): room for
    /// what emitters add. 0: as many as it starts with.
    pub max_particles: u32,
    /// The container's faces that are outflows ([`OpenFaces`]): a particle
    /// crossing one is removed. DFSPH only.
    pub open: OpenFaces,
}

impl Default for FluidParams {
    fn default() -> Self {
        Self {
            particle_spacing: 0.04,
            smoothing_ratio: 1.0,
            rest_density: 1000.0,
            stiffness: 400.0,
            viscosity: 0.5,
            gravity: Vec3::new(0.0, -9.81, 0.0),
            container: Aabb::new(Vec3::ZERO, Vec3::new(1.6, 1.0, 0.8)),
            restitution: 0.0,
            friction: 0.1,
            cfl: 0.4,
            solver: Solver::Dfsph,
            density_tolerance: 5e-4,
            divergence_tolerance: 1e-3,
            min_iterations: 2,
            max_iterations: 100,
            max_substeps: 16,
            surface_tension: 0.0,
            adhesion: 0.0,
            max_particles: 0,
            open: OpenFaces::NONE,
        }
    }
}

/// Quantities that follow from [`FluidParams`], computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedParams {
    /// Smoothing length h (m).
    pub h: f32,
    /// Particle mass (kg): ρ0 s³, calibrated so that a particle inside a
    /// resting lattice of spacing s sums to exactly ρ0.
    pub mass: f32,
    /// Speed of sound √k (m/s).
    pub sound_speed: f32,
    /// Speed cap (m/s): the sound speed for WCSPH; for DFSPH the cap is
    /// per sub-step, one spacing per sub-step (see [`DerivedParams::speed_cap`]).
    pub max_speed: f32,
    /// Largest stable sub-step (s): min of the force bound 0.25 √(h/|g|),
    /// the viscous bound 0.125 h² ρ0 / η and, for WCSPH, the acoustic CFL
    /// λh/c. DFSPH adds the flow's bound λ s / v_max each frame
    /// ([`DerivedParams::flow_dt`]).
    pub max_dt: f32,
    /// Particle spacing s (m), [`FluidParams::particle_spacing`].
    pub spacing: f32,
    /// Courant number λ, [`FluidParams::cfl`].
    pub cfl: f32,
    /// The pressure solver, [`FluidParams::solver`].
    pub solver: Solver,
    /// |g| (m/s²).
    pub gravity: f32,
    /// Grid cell side, 2h / [`CELL_REACH`] (m).
    pub cell_size: f32,
    /// Grid cells along x, y and z: the container over the cell side,
    /// rounded up (at least 1).
    pub grid_dims: UVec3,
    /// DFSPH: the least denominator α_i = 1 / (…) may have, half of what a
    /// particle inside resting fluid reads (m² Σ_j |∇K_ij|² on a lattice).
    /// A particle squeezed between two solids reads far less (the walls'
    /// gradients cancel), and its unbounded α let the density solve raise
    /// its pressure to 2.4 MPa and throw a crate landing on the floor out of
    /// the water at 39 m/s.
    pub alpha_denom_floor: f32,
    /// Akinci et al. 2013's γ for `surface_tension` (N m³/kg²), 0: off.
    pub cohesion: f32,
    /// Akinci et al. 2013's β for `adhesion` against plane walls (m⁴/(kg s²)), 0: off.
    pub adhesion: f32,
}

impl DerivedParams {
    /// Grid cells in all, the product of [`Self::grid_dims`].
    pub fn num_cells(&self) -> u32 {
        self.grid_dims.x * self.grid_dims.y * self.grid_dims.z
    }
    /// DFSPH's sub-step bound for a fluid whose fastest particle moves at
    /// `v_max`: λ s / v_max, within the force and viscous bounds.
    pub fn flow_dt(&self, v_max: f32) -> f32 {
        match self.solver {
            Solver::Wcsph => self.max_dt,
            Solver::Dfsph if v_max.is_finite() && v_max > 0.0 => {
                (self.cfl * self.spacing / v_max).min(self.max_dt)
            }
            Solver::Dfsph => self.max_dt,
        }
    }
    /// The longest sub-step a frame of `frame_dt` may take, for a fluid
    /// whose fastest particle moved at `v_max` in a recent frame: WCSPH's
    /// fixed bound, or DFSPH's [`Self::flow_dt`] of `v_max` raised by what
    /// gravity and a further body acceleration `push` (the pointer's, m/s²)
    /// can add in the frame. Without `push` a pointer at 200 m/s² outran
    /// the bound: the speed cap clipped the flow and the compression
    /// reached 1.6 % (tests/fluid_panel.rs, the extremes).
    pub fn substep_bound(&self, v_max: f32, push: f32, frame_dt: f32) -> f32 {
        let accel = self.gravity + push.abs();
        self.flow_dt(v_max + accel * frame_dt.max(0.0))
    }
    /// The speed cap for a sub-step of `dt`: WCSPH's sound speed, or for
    /// DFSPH one spacing per sub-step (2.5 times the flow bound at λ = 0.4),
    /// so a particle can never jump past a neighbour.
    pub fn speed_cap(&self, dt: f32) -> f32 {
        match self.solver {
            Solver::Wcsph => self.max_speed,
            Solver::Dfsph => self.spacing / dt.max(1e-9),
        }
    }
    /// Bits in use by a cell key; the sort sorts only these. `flowing`:
    /// with the key `num_cells` too, which the dead and unused slots take
    /// so the sort puts them last.
    pub fn key_bits(&self, flowing: bool) -> u32 {
        let largest = if flowing {
            self.num_cells()
        } else {
            self.num_cells() - 1
        };
        32 - largest.max(1).leading_zeros()
    }
}

impl FluidParams {
    /// Checks every field, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), FluidError> {
        check_range(
            "particle_spacing",
            self.particle_spacing,
            1e-3,
            10.0,
            "0.001 ..= 10 m",
        )?;
        check_range(
            "smoothing_ratio",
            self.smoothing_ratio,
            1.0,
            2.0,
            "1.0 ..= 2.0",
        )?;
        check_range(
            "rest_density",
            self.rest_density,
            1.0,
            1e5,
            "1 ..= 100000 kg/m³",
        )?;
        check_range(
            "stiffness",
            self.stiffness,
            1e-3,
            1e7,
            "0.001 ..= 1e7 m²/s² (> 0)",
        )?;
        check_range("viscosity", self.viscosity, 0.0, 1e4, "0 ..= 10000 Pa·s")?;
        for g in self.gravity.to_array() {
            check_range(
                "gravity",
                g,
                -1e3,
                1e3,
                "each component in -1000 ..= 1000 m/s²",
            )?;
        }
        let c = self.container;
        for v in c.min.to_array().into_iter().chain(c.max.to_array()) {
            check_range("container", v, -1e4, 1e4, "finite corners within ±10000 m")?;
        }
        let h = self.particle_spacing * self.smoothing_ratio;
        if c.size().min_element() < 2.0 * h {
            return Err(FluidError::InvalidParameter {
                name: "container",
                value: format!("{:?} .. {:?}", c.min, c.max),
                allowed: "max > min on every axis, each side at least the kernel support 2h",
            });
        }
        check_range("restitution", self.restitution, 0.0, 1.0, "0 ..= 1")?;
        check_range("friction", self.friction, 0.0, 1.0, "0 ..= 1")?;
        check_range("cfl", self.cfl, 0.01, 1.0, "0.01 ..= 1")?;
        check_range(
            "density_tolerance",
            self.density_tolerance,
            1e-6,
            0.1,
            "0.000001 ..= 0.1 (fraction of ρ0)",
        )?;
        check_range(
            "divergence_tolerance",
            self.divergence_tolerance,
            1e-6,
            0.1,
            "0.000001 ..= 0.1 (fraction of ρ0 per step)",
        )?;
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return Err(FluidError::InvalidParameter {
                name: "max_iterations",
                value: self.max_iterations.to_string(),
                allowed: "1 ..= 1000",
            });
        }
        if !(1..=self.max_iterations).contains(&self.min_iterations) {
            return Err(FluidError::InvalidParameter {
                name: "min_iterations",
                value: self.min_iterations.to_string(),
                allowed: "1 ..= max_iterations",
            });
        }
        if !(1..=MAX_SUBSTEPS).contains(&self.max_substeps) {
            return Err(FluidError::InvalidParameter {
                name: "max_substeps",
                value: self.max_substeps.to_string(),
                allowed: "1 ..= 64",
            });
        }
        let bound =
            max_surface_tension(self.rest_density, self.particle_spacing, self.max_substeps);
        if !(self.surface_tension.is_finite() && (0.0..=bound).contains(&self.surface_tension)) {
            return Err(FluidError::InvalidParameter {
                name: "surface_tension",
                value: format!(
                    "{} N/m (the bound at this spacing and max_substeps: {bound:.4} N/m)",
                    self.surface_tension
                ),
                allowed: "0 ..= ρ0 s³ / (2π (1/60 s / max_substeps)²) N/m: above it the capillary waves' time step is shorter than a 60 Hz frame's sub-steps allow (docs/physics.md, Surface tension)",
            });
        }
        if self.surface_tension > 0.0 && self.solver != Solver::Dfsph {
            return Err(FluidError::InvalidParameter {
                name: "surface_tension",
                value: self.surface_tension.to_string(),
                allowed: "0 with solver Wcsph (surface tension runs in the DFSPH solver)",
            });
        }
        check_range("adhesion", self.adhesion, 0.0, 1.0, "0 ..= 1")?;
        if self.adhesion > 0.0 && self.surface_tension == 0.0 {
            return Err(FluidError::InvalidParameter {
                name: "adhesion",
                value: self.adhesion.to_string(),
                allowed: "0 while surface_tension is 0 (adhesion is a share of the water's cohesion)",
            });
        }
        if !self.open.is_empty() && self.solver != Solver::Dfsph {
            return Err(FluidError::InvalidParameter {
                name: "open",
                value: format!("{:?}", self.open.faces()),
                allowed: "no open face with solver Wcsph (outflows run in the DFSPH solver)",
            });
        }
        let cells = grid_dims(&c, cell_side(h)).as_u64vec3();
        let total = cells.x * cells.y * cells.z;
        if total > MAX_CELLS {
            return Err(FluidError::GridTooLarge {
                cells: total,
                max: MAX_CELLS,
            });
        }
        Ok(())
    }

    /// Validates, then derives h, mass, time-step bound and grid.
    pub fn derive(&self) -> Result<DerivedParams, FluidError> {
        self.validate()?;
        let s = self.particle_spacing;
        let h = s * self.smoothing_ratio;
        let mass = self.rest_density / kernel::lattice_sum(s, h);
        let c = self.stiffness.sqrt();
        let mut max_dt = match self.solver {
            Solver::Wcsph => self.cfl * h / c,
            // no acoustic bound, but the solves predict the density to first
            // order in dt: at 1/60 s a dam break read 0.14 % mean
            // compression after its first sub-steps, at 5 ms 0.04 %
            Solver::Dfsph => 0.005,
        };
        let g = self.gravity.length();
        if g > 0.0 {
            max_dt = max_dt.min(0.25 * (h / g).sqrt());
        }
        if self.viscosity > 0.0 {
            max_dt = max_dt.min(0.125 * h * h * self.rest_density / self.viscosity);
        }
        if self.surface_tension > 0.0 {
            max_dt = max_dt.min(capillary_dt(self.rest_density, s, self.surface_tension));
        }
        Ok(DerivedParams {
            h,
            mass,
            sound_speed: c,
            max_speed: c,
            max_dt,
            spacing: s,
            cfl: self.cfl,
            solver: self.solver,
            gravity: g,
            cell_size: cell_side(h),
            grid_dims: grid_dims(&self.container, cell_side(h)),
            alpha_denom_floor: 0.5 * mass * mass * kernel::lattice_gradient_sq(s, h),
            cohesion: cohesion_coefficient(self.surface_tension, self.rest_density, h),
            adhesion: adhesion_coefficient(
                self.adhesion,
                self.surface_tension,
                self.rest_density,
                h,
            ),
        })
    }
}

/// How many times the continuum's surface tension the particles' forces
/// give, measured from Rayleigh's drop (its period with γ from the
/// continuum alone read σ × 2.3 at 2 000 particles, × 2.07 at 4 732;
/// docs/physics.md, Surface tension): the cohesion coefficient is divided
/// by it.
pub const SURFACE_TENSION_CALIBRATION: f64 = 2.2;

/// Akinci's γ for σ (N/m): the continuum's σ = 4 ρ0² γ H² I (H = 2h the
/// cohesion's support, I = [`kernel::cohesion_moment`]), over the
/// measured calibration.
fn cohesion_coefficient(sigma: f32, rho0: f32, h: f32) -> f32 {
    if sigma <= 0.0 {
        return 0.0;
    }
    let reach = 2.0 * h as f64;
    let per_gamma = 4.0 * (rho0 as f64).powi(2) * reach * reach * kernel::cohesion_moment();
    (sigma as f64 / (per_gamma * SURFACE_TENSION_CALIBRATION)) as f32
}

/// Akinci's β for a wall whose work of adhesion is `share` × 2σ (the
/// water's own work of cohesion): W = β ρ0² ∫ d G_A(d) dd (not divided by
/// the cohesion's calibration: so measured, the contact angles come within
/// 15° of Young–Dupré's; divided, 45–85° above).
fn adhesion_coefficient(share: f32, sigma: f32, rho0: f32, h: f32) -> f32 {
    if share <= 0.0 || sigma <= 0.0 {
        return 0.0;
    }
    let moment = kernel::adhesion_moment(2.0 * h);
    let work = 2.0 * share as f64 * sigma as f64;
    (work / ((rho0 as f64).powi(2) * moment)) as f32
}

/// The capillary time-step bound (Brackbill et al. 1992): the shortest
/// capillary wave the spacing `s` resolves has period ~ √(ρ s³ / (2π σ)).
pub fn capillary_dt(rho0: f32, s: f32, sigma: f32) -> f32 {
    (rho0 * s * s * s / (2.0 * std::f32::consts::PI * sigma)).sqrt()
}

/// The largest σ whose capillary bound still fits a 60 Hz frame in
/// `max_substeps` sub-steps.
pub fn max_surface_tension(rho0: f32, s: f32, max_substeps: u32) -> f32 {
    let dt = 1.0 / 60.0 / max_substeps.max(1) as f32;
    rho0 * s * s * s / (2.0 * std::f32::consts::PI * dt * dt)
}

/// The grid's cell side for smoothing length `h`: the support 2h over
/// [`CELL_REACH`].
fn cell_side(h: f32) -> f32 {
    2.0 * h / CELL_REACH as f32
}

fn grid_dims(container: &Aabb, cell: f32) -> UVec3 {
    let d = (container.size() / cell).ceil().max(Vec3::ONE);
    // clamp before the cast so a silly container cannot overflow
    d.min(Vec3::splat(1e6)).as_uvec3()
}

/// Sub-steps and their length for a frame of `dt` seconds: as many equal
/// sub-steps as the stability bound needs, at most `max_substeps`. When the
/// cap bites, the simulated time is shorter than `dt`.
pub fn substeps(dt: f32, max_dt: f32, max_substeps: u32) -> (u32, f32) {
    if !(dt.is_finite() && dt > 0.0) {
        return (0, 0.0);
    }
    let n = ((dt / max_dt).ceil() as u32).clamp(1, max_substeps);
    (n, (dt / n as f32).min(max_dt))
}

/// The derived parameters of `new` if it changes only what a running fluid
/// may change from `old`; else [`FluidError::NeedsRebuild`] names the first
/// field that needs a new fluid.
pub(crate) fn live_change(
    old: &FluidParams,
    new: &FluidParams,
) -> Result<DerivedParams, FluidError> {
    let derived = new.derive()?;
    let fixed = [
        (
            "particle_spacing",
            old.particle_spacing == new.particle_spacing,
        ),
        (
            "smoothing_ratio",
            old.smoothing_ratio == new.smoothing_ratio,
        ),
        ("rest_density", old.rest_density == new.rest_density),
        ("container", old.container == new.container),
        ("solver", old.solver == new.solver),
        ("max_particles", old.max_particles == new.max_particles),
    ];
    if let Some((name, _)) = fixed.iter().find(|(_, same)| !same) {
        return Err(FluidError::NeedsRebuild { name });
    }
    Ok(derived)
}
