//! A dynamic body's state as `--stats` reports it.

use glam::{Quat, Vec3};

/// One dynamic body's state, as `--stats` reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyState {
    pub name: String,
    pub position: Vec3,
    /// Unit quaternion (x, y, z, w), body → world.
    pub orientation: Quat,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    /// kg: its own, without the water it carries along.
    pub mass: f32,
    /// The fluid's mean force on it now acting (N).
    pub fluid_force: Vec3,
}

impl BodyState {
    /// A JSON object.
    pub fn json(&self) -> String {
        let a = |v: &[f32]| {
            v.iter()
                .map(|x| format!("{x:.6}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        format!(
            "{{\"name\":{},\"position\":[{}],\"orientation\":[{}],\"velocity\":[{}],\"angular_velocity\":[{}],\"fluid_force\":[{}]}}",
            json_string(&self.name),
            a(&self.position.to_array()),
            a(&self.orientation.to_array()),
            a(&self.velocity.to_array()),
            a(&self.angular_velocity.to_array()),
            a(&self.fluid_force.to_array()),
        )
    }
}

/// `s` as a JSON string (names are printable: the level checks them).
fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
