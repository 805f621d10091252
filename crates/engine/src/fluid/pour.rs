//! The pour key (F, held in interaction mode): a nozzle where the cursor's
//! ray enters the container, aimed along the ray, added to the level's
//! emitters while the key is down.

use glam::Vec3;
use onde_sph::{Aabb, Emitter, FluidParams};

use crate::camera::Ray;

/// The pour's speed out of the nozzle (m/s).
pub const POUR_SPEED: f32 = 1.5;
/// The pour's radius in spacings.
pub const POUR_SPACINGS: f32 = 3.0;

/// The nozzle for a pour along `ray` into the container of `params`, at
/// `time` (the fluid's): where the ray enters the box (or at its origin,
/// inside it), moved in by its radius and a spacing so the whole disc is
/// inside; `None` where the ray misses the box.
pub fn pour_emitter(params: &FluidParams, ray: &Ray, time: f64) -> Option<Emitter> {
    let s = params.particle_spacing;
    let c = params.container;
    let radius = (POUR_SPACINGS * s).min(0.5 * c.size().min_element() - 1.5 * s);
    if radius < 0.5 * s {
        return None;
    }
    let dir = ray.dir.normalize_or_zero();
    let t = entry(&c, ray.origin, dir)?;
    let inset = Vec3::splat(radius + 1.01 * s);
    let inner = Aabb::new(c.min + inset, c.max - inset);
    let mouth = (ray.origin + dir * (t + radius + s)).clamp(inner.min, inner.max);
    Some(Emitter {
        position: mouth,
        direction: dir,
        radius,
        speed: POUR_SPEED,
        start: time as f32,
        stop: None,
    })
}

/// Where the ray from `o` along `d` enters `b` (0 from inside), by slabs.
fn entry(b: &Aabb, o: Vec3, d: Vec3) -> Option<f32> {
    if d == Vec3::ZERO {
        return None;
    }
    let inv = d.recip();
    let (t0, t1) = ((b.min - o) * inv, (b.max - o) * inv);
    let near = t0.min(t1).max_element();
    let far = t0.max(t1).min_element();
    (far >= near.max(0.0)).then_some(near.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pour_looking_down_into_the_tank_starts_inside_it() {
        let params = FluidParams::default();
        let ray = Ray::new(Vec3::new(0.8, 2.0, 0.4), Vec3::NEG_Y);
        let e = pour_emitter(&params, &ray, 1.0).unwrap();
        e.validate(0, &params).unwrap();
        assert!(e.position.y < 1.0 && e.position.y > 0.8, "{:?}", e.position);
        let away = Ray::new(Vec3::new(0.8, 2.0, 0.4), Vec3::Y);
        assert!(pour_emitter(&params, &away, 1.0).is_none());
    }
}
