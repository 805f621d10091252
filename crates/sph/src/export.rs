//! Particle export as binary little-endian PLY (ParaView, Blender and
//! splashsurf read it): one vertex per particle, float properties
//! `x y z vx vy vz density pressure`, the simulated time in a header comment.
//! Files are written through [`crate::output`] (a temporary name, then a
//! rename), so a failed write never leaves half a file.

use std::io::{self, BufRead, Read, Write};
use std::path::Path;

use glam::Vec3;

use crate::ParticleState;

const PROPERTIES: [&str; 8] = ["x", "y", "z", "vx", "vy", "vz", "density", "pressure"];
const STRIDE: usize = 4 * PROPERTIES.len();

/// Writes the PLY to any writer.
pub fn write_ply(mut out: impl Write, particles: &[ParticleState], time: f64) -> io::Result<()> {
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment onde time {time:.9}\nelement vertex {}\n",
        particles.len()
    );
    for p in PROPERTIES {
        header.push_str(&format!("property float {p}\n"));
    }
    header.push_str("end_header\n");
    out.write_all(header.as_bytes())?;
    let mut body = Vec::with_capacity(particles.len() * STRIDE);
    for p in particles {
        let values = [
            p.position.x,
            p.position.y,
            p.position.z,
            p.velocity.x,
            p.velocity.y,
            p.velocity.z,
            p.density,
            p.pressure,
        ];
        for v in values {
            body.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.write_all(&body)?;
    out.flush()
}

/// Writes `path` safely ([`crate::output`]: a temporary file in the same
/// folder, then a rename).
pub fn write_ply_file(path: &Path, particles: &[ParticleState], time: f64) -> io::Result<()> {
    let mut out = crate::output::OutputPath::check(path)?.create()?;
    write_ply(&mut out, particles, time)?;
    out.commit()
}

/// Reads back a file written by [`write_ply`]: the particles and the time
/// from the comment. Files from before pressure was stored (7 properties)
/// read with pressure 0.
pub fn read_ply(mut input: impl BufRead) -> io::Result<(Vec<ParticleState>, f64)> {
    let bad = |m: &str| io::Error::new(io::ErrorKind::InvalidData, m.to_string());
    let mut count = None;
    let mut time = 0.0;
    let mut properties = Vec::new();
    let mut magic = String::new();
    input.read_line(&mut magic)?;
    if magic.trim_end() != "ply" {
        return Err(bad("not a PLY file (no `ply` first line)"));
    }
    loop {
        let mut line = String::new();
        if input.read_line(&mut line)? == 0 {
            return Err(bad("PLY header ends early"));
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => break,
            ["format", f, _] if *f != "binary_little_endian" => {
                return Err(bad("not binary little-endian"));
            }
            ["comment", "onde", "time", t] => time = t.parse().map_err(|_| bad("bad time"))?,
            ["element", "vertex", n] => {
                count = Some(n.parse::<usize>().map_err(|_| bad("bad count"))?)
            }
            ["property", "float", name] => properties.push(name.to_string()),
            _ => {}
        }
    }
    let stride = match properties.len() {
        8 if properties == PROPERTIES => STRIDE,
        7 if properties == PROPERTIES[..7] => 28,
        _ => return Err(bad("unexpected vertex properties")),
    };
    let count = count.ok_or_else(|| bad("no vertex element"))?;
    let len = count
        .checked_mul(stride)
        .ok_or_else(|| bad("vertex count too large"))?;
    // read what is there, not what the header claims: a wrong count is an
    // error, not an allocation of its size
    let mut body = Vec::new();
    input.take(len as u64).read_to_end(&mut body)?;
    if body.len() != len {
        return Err(bad(&format!(
            "the header says {count} vertices, the file holds {} bytes of {len}",
            body.len()
        )));
    }
    let particles = body
        .chunks_exact(stride)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes(c[4 * i..4 * i + 4].try_into().unwrap());
            ParticleState {
                position: Vec3::new(f(0), f(1), f(2)),
                velocity: Vec3::new(f(3), f(4), f(5)),
                density: f(6),
                pressure: if stride == STRIDE { f(7) } else { 0.0 },
            }
        })
        .collect();
    Ok((particles, time))
}

/// Aggregate measures of a particle set, as the stats lines report them.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Summary {
    /// Particles measured.
    pub count: usize,
    /// Mean compression max(ρ − ρ0, 0) / ρ0: how far the fluid is from
    /// incompressible. A free surface's deficit (ρ < ρ0 because half the
    /// kernel is empty) is not counted, as in the SPH literature.
    pub mean_density_error: f64,
    /// Max compression max(ρ − ρ0, 0) / ρ0.
    pub max_density_error: f64,
    /// Largest particle speed (m/s).
    pub max_speed: f64,
    /// J.
    pub kinetic_energy: f64,
    /// Pa: the solver's pressure (DFSPH: κρ² of both solves; WCSPH: k(ρ − ρ0)).
    pub mean_pressure: f64,
    /// Largest pressure (Pa).
    pub max_pressure: f64,
}

impl Summary {
    /// The measures of `particles`, each of `mass` (kg), against the rest
    /// density `rest_density` (kg/m³).
    pub fn of(particles: &[ParticleState], mass: f32, rest_density: f32) -> Self {
        let mut s = Summary {
            count: particles.len(),
            ..Default::default()
        };
        for p in particles {
            let err = ((p.density - rest_density) / rest_density).max(0.0) as f64;
            s.mean_density_error += err;
            s.max_density_error = s.max_density_error.max(err);
            let v2 = p.velocity.length_squared() as f64;
            s.max_speed = s.max_speed.max(v2.sqrt());
            s.kinetic_energy += 0.5 * mass as f64 * v2;
            s.mean_pressure += p.pressure as f64;
            s.max_pressure = s.max_pressure.max(p.pressure as f64);
        }
        s.mean_density_error /= particles.len().max(1) as f64;
        s.mean_pressure /= particles.len().max(1) as f64;
        s
    }
}
