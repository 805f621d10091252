//! How the water is coloured, shared by the spheres and the surface (the
//! shaders' `mode`: 0 speed, 1 density, 2 water, 3 pressure).

/// How particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMode {
    /// Water whose light turns foam white where it is fast.
    Speed,
    /// Blue below rest density, white at it, red above (±3 % full scale).
    Density,
    /// Plain water: clear where shallow, blue-green where deep.
    #[default]
    Water,
    /// The solver's pressure: blue at 0, red at 10 kPa (1 m of water).
    Pressure,
}

impl ColorMode {
    pub const ALL: [ColorMode; 4] = [
        ColorMode::Speed,
        ColorMode::Density,
        ColorMode::Water,
        ColorMode::Pressure,
    ];
    pub fn label(self) -> &'static str {
        match self {
            ColorMode::Speed => "speed",
            ColorMode::Density => "density",
            ColorMode::Water => "water",
            ColorMode::Pressure => "pressure",
        }
    }
}
