//! Water that comes and goes: emitters (disc nozzles), sinks (boxes that
//! remove what enters them) and open container faces (outflows), and the
//! living particle count they change. Both backends place an emitter's
//! layers from the same schedule ([`EmitterRuns`]), so the GPU and the CPU
//! are offered the same points at the same sub-steps; each keeps a point
//! only where no particle lies closer than [`EMIT_CLEARANCE`] spacings.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::{Aabb, FluidError, FluidParams};

/// A point is emitted only where no particle lies closer than this many
/// spacings. Below one, because the layer emitted before it has moved only
/// one layer pitch (one spacing or a little more, [`Emitter`]) and gravity
/// may have slowed it (an upward jet of 1 m/s at 1 cm loses 5 % of a
/// spacing); far enough above the lattice's own packing that a point in
/// occupied water is always refused.
pub const EMIT_CLEARANCE: f32 = 0.9;
/// Most points offered in one sub-step, over all emitters: the candidate
/// buffer's size per sub-step. An emitter set whose layers exceed it is
/// refused.
pub const MAX_EMIT_POINTS: usize = 4096;
/// Points one frame offers at most (the candidate buffer's size): a layer
/// that would pass it is dropped, on both backends alike.
pub const FRAME_POINTS: usize = 8 * MAX_EMIT_POINTS;
/// Most sinks: they share the colliders' uniform array with them.
pub const MAX_SINKS: usize = 16;

/// A face of the container.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Face {
    /// The face at `min.x`.
    MinX,
    /// The face at `max.x`.
    MaxX,
    /// The face at `min.y` (the floor, under gravity along −y).
    MinY,
    /// The face at `max.y`.
    MaxY,
    /// The face at `min.z`.
    MinZ,
    /// The face at `max.z`.
    MaxZ,
}

impl Face {
    /// All six, in bit order.
    pub const ALL: [Face; 6] = [
        Face::MinX,
        Face::MaxX,
        Face::MinY,
        Face::MaxY,
        Face::MinZ,
        Face::MaxZ,
    ];
    fn bit(self) -> u8 {
        1 << Self::ALL.iter().position(|f| *f == self).unwrap_or(0)
    }
}

/// The container faces that are outflows: a particle that crosses one is
/// removed, not stopped, and the face is no wall (no density, pressure or
/// adhesion from it). Written in a level as a list, `open: [MinX, MaxZ]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "Vec<Face>", into = "Vec<Face>")]
pub struct OpenFaces(u8);

impl OpenFaces {
    /// No open face: a closed box.
    pub const NONE: OpenFaces = OpenFaces(0);
    /// These faces open.
    pub fn new(faces: &[Face]) -> Self {
        Self(faces.iter().fold(0, |b, f| b | f.bit()))
    }
    /// Whether `face` is open.
    pub fn contains(&self, face: Face) -> bool {
        self.0 & face.bit() != 0
    }
    /// Whether every face is closed.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }
    /// The open faces, in [`Face::ALL`] order.
    pub fn faces(&self) -> Vec<Face> {
        Face::ALL
            .into_iter()
            .filter(|f| self.contains(*f))
            .collect()
    }
    /// The container's planes as walls: an open face is moved far outside,
    /// so its wall terms vanish and the constraint never stops a particle
    /// there. Returns (min, max).
    pub(crate) fn wall_box(&self, container: &Aabb) -> (Vec3, Vec3) {
        const FAR: f32 = 1e6;
        let (mut lo, mut hi) = (container.min, container.max);
        for axis in 0..3 {
            if self.contains(Face::ALL[2 * axis]) {
                lo[axis] -= FAR;
            }
            if self.contains(Face::ALL[2 * axis + 1]) {
                hi[axis] += FAR;
            }
        }
        (lo, hi)
    }
}

impl From<Vec<Face>> for OpenFaces {
    fn from(faces: Vec<Face>) -> Self {
        Self::new(&faces)
    }
}

impl From<OpenFaces> for Vec<Face> {
    fn from(open: OpenFaces) -> Self {
        open.faces()
    }
}

/// A disc nozzle: from `start` to `stop` seconds of simulated time it
/// emits layers of particles at the rest spacing across a disc of `radius`
/// around `position`, moving at `speed` along `direction`. The layers'
/// pitch is chosen so the volume rate is exactly π r² v (each layer's
/// points × s³ per pitch of travel): one spacing or a little more.
///
/// ```
/// use glam::Vec3;
/// let tap = onde_sph::Emitter {
///     position: Vec3::new(0.5, 0.8, 0.3),
///     direction: Vec3::NEG_Y,
///     radius: 0.04,
///     speed: 1.0,
///     start: 0.0,
///     stop: None,
/// };
/// assert!((tap.volume_rate() - std::f32::consts::PI * 0.04 * 0.04).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Emitter {
    /// The disc's centre (m), inside the container.
    pub position: Vec3,
    /// Where the water goes (any length but zero).
    pub direction: Vec3,
    /// The disc's radius (m).
    pub radius: f32,
    /// The water's speed out of the nozzle (m/s).
    pub speed: f32,
    /// When it opens (s of simulated time).
    #[serde(default)]
    pub start: f32,
    /// When it closes (s); `None`: never.
    #[serde(default)]
    pub stop: Option<f32>,
}

impl Emitter {
    /// Volume per second while open, π r² v (m³/s).
    pub fn volume_rate(&self) -> f32 {
        std::f32::consts::PI * self.radius * self.radius * self.speed
    }

    /// Whether it is open at `t`.
    pub fn open_at(&self, t: f64) -> bool {
        t >= self.start as f64 && self.stop.is_none_or(|s| t < s as f64)
    }

    /// Checks it against `params`, naming emitter `index` and the field.
    pub fn validate(&self, index: usize, params: &FluidParams) -> Result<(), FluidError> {
        let bad = |field: &'static str, reason: String| FluidError::InvalidEmitter {
            index,
            field,
            reason,
        };
        if !self.position.is_finite() {
            return Err(bad("position", "must be finite".into()));
        }
        if !(self.direction.is_finite() && self.direction.length() > 1e-6) {
            return Err(bad(
                "direction",
                format!("{} must be finite and not of length 0", self.direction),
            ));
        }
        let s = params.particle_spacing;
        if !(self.radius.is_finite() && self.radius >= 0.5 * s && self.radius <= 1.0) {
            return Err(bad(
                "radius",
                format!(
                    "{} m is outside {} ..= 1 m (half a spacing at least)",
                    self.radius,
                    0.5 * s
                ),
            ));
        }
        if !(self.speed.is_finite() && self.speed > 0.0 && self.speed <= 20.0) {
            return Err(bad(
                "speed",
                format!("{} m/s is outside (0, 20] m/s", self.speed),
            ));
        }
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err(bad("start", format!("{} s must be >= 0", self.start)));
        }
        if let Some(stop) = self.stop
            && !(stop.is_finite() && stop > self.start)
        {
            return Err(bad("stop", format!("{stop} s must be after start")));
        }
        // the whole disc, and a spacing around it, inside the container
        let c = params.container;
        let reach = Vec3::splat(self.radius + s);
        if !(self.position - reach).cmpge(c.min).all()
            || !(self.position + reach).cmple(c.max).all()
        {
            return Err(bad(
                "position",
                format!(
                    "the disc of radius {} m around {} must lie a spacing inside the container {} .. {}",
                    self.radius, self.position, c.min, c.max
                ),
            ));
        }
        if disc_pattern(self.radius, s).len() > MAX_EMIT_POINTS {
            return Err(bad(
                "radius",
                format!(
                    "a layer of {} m at this spacing is more than {MAX_EMIT_POINTS} particles",
                    self.radius
                ),
            ));
        }
        Ok(())
    }
}

/// Checks a sink box.
pub(crate) fn validate_sink(
    index: usize,
    sink: &Aabb,
    params: &FluidParams,
) -> Result<(), FluidError> {
    let bad = |reason: String| FluidError::InvalidSink { index, reason };
    if !(sink.min.is_finite() && sink.max.is_finite()) {
        return Err(bad("min and max must be finite".into()));
    }
    if !sink.size().cmpgt(Vec3::ZERO).all() {
        return Err(bad(format!(
            "max {} must exceed min {} on every axis",
            sink.max, sink.min
        )));
    }
    let c = params.container;
    if sink.max.cmplt(c.min).any() || sink.min.cmpgt(c.max).any() {
        return Err(bad(format!(
            "{} .. {} is outside the container {} .. {}",
            sink.min, sink.max, c.min, c.max
        )));
    }
    Ok(())
}

/// Checks a set of emitters and sinks together against `params`, as
/// [`crate::Fluid::set_emitters`] and [`crate::Fluid::set_sinks`] do
/// (level files are checked with it before any fluid exists).
pub fn check_flow(
    emitters: &[Emitter],
    sinks: &[Aabb],
    params: &FluidParams,
) -> Result<(), FluidError> {
    validate_flow(emitters, sinks, params)
}

pub(crate) fn validate_flow(
    emitters: &[Emitter],
    sinks: &[Aabb],
    params: &FluidParams,
) -> Result<(), FluidError> {
    if (!emitters.is_empty() || !sinks.is_empty()) && params.solver != crate::Solver::Dfsph {
        return Err(FluidError::InvalidParameter {
            name: "emitters",
            value: format!("{} emitters, {} sinks", emitters.len(), sinks.len()),
            allowed: "none with solver Wcsph (emitters and sinks run in the DFSPH solver)",
        });
    }
    for (i, e) in emitters.iter().enumerate() {
        e.validate(i, params)?;
    }
    let points: usize = emitters
        .iter()
        .map(|e| disc_pattern(e.radius, params.particle_spacing).len())
        .sum();
    if points > MAX_EMIT_POINTS {
        return Err(FluidError::InvalidEmitter {
            index: emitters.len() - 1,
            field: "radius",
            reason: format!(
                "the emitters' layers hold {points} particles together, more than {MAX_EMIT_POINTS}"
            ),
        });
    }
    if sinks.len() > MAX_SINKS {
        return Err(FluidError::InvalidSink {
            index: MAX_SINKS,
            reason: format!("{} sinks, at most {MAX_SINKS}", sinks.len()),
        });
    }
    for (i, s) in sinks.iter().enumerate() {
        validate_sink(i, s, params)?;
    }
    Ok(())
}

/// The particles alive, and the totals since the fluid was made:
/// `alive == initial + emitted - removed` at every frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Population {
    /// Particles in the fluid now.
    pub alive: u32,
    /// Particles emitted since the start.
    pub emitted: u32,
    /// Particles removed (by sinks and open faces) since the start.
    pub removed: u32,
}

/// The offsets of one layer's points in the disc's plane, in units of the
/// spacing: the square lattice's points by distance from the centre, whole
/// rings at a time, until their area (one s² each) reaches π r². So the
/// layer pitch N s³ / (π r²) is a spacing or a little more, never less.
pub(crate) fn disc_pattern(radius: f32, s: f32) -> Vec<[i32; 2]> {
    let target = std::f32::consts::PI * (radius / s).powi(2);
    let reach = (radius / s).ceil() as i32 + 2;
    let mut points: Vec<[i32; 2]> = (-reach..=reach)
        .flat_map(|i| (-reach..=reach).map(move |j| [i, j]))
        .collect();
    points.sort_by_key(|[i, j]| (i * i + j * j, *i, *j));
    let mut out = Vec::new();
    let mut k = 0;
    while k < points.len() {
        let ring = points[k][0].pow(2) + points[k][1].pow(2);
        while k < points.len() && points[k][0].pow(2) + points[k][1].pow(2) == ring {
            out.push(points[k]);
            k += 1;
        }
        if out.len() as f32 >= target {
            break;
        }
    }
    out
}

/// One point offered to the fluid: where, and how fast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Candidate {
    pub position: Vec3,
    pub velocity: Vec3,
}

/// One emitter and how far its water has run since its last layer.
#[derive(Clone, Debug)]
struct Run {
    emitter: Emitter,
    /// World-space offsets of a layer's points from the centre.
    offsets: Vec<Vec3>,
    /// Travel between layers (m).
    pitch: f32,
    /// Travel since the last layer (m).
    advanced: f32,
}

/// The emitters' schedule, the same on both backends: which points each
/// sub-step offers.
#[derive(Clone, Debug, Default)]
pub(crate) struct EmitterRuns {
    runs: Vec<Run>,
}

impl EmitterRuns {
    /// Replaces the emitters; one already running keeps its schedule, and
    /// so does one moved or turned in the same place of the list (a pour
    /// that follows the cursor).
    pub fn set(&mut self, emitters: &[Emitter], spacing: f32) {
        let old = std::mem::take(&mut self.runs);
        self.runs = emitters
            .iter()
            .enumerate()
            .map(|(i, e)| {
                if let Some(r) = old.iter().find(|r| r.emitter == *e) {
                    return r.clone();
                }
                let kept = old
                    .get(i)
                    .filter(|r| r.emitter.radius == e.radius && r.emitter.speed == e.speed)
                    .map_or(0.0, |r| r.advanced);
                let dir = e.direction.normalize();
                let (u, w) = dir.any_orthonormal_pair();
                let pattern = disc_pattern(e.radius, spacing);
                let area = std::f32::consts::PI * e.radius * e.radius;
                Run {
                    emitter: *e,
                    offsets: pattern
                        .iter()
                        .map(|[i, j]| (u * *i as f32 + w * *j as f32) * spacing)
                        .collect(),
                    pitch: pattern.len() as f32 * spacing.powi(3) / area,
                    advanced: kept,
                }
            })
            .collect();
    }

    /// The emitters in use.
    pub fn emitters(&self) -> Vec<Emitter> {
        self.runs.iter().map(|r| r.emitter).collect()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The fastest nozzle (m/s), for the time step.
    pub fn max_speed(&self) -> f32 {
        self.runs
            .iter()
            .map(|r| r.emitter.speed)
            .fold(0.0, f32::max)
    }

    /// Advances the schedule over the sub-step [t0, t0 + dt] and appends
    /// the points of every layer due in it (each a layer pitch behind the
    /// one before, the newest at the distance its water has run since it
    /// was due).
    pub fn substep(&mut self, t0: f64, dt: f32, out: &mut Vec<Candidate>) {
        let t1 = t0 + dt as f64;
        for r in &mut self.runs {
            let e = r.emitter;
            let from = t0.max(e.start as f64);
            let to = e.stop.map_or(t1, |s| t1.min(s as f64));
            if to <= from {
                continue;
            }
            r.advanced += e.speed * (to - from) as f32;
            let dir = e.direction.normalize();
            while r.advanced >= r.pitch {
                r.advanced -= r.pitch;
                if out.len() + r.offsets.len() > MAX_EMIT_POINTS {
                    continue; // more than a sub-step holds: this layer is skipped
                }
                let centre = e.position + dir * r.advanced;
                out.extend(r.offsets.iter().map(|o| Candidate {
                    position: centre + *o,
                    velocity: dir * e.speed,
                }));
            }
        }
    }
}

/// One frame's points: all of them, and (first, count) per sub-step.
#[derive(Clone, Debug, Default)]
pub(crate) struct FramePoints {
    pub points: Vec<Candidate>,
    pub spans: Vec<(u32, u32)>,
}

impl EmitterRuns {
    /// The points of a frame of `count` sub-steps of `dt` from time `t`.
    /// The first sub-step a fluid ever takes (`grid_ready` false) has no
    /// grid to test its points against: they are dropped, and `grid_ready`
    /// is set.
    pub fn plan_frame(
        &mut self,
        t: f64,
        count: u32,
        dt: f32,
        grid_ready: &mut bool,
    ) -> FramePoints {
        let mut frame = FramePoints::default();
        let mut layer = Vec::new();
        for s in 0..count {
            let first = frame.points.len();
            layer.clear();
            self.substep(t + s as f64 * dt as f64, dt, &mut layer);
            if *grid_ready && first + layer.len() <= FRAME_POINTS {
                frame.points.extend_from_slice(&layer);
            }
            frame
                .spans
                .push((first as u32, (frame.points.len() - first) as u32));
            *grid_ready = true;
        }
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_covers_its_area_with_whole_rings() {
        for r in [0.5f32, 1.0, 1.5, 2.0, 2.9, 3.0, 5.0, 7.3] {
            let n = disc_pattern(r, 1.0).len() as f32;
            let area = std::f32::consts::PI * r * r;
            assert!(n >= area, "r {r}: {n} points for {area}");
            // the pitch N s³ / (π r²): within 1.6 spacings from r = 1 (5
            // points for π), 1.3 from r = 1.5
            if r >= 1.0 {
                let most = if r >= 1.5 { 1.3 } else { 1.6 };
                assert!(n / area < most, "r {r}: pitch {}", n / area);
            }
        }
    }

    #[test]
    fn the_schedule_emits_the_volume_rate() {
        let e = Emitter {
            position: Vec3::new(0.5, 0.5, 0.5),
            direction: Vec3::new(0.0, -2.0, 0.0),
            radius: 0.05,
            speed: 1.5,
            start: 0.1,
            stop: Some(1.1),
        };
        let s = 0.01;
        let mut runs = EmitterRuns::default();
        runs.set(&[e], s);
        let mut points = Vec::new();
        let dt = 0.002;
        for k in 0..1000 {
            let mut layer = Vec::new();
            runs.substep(k as f64 * dt as f64, dt, &mut layer);
            points.extend(layer);
        }
        let volume = points.len() as f32 * s * s * s;
        let expected = e.volume_rate() * 1.0;
        assert!(
            (volume / expected - 1.0).abs() < 0.01,
            "{volume} vs {expected}"
        );
        assert!(
            points
                .iter()
                .all(|c| (c.velocity - Vec3::new(0.0, -1.5, 0.0)).length() < 1e-6)
        );
    }

    #[test]
    fn open_faces_move_their_walls_away() {
        let c = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let open = OpenFaces::new(&[Face::MaxX, Face::MinY]);
        let (lo, hi) = open.wall_box(&c);
        assert_eq!((lo.x, lo.z, hi.y, hi.z), (0.0, 0.0, 1.0, 1.0));
        assert!(hi.x > 1e5 && lo.y < -1e5);
        assert_eq!(open.faces(), vec![Face::MaxX, Face::MinY]);
    }
}
