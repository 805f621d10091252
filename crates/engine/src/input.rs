//! What the player is holding this frame, independent of winit.

use glam::{Vec2, Vec3};

/// Held movement keys and the mouse motion since the last frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputState {
    pub forward: bool,
    pub back: bool,
    pub left: bool,
    pub right: bool,
    pub up: bool,
    pub down: bool,
    pub turn_left: bool,
    pub turn_right: bool,
    pub turn_up: bool,
    pub turn_down: bool,
    /// Three times the speed (Ctrl held).
    pub fast: bool,
    /// Mouse motion since the last frame, in counts (x right, y down).
    pub look: Vec2,
}

impl InputState {
    /// x: right, y: up, z: forward; each −1, 0 or 1.
    pub fn move_axis(&self) -> Vec3 {
        let a = |p: bool, n: bool| p as i32 as f32 - n as i32 as f32;
        Vec3::new(
            a(self.right, self.left),
            a(self.up, self.down),
            a(self.forward, self.back),
        )
    }

    /// x: yaw right, y: pitch down; each −1, 0 or 1.
    pub fn turn_axis(&self) -> Vec2 {
        let a = |p: bool, n: bool| p as i32 as f32 - n as i32 as f32;
        Vec2::new(
            a(self.turn_right, self.turn_left),
            a(self.turn_down, self.turn_up),
        )
    }

    /// Forgets the held keys (when focus is lost or the mode changes).
    pub fn release_all(&mut self) {
        *self = Self::default();
    }
}
