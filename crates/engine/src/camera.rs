//! The first-person camera: right-handed, Y up, yaw 0 looking along −Z,
//! wgpu's 0..1 depth (glam's `perspective_rh`).

use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};

use crate::input::InputState;
use crate::level::CameraStart;

/// Highest pitch up or down: the camera never flips over the poles.
pub const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0;

/// A half line: `origin + t * dir`, `dir` of unit length, `t ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
}

impl Ray {
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir: dir.normalize(),
        }
    }
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye (m).
    pub position: Vec3,
    /// Heading (rad): 0 looks along −Z, π/2 along +X.
    pub yaw: f32,
    /// Above the horizon (rad), within ±[`MAX_PITCH`].
    pub pitch: f32,
    /// Vertical field of view (rad).
    pub fov_y: f32,
    /// Near and far planes (m).
    pub near: f32,
    pub far: f32,
    /// Movement speed (m/s).
    pub speed: f32,
    /// Turn per mouse count (rad).
    pub sensitivity: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            position: Vec3::new(0.0, 1.0, 3.0),
            yaw: 0.0,
            pitch: 0.0,
            fov_y: 60f32.to_radians(),
            near: 0.02,
            far: 200.0,
            speed: 1.5,
            sensitivity: 0.0025,
        }
    }
}

impl Camera {
    pub fn from_start(start: &CameraStart) -> Self {
        Self {
            position: start.position,
            yaw: start.yaw_deg.to_radians(),
            pitch: start.pitch_deg.to_radians().clamp(-MAX_PITCH, MAX_PITCH),
            ..Self::default()
        }
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(sy * cp, sp, -cy * cp)
    }

    /// Unit vector to the right, always horizontal.
    pub fn right(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        Vec3::new(cy, 0.0, sy)
    }

    /// Unit vector up in view space.
    pub fn up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    /// World → view.
    pub fn view(&self) -> Mat4 {
        Mat4::look_to_rh(self.position, self.forward(), Vec3::Y)
    }

    /// View → clip, depth 0 at `near` and 1 at `far`.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y, aspect.max(1e-4), self.near, self.far)
    }

    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Turns by `delta` radians (x: yaw to the right, y: pitch down),
    /// clamping the pitch.
    pub fn rotate(&mut self, delta: Vec2) {
        self.yaw = (self.yaw + delta.x).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch - delta.y).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// One frame of `dt` seconds: turns by the mouse motion gathered in
    /// `input` (a displacement, not a rate: it is used once, the caller
    /// clears it) plus the arrow keys, and moves at `speed` (m/s) along the
    /// held directions. Moving twice by dt/2 equals moving once by dt.
    pub fn update(&mut self, input: &InputState, dt: f32) {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        self.rotate(input.look * self.sensitivity + input.turn_axis() * TURN_RATE * dt);
        let flat_forward = Vec3::new(self.yaw.sin(), 0.0, -self.yaw.cos());
        let axis = input.move_axis();
        let dir = flat_forward * axis.z + self.right() * axis.x + Vec3::Y * axis.y;
        if dir.length_squared() > 0.0 {
            let boost = if input.fast { 3.0 } else { 1.0 };
            self.position += dir.normalize() * self.speed * boost * dt;
        }
    }

    /// The ray from the eye through pixel (`px`, `py`) of a `width` ×
    /// `height` viewport (pixels from the top left; use +0.5 for centres).
    pub fn ray_from_screen(&self, px: f32, py: f32, width: u32, height: u32) -> Ray {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let ndc = Vec2::new(2.0 * px / w - 1.0, 1.0 - 2.0 * py / h);
        let inv = self.view_proj(w / h).inverse();
        let near = inv * ndc.extend(0.0).extend(1.0);
        let far = inv * ndc.extend(1.0).extend(1.0);
        let near = near.xyz() / near.w;
        let far = far.xyz() / far.w;
        Ray::new(self.position, far - near)
    }

    /// Where a world point lands on a `width` × `height` viewport, in
    /// pixels from the top left; `None` behind the eye.
    pub fn world_to_screen(&self, p: Vec3, width: u32, height: u32) -> Option<Vec2> {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let clip = self.view_proj(w / h) * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.xy() / clip.w;
        Some(Vec2::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h))
    }
}

/// Arrow-key turn rate (rad/s).
pub const TURN_RATE: f32 = 1.5;
