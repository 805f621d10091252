//! Main-world upkeep: each collider's motion over the frame, and 3D
//! cameras whose depth the water can read.

use bevy::camera::Camera3dDepthTextureUsage;
use bevy::prelude::*;
use bevy::render::render_resource::TextureUsages;

use crate::components::ColliderMotion;

/// After transforms propagate: the frame's start and end of every
/// collider, and the velocity between (zero on its first frame or a
/// paused one).
pub fn track_motion(
    time: Res<Time<Virtual>>,
    mut q: Query<(&GlobalTransform, &mut ColliderMotion)>,
) {
    let dt = time.delta_secs();
    for (transform, mut motion) in &mut q {
        let (_, rotation, translation) = transform.to_scale_rotation_translation();
        let start = motion.end;
        let (velocity, angular_velocity) = match start {
            Some((p, r)) if dt > 0.0 => (
                (translation - p) / dt,
                (rotation * r.inverse()).to_scaled_axis() / dt,
            ),
            _ => (Vec3::ZERO, Vec3::ZERO),
        };
        *motion = ColliderMotion {
            start: start.or(Some((translation, rotation))),
            end: Some((translation, rotation)),
            velocity,
            angular_velocity,
        };
    }
}

/// The water reads each 3D camera's depth: a new camera's depth texture is
/// made bindable (Bevy makes it a render attachment only).
pub fn bindable_depth(mut cameras: Query<&mut Camera3d, Added<Camera3d>>) {
    for mut camera in &mut cameras {
        let usage = TextureUsages::from(camera.depth_texture_usages);
        camera.depth_texture_usages =
            Camera3dDepthTextureUsage::from(usage | TextureUsages::TEXTURE_BINDING);
    }
}
