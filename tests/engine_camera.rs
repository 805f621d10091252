//! Camera maths: matrices, frame-rate independent movement, pitch clamp,
//! screen rays.

use glam::{Vec2, Vec3, Vec4Swizzles};
use onde_engine::camera::{Camera, MAX_PITCH};
use onde_engine::{CameraStart, InputState};

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).length() < eps
}

fn cam() -> Camera {
    Camera {
        position: Vec3::new(1.0, 2.0, 3.0),
        yaw: 0.7,
        pitch: -0.3,
        ..Camera::default()
    }
}

#[test]
fn view_puts_forward_on_minus_z() {
    let c = cam();
    let p = c.position + c.forward() * 5.0;
    let v = c.view().transform_point3(p);
    assert!(close(v, Vec3::new(0.0, 0.0, -5.0), 1e-4), "{v}");
    let r = c.view().transform_point3(c.position + c.right());
    assert!(close(r, Vec3::X, 1e-4), "right maps to +X: {r}");
    let u = c.view().transform_point3(c.position + c.up());
    assert!(close(u, Vec3::Y, 1e-4), "up maps to +Y: {u}");
}

#[test]
fn yaw_zero_looks_down_minus_z_and_ninety_along_plus_x() {
    let mut c = Camera {
        pitch: 0.0,
        yaw: 0.0,
        ..Default::default()
    };
    assert!(close(c.forward(), -Vec3::Z, 1e-6));
    assert!(close(c.right(), Vec3::X, 1e-6));
    c.yaw = 90f32.to_radians();
    assert!(close(c.forward(), Vec3::X, 1e-6));
    let start = CameraStart {
        position: Vec3::ZERO,
        yaw_deg: 90.0,
        pitch_deg: -30.0,
    };
    let c = Camera::from_start(&start);
    assert!((c.pitch - (-30f32).to_radians()).abs() < 1e-6);
    assert!(c.forward().y < 0.0, "negative pitch looks down");
}

#[test]
fn projection_maps_near_to_0_and_far_to_1() {
    let c = cam();
    let proj = c.projection(16.0 / 9.0);
    for (z, depth) in [(c.near, 0.0), (c.far, 1.0)] {
        let clip = proj * glam::Vec4::new(0.3, -0.2, -z, 1.0);
        let d = clip.z / clip.w;
        assert!(
            (d - depth).abs() < 1e-5,
            "depth at {z} m = {d}, want {depth}"
        );
    }
    // halfway in view space is well past 0.5 in depth (perspective), still inside 0..1
    let mid = proj * glam::Vec4::new(0.0, 0.0, -(c.near + c.far) / 2.0, 1.0);
    let d = mid.z / mid.w;
    assert!(d > 0.5 && d < 1.0);
    // the view-projection of a point straight ahead is the screen centre
    let p = c.view_proj(1.5) * (c.position + c.forward() * 3.0).extend(1.0);
    assert!((p.xy() / p.w).length() < 1e-5);
}

#[test]
fn two_half_steps_equal_one_step() {
    let input = InputState {
        forward: true,
        right: true,
        up: true,
        ..Default::default()
    };
    let mut once = cam();
    once.update(&input, 0.1);
    let mut twice = cam();
    twice.update(&input, 0.05);
    twice.update(&input, 0.05);
    assert!(
        close(once.position, twice.position, 1e-5),
        "{} vs {}",
        once.position,
        twice.position
    );
    assert!(once.position != cam().position, "it moved");
    // turning with the arrow keys is a rate too
    let turn = InputState {
        turn_left: true,
        turn_down: true,
        ..Default::default()
    };
    let (mut once, mut twice) = (cam(), cam());
    once.update(&turn, 0.1);
    twice.update(&turn, 0.05);
    twice.update(&turn, 0.05);
    assert!((once.yaw - twice.yaw).abs() < 1e-5 && (once.pitch - twice.pitch).abs() < 1e-5);
    assert!(once.yaw != cam().yaw);
    // speed is in m/s
    let mut c = cam();
    let fwd = InputState {
        forward: true,
        ..Default::default()
    };
    c.update(&fwd, 2.0);
    assert!(((c.position - cam().position).length() - 2.0 * c.speed).abs() < 1e-4);
    // moving forward stays horizontal even when looking down
    assert!((c.position.y - cam().position.y).abs() < 1e-6);
}

#[test]
fn mouse_look_is_a_displacement_and_pitch_is_clamped() {
    let mut c = cam();
    let input = InputState {
        look: Vec2::new(0.0, -100_000.0),
        ..Default::default()
    };
    c.update(&input, 1.0 / 60.0);
    assert!(
        (c.pitch - MAX_PITCH).abs() < 1e-6,
        "pitch {} clamped up",
        c.pitch
    );
    assert!(c.forward().y < 1.0 && c.forward().y > 0.99);
    let down = InputState {
        look: Vec2::new(0.0, 100_000.0),
        ..Default::default()
    };
    c.update(&down, 1.0 / 60.0);
    assert!(
        (c.pitch + MAX_PITCH).abs() < 1e-6,
        "pitch {} clamped down",
        c.pitch
    );
    const { assert!(MAX_PITCH < std::f32::consts::FRAC_PI_2) };
    // the view never degenerates at the clamp
    assert!(c.view().is_finite());
    // looking right turns towards +X from yaw 0
    let mut c = Camera {
        yaw: 0.0,
        ..Default::default()
    };
    c.update(
        &InputState {
            look: Vec2::new(200.0, 0.0),
            ..Default::default()
        },
        0.0,
    );
    assert!(c.forward().x > 0.1);
}

#[test]
fn screen_rays_go_through_their_pixels() {
    let c = cam();
    let (w, h) = (640, 360);
    let centre = c.ray_from_screen(320.0, 180.0, w, h);
    assert!(close(centre.origin, c.position, 1e-6));
    assert!(
        close(centre.dir, c.forward(), 1e-4),
        "{} vs {}",
        centre.dir,
        c.forward()
    );
    // a pixel's ray projects back onto that pixel
    for (px, py) in [(10.0, 20.0), (600.0, 340.0), (320.0, 5.0)] {
        let ray = c.ray_from_screen(px, py, w, h);
        let s = c.world_to_screen(ray.at(4.0), w, h).unwrap();
        assert!(
            (s - Vec2::new(px, py)).length() < 0.05,
            "({px},{py}) -> {s}"
        );
    }
    // top of the screen looks up relative to the centre
    let top = c.ray_from_screen(320.0, 0.0, w, h);
    assert!(top.dir.dot(c.up()) > 0.0);
}
