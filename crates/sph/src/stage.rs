//! The passes of a sub-step, named once: their order per solver, their GPU
//! timing labels, and what each dispatch runs over.

/// One pass (or, for `Divergence` and `Pressure`, one whole DFSPH solve:
/// warm start and iterations) of a sub-step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// DFSPH: the emitters' new particles, where they are free
    /// (`dfsph::emit`); not run while no emitter is open.
    Emit,
    /// Each particle's cell key (`sph::hash`); where the fluid flows, the
    /// particles that left take the key that sorts last.
    Hash,
    /// The radix sort of (key, particle) pairs by key.
    Sort,
    /// Each cell's first sorted slot (`sph::ranges`).
    Ranges,
    /// Positions and velocities gathered into cell order (`sph::reorder`).
    Reorder,
    /// DFSPH: each particle's neighbour list within 2h.
    Neighbours,
    /// Density (WCSPH: and pressure; DFSPH: and the factor α).
    Density,
    /// DFSPH: the divergence-free solve.
    Divergence,
    /// WCSPH: pressure, viscosity, walls and gravity as one acceleration
    /// (`sph::forces`).
    Forces,
    /// DFSPH: the non-pressure accelerations (viscosity, gravity, pointer,
    /// external forces).
    Viscosity,
    /// DFSPH: surface tension and adhesion (Akinci et al. 2013): the
    /// normals, then cohesion, curvature and the walls' pull; not run
    /// while both are 0.
    SurfaceTension,
    /// DFSPH: the constant-density solve.
    Pressure,
    /// Time integration and the container and collider constraints.
    Integrate,
}

impl Stage {
    /// A WCSPH sub-step: hash → sort → ranges → reorder → density → forces →
    /// integrate.
    pub const WCSPH: [Stage; 7] = [
        Stage::Hash,
        Stage::Sort,
        Stage::Ranges,
        Stage::Reorder,
        Stage::Density,
        Stage::Forces,
        Stage::Integrate,
    ];

    /// A DFSPH sub-step: the emitters, the grid as WCSPH's, then neighbour lists, density
    /// and α, the divergence solve, viscosity, surface tension, the density
    /// solve, integrate.
    pub const DFSPH: [Stage; 12] = [
        Stage::Emit,
        Stage::Hash,
        Stage::Sort,
        Stage::Ranges,
        Stage::Reorder,
        Stage::Neighbours,
        Stage::Density,
        Stage::Divergence,
        Stage::Viscosity,
        Stage::SurfaceTension,
        Stage::Pressure,
        Stage::Integrate,
    ];

    /// The timing label (the panel's and the stats' stage name).
    pub const fn label(self) -> &'static str {
        match self {
            Stage::Emit => "emit",
            Stage::Hash => "hash",
            Stage::Sort => "sort",
            Stage::Ranges => "ranges",
            Stage::Reorder => "reorder",
            Stage::Neighbours => "neighbours",
            Stage::Density => "density",
            Stage::Divergence => "divergence",
            Stage::Forces => "forces",
            Stage::Viscosity => "viscosity",
            Stage::SurfaceTension => "surface_tension",
            Stage::Pressure => "pressure",
            Stage::Integrate => "integrate",
        }
    }

    /// Whether the pass runs one thread per grid cell (and one past the
    /// last), rather than one per particle.
    pub const fn over_cells(self) -> bool {
        matches!(self, Stage::Ranges)
    }
}

const fn labels<const N: usize>(stages: [Stage; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = stages[i].label();
        i += 1;
    }
    out
}

/// The labels of [`Stage::WCSPH`], in order.
pub const STAGES: [&str; 7] = labels(Stage::WCSPH);
/// The labels of [`Stage::DFSPH`], in order.
pub const DFSPH_STAGES: [&str; 12] = labels(Stage::DFSPH);
