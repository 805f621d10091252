//! What the water's shaders read: the view uniform (`FluidView` in
//! `shaders/water/common.wgsl`), and the inputs a caller fills each frame.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// `FluidView` in `shaders/water/common.wgsl`, group 0 of every pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FluidView {
    /// World to view.
    pub view: [[f32; 4]; 4],
    /// View to clip: the frame's projection.
    pub proj: [[f32; 4]; 4],
    /// Its inverse.
    pub inv_proj: [[f32; 4]; 4],
    /// width, height, 1/width, 1/height (px) of the surface textures.
    pub viewport: [f32; 4],
    /// width, height, 1/width, 1/height (px) of the frame.
    pub target_size: [f32; 4],
    /// Beer-Lambert coefficients per channel (1/m); w: refraction index ratio.
    pub absorption: [f32; 4],
    /// Particle splat radius (m).
    pub radius: f32,
    /// [`WaterStyle::mode`].
    pub mode: u32,
    /// The fluid's rest density (kg/m³).
    pub rest_density: f32,
    /// The narrow-range filter's radius (m).
    pub filter_radius: f32,
    /// The depth range it averages over (m).
    pub filter_range: f32,
    /// What one particle adds to the thickness (m³).
    pub particle_volume: f32,
    /// [`SurfaceDebug`] as a number.
    pub debug: u32,
    /// Padding.
    pub _pad: f32,
    /// xyz: unit vector towards the sun (world).
    pub sun_dir: [f32; 4],
    /// rgb: sun radiance, w: ambient strength.
    pub sun_color: [f32; 4],
}

/// The composite's debug views.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurfaceDebug {
    /// The water.
    #[default]
    None = 0,
    /// The surface's coverage: white where the fluid is, black elsewhere.
    Coverage = 1,
    /// The thickness along the view ray, as grey (1 m white, linear).
    Thickness = 2,
}

/// How the water looks this frame, from the fluid's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterStyle {
    /// Splat radius (m): about 0.8 particle spacings.
    pub radius: f32,
    /// The colour: 0 speed, 1 density, 2 water (clear, tinted by depth),
    /// 3 pressure.
    pub mode: u32,
    /// The fluid's rest density (kg/m³), for the density and pressure modes.
    pub rest_density: f32,
    /// m / ρ0 (m³): a particle's share of the volume.
    pub particle_volume: f32,
}

impl WaterStyle {
    /// Clear water for particles `spacing` metres apart at `rest_density`.
    ///
    /// ```
    /// let style = onde_water::WaterStyle::water(0.02, 1000.0);
    /// assert_eq!(style.mode, 2);
    /// assert!((style.particle_volume - 8e-6).abs() < 1e-12);
    /// ```
    pub fn water(spacing: f32, rest_density: f32) -> Self {
        Self {
            radius: 0.8 * spacing,
            mode: 2,
            rest_density,
            particle_volume: spacing.powi(3),
        }
    }
}

/// The camera and the light the water is seen in, in the caller's own
/// terms: the same matrices the caller drew its scene with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterView {
    /// World to view (right-handed, looking down -z).
    pub view: Mat4,
    /// View to clip, wgpu's depth range 0..1, the frame's aspect.
    pub proj: Mat4,
    /// Unit vector towards the sun (world).
    pub sun_dir: Vec3,
    /// The sun's linear radiance.
    pub sun_color: Vec3,
    /// Ambient light's strength (0..1).
    pub ambient: f32,
}

impl WaterView {
    /// A view of `view` and `proj` under a default afternoon sun.
    ///
    /// ```
    /// use glam::{Mat4, Vec3};
    /// let view = Mat4::look_at_rh(Vec3::new(0.0, 1.0, 3.0), Vec3::ZERO, Vec3::Y);
    /// let proj = Mat4::perspective_rh(1.0, 16.0 / 9.0, 0.05, 100.0);
    /// let v = onde_water::WaterView::new(view, proj);
    /// assert!((v.sun_dir.length() - 1.0).abs() < 1e-6);
    /// ```
    pub fn new(view: Mat4, proj: Mat4) -> Self {
        Self {
            view,
            proj,
            sun_dir: Vec3::new(0.45, 0.85, 0.55).normalize(),
            sun_color: Vec3::new(1.0, 0.95, 0.85) * 1.1,
            ambient: 0.32,
        }
    }
}
