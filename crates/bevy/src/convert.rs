//! Bevy's glam and Onde's are different versions: values cross as arrays.

use bevy::math::{Mat4, Quat, Vec3};

/// An Onde vector in Bevy's types.
pub fn from_onde(v: onde_glam::Vec3) -> Vec3 {
    Vec3::from_array(v.to_array())
}

/// A Bevy vector in Onde's types.
pub fn to_onde(v: Vec3) -> onde_glam::Vec3 {
    onde_glam::Vec3::from_array(v.to_array())
}

/// A Bevy rotation in Onde's types.
pub fn quat_to_onde(q: Quat) -> onde_glam::Quat {
    onde_glam::Quat::from_array(q.to_array())
}

/// A Bevy matrix in Onde's types.
pub fn mat_to_onde(m: Mat4) -> onde_glam::Mat4 {
    onde_glam::Mat4::from_cols_array(&m.to_cols_array())
}

/// An Onde matrix in Bevy's types.
pub fn mat_from_onde(m: onde_glam::Mat4) -> Mat4 {
    Mat4::from_cols_array(&m.to_cols_array())
}
