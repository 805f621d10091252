//! Rigid bodies: a level's dynamic entities integrated by rapier, with the
//! container's walls, the static and kinematic colliders as its obstacles,
//! and the fluid's force and torque (summed on the GPU, read back without a
//! stall) applied once a frame. The bodies' new poses and velocities become
//! the fluid's colliders for the frame's sub-steps. See `docs/physics.md`,
//! "Floating bodies".

use glam::{Quat, Vec3};
use onde_sph::{BodyForces, FluidParams};
use rapier3d::glamx;
use rapier3d::prelude::*;

use crate::level::{Body, MeshKind};
use crate::scene::{EntityId, Scene};

mod coupling;
pub mod measure;
mod shapes;
mod state;
mod world;

use shapes::drag_force;

pub use coupling::{Coupled, HeldForce, Push};

pub use state::BodyState;
pub use world::{BodyWorld, advance_bodies};

/// Thickness of the rapier walls around the container (m): thick enough
/// that no body crosses one in a frame.
pub const WALL: f32 = 1.0;
/// The longest rapier step (s): a frame is cut into steps this short, so
/// a ball thrown at the floor at 5 m/s sinks into it by about 1 mm before
/// the contact holds it (at one 1/60 s step: 6 mm).
const MAX_BODY_STEP: f32 = 1.0 / 240.0;

fn v(a: Vec3) -> glamx::Vec3 {
    glamx::Vec3::from_array(a.to_array())
}
fn g(a: glamx::Vec3) -> Vec3 {
    Vec3::from_array(a.to_array())
}
fn q(a: Quat) -> glamx::Quat {
    glamx::Quat::from_array(a.to_array())
}

/// The rapier world of a level.
pub struct Bodies {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    set: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    soft: SoftBodySet,
    ccd: CCDSolver,
    /// The fluid's gravity and rest density, followed each frame
    /// ([`Bodies::follow`]).
    gravity: Vec3,
    rest_density: f32,
    /// Dynamic entities, in the order of their fluid colliders.
    dynamic: Vec<(EntityId, RigidBodyHandle)>,
    kinematic: Vec<(EntityId, RigidBodyHandle)>,
    /// The fluid's force and torque held on each dynamic body.
    held: Vec<HeldForce>,
    /// Per body: impulse received from the fluid minus impulse applied
    /// (N s): what the body is still owed, for momentum budgets.
    owed: Vec<Vec3>,
    /// Per dynamic body: the water it carries along.
    added: Vec<AddedMass>,
}

/// The water a body carries along ([`Coupled::push`]: a slam's late
/// impulse bounces a plank back at about 0.16 of its speed instead of 2.1;
/// the raft test measures 0.28), and the momentum that held back.
#[derive(Clone, Copy, Debug)]
struct AddedMass {
    coupled: Coupled,
    /// m_a for this frame (kg).
    now: f32,
    /// The momentum it has held back so far, less the lag term's impulses
    /// (N s).
    withheld: Vec3,
}

/// The container as the bodies meet it: six slabs [`WALL`] thick just
/// outside its faces, as (centre, half sizes).
pub fn container_walls(container: onde_sph::Aabb) -> [(Vec3, Vec3); 6] {
    let (lo, hi) = (container.min, container.max);
    let (center, half) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
    std::array::from_fn(|i| {
        let (axis, side) = (i / 2, if i % 2 == 0 { -1.0 } else { 1.0 });
        let mut h = half + Vec3::splat(WALL);
        h[axis] = 0.5 * WALL;
        let mut c = center;
        c[axis] += side * (half[axis] + 0.5 * WALL);
        (c, h)
    })
}

/// A rapier collider for an entity's shape, if it has one.
fn shape(mesh: MeshKind) -> Option<ColliderBuilder> {
    match mesh {
        MeshKind::Box { half_extents: h } => Some(ColliderBuilder::cuboid(h.x, h.y, h.z)),
        MeshKind::Sphere { radius } => Some(ColliderBuilder::ball(radius)),
        MeshKind::Plane { .. } => None,
    }
}

impl Bodies {
    /// The bodies of `scene`: its dynamic entities, the colliders they meet
    /// (the static and movable colliders, the container's walls).
    pub fn new(scene: &Scene, params: &FluidParams) -> Self {
        let gravity = params.gravity;
        let mut set = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut dynamic = Vec::new();
        let mut kinematic = Vec::new();
        let mut added = Vec::new();
        for id in scene.dynamic_bodies() {
            let e = &scene.entities[id.0];
            let (Body::Dynamic { density }, Some(builder)) = (e.body, shape(e.mesh)) else {
                continue;
            };
            let body = RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(v(e.position), q(e.rotation)))
                .linvel(v(e.velocity))
                .angvel(v(e.angular_velocity))
                .ccd_enabled(true)
                .build();
            let handle = set.insert(body);
            let collider = builder.density(density).friction(0.6).build();
            added.push(AddedMass {
                coupled: Coupled::from_mass(collider.mass_properties(), density, e.mesh),
                now: 0.0,
                withheld: Vec3::ZERO,
            });
            colliders.insert_with_parent(collider, handle, &mut set);
            dynamic.push((id, handle));
        }
        for (i, e) in scene.entities.iter().enumerate() {
            if !e.collider || e.is_dynamic() {
                continue;
            }
            let Some(builder) = shape(e.mesh) else {
                continue;
            };
            let pose = Pose::from_parts(v(e.position), q(e.rotation));
            let body = if e.movable {
                RigidBodyBuilder::kinematic_position_based()
            } else {
                RigidBodyBuilder::fixed()
            };
            let handle = set.insert(body.pose(pose).build());
            colliders.insert_with_parent(builder.build(), handle, &mut set);
            if e.movable {
                kinematic.push((EntityId(i), handle));
            }
        }
        for (c, h) in container_walls(scene.container) {
            colliders.insert(
                ColliderBuilder::cuboid(h.x, h.y, h.z)
                    .translation(v(c))
                    .friction(0.6)
                    .build(),
            );
        }
        let held = vec![HeldForce::default(); dynamic.len()];
        let owed = vec![Vec3::ZERO; dynamic.len()];
        Self {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters::default(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            set,
            colliders,
            joints: ImpulseJointSet::new(),
            multibody: MultibodyJointSet::new(),
            soft: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            gravity,
            rest_density: params.rest_density,
            dynamic,
            kinematic,
            held,
            owed,
            added,
        }
    }

    /// Takes in what the fluid gave the bodies in a frame; each body holds
    /// the mean over it and the one before ([`HeldForce`]). Over a run every
    /// impulse is applied once (see [`Bodies::owed_impulses`]).
    pub fn receive(&mut self, forces: BodyForces) {
        if forces.simulated <= 0.0 || forces.bodies.len() != self.dynamic.len() {
            return;
        }
        for ((held, owed), now) in self.held.iter_mut().zip(&mut self.owed).zip(&forces.bodies) {
            held.receive(*now, forces.simulated);
            *owed += now.impulse;
        }
    }

    /// Per body, the impulse the fluid gave that has not been applied yet
    /// (N s); with the fluid's momentum and the bodies', it closes the
    /// momentum budget.
    pub fn owed_impulses(&self) -> &[Vec3] {
        &self.owed
    }

    /// Per body, the momentum its added mass has held back of the fluid's
    /// impulses so far, less what the lag term gave it (N s; the lag term
    /// is zero without gravity); with [`Bodies::owed_impulses`], the
    /// fluid's momentum and the bodies', it closes the momentum budget.
    pub fn withheld_momentum(&self) -> Vec<Vec3> {
        self.added.iter().map(|a| a.withheld).collect()
    }

    /// The fluid's force and torque now acting on each dynamic body.
    pub fn fluid_forces(&self) -> Vec<(Vec3, Vec3)> {
        self.held.iter().map(|h| (h.force, h.torque)).collect()
    }

    /// Takes the fluid's gravity and rest density, which the panel changes
    /// while the bodies run. Until 2026-12-22 the bodies kept the level's:
    /// with the gravity slider at −30 m/s² the dam break's ball weighed a
    /// third of what the water's buoyancy expected and leapt 0.4 m clear
    /// of the surface, over and over. A change of gravity wakes every body
    /// (one asleep on the floor would otherwise ignore gravity turned up).
    pub fn follow(&mut self, params: &FluidParams) {
        if params.gravity != self.gravity {
            for (_, handle) in &self.dynamic {
                if let Some(b) = self.set.get_mut(*handle) {
                    b.wake_up(true);
                }
            }
        }
        self.gravity = params.gravity;
        self.rest_density = params.rest_density;
    }

    /// Advances the bodies by `dt` simulated seconds under gravity, the
    /// fluid's held forces, contacts and the drag springs, and writes their
    /// poses and velocities into `scene`. Kinematic colliders follow the
    /// scene.
    pub fn step(&mut self, scene: &mut Scene, dt: f32) {
        // until the fluid's first answer the bodies hold still: one frame
        // of free fall into still water came back as a kick that threw a
        // plank of 500 kg/m³ 12 cm clear of the surface
        let waiting = self.held.first().is_none_or(|h| !h.ready());
        if dt <= 0.0 || !dt.is_finite() || self.dynamic.is_empty() || waiting {
            return;
        }
        for (id, handle) in &self.kinematic {
            if let (Some(e), Some(b)) = (scene.get(*id), self.set.get_mut(*handle)) {
                b.set_next_kinematic_position(Pose::from_parts(v(e.position), q(e.rotation)));
            }
        }
        let mut before = Vec::with_capacity(self.dynamic.len());
        for (((id, handle), held), (owed, added)) in self
            .dynamic
            .iter()
            .zip(&self.held)
            .zip(self.owed.iter_mut().zip(&mut self.added))
        {
            let (Some(e), Some(b)) = (scene.get(*id), self.set.get_mut(*handle)) else {
                before.push(None);
                continue;
            };
            before.push(Some(g(b.linvel())));
            *owed -= held.force * dt;
            let c = &added.coupled;
            let push = c.push(
                held,
                e.rotation,
                g(b.linvel()),
                self.gravity,
                self.rest_density,
                dt,
            );
            added.now = push.added_mass;
            let share = added.now / c.own;
            b.set_additional_mass_properties(
                MassProperties::with_principal_inertia_frame(
                    v(c.com),
                    added.now,
                    v(share * c.moments),
                    q(c.frame),
                ),
                false,
            );
            b.recompute_mass_properties_from_colliders(&self.colliders);
            b.reset_forces(false);
            b.reset_torques(false);
            let mut f = push.force;
            // the fluid never feels the lag's damping: the momentum budget
            // counts it
            added.withheld -= push.lag_force * dt;
            if let Some(target) = e.drag_target {
                f += drag_force(
                    b.mass(),
                    self.gravity * (c.own / b.mass()),
                    target - g(b.translation()),
                    g(b.linvel()),
                );
            }
            let wake = f.length_squared() > 0.0 || e.drag_target.is_some();
            b.add_force(v(f), wake);
            b.add_torque(v(push.torque), wake);
        }
        let steps = (dt / MAX_BODY_STEP).ceil().max(1.0);
        self.params.dt = dt / steps;
        for _ in 0..steps as u32 {
            self.pipeline.step(
                v(self.gravity),
                &self.params,
                &mut self.islands,
                &mut self.broad_phase,
                &mut self.narrow_phase,
                &mut self.set,
                &mut self.colliders,
                &mut self.joints,
                &mut self.multibody,
                &mut self.soft,
                &mut self.ccd,
                &(),
                &(),
            );
        }
        for (((id, handle), added), before) in self.dynamic.iter().zip(&mut self.added).zip(before)
        {
            let (Some(e), Some(b), Some(before)) =
                (scene.get_mut(*id), self.set.get(*handle), before)
            else {
                continue;
            };
            added.withheld += added.now * (g(b.linvel()) - before);
            // the fluid's sub-steps move the collider from here to there
            e.prev_position = e.position;
            e.position = g(b.translation());
            e.rotation = Quat::from_array(b.rotation().to_array()).normalize();
            e.velocity = g(b.linvel());
            e.angular_velocity = g(b.angvel());
        }
    }

    /// Each dynamic body's state, in collider order.
    pub fn states(&self, scene: &Scene) -> Vec<BodyState> {
        self.dynamic
            .iter()
            .zip(&self.held)
            .zip(&self.added)
            .filter_map(|(((id, _), held), added)| {
                let e = scene.get(*id)?;
                Some(BodyState {
                    name: e.name.clone(),
                    position: e.position,
                    orientation: e.rotation,
                    velocity: e.velocity,
                    angular_velocity: e.angular_velocity,
                    mass: added.coupled.own,
                    fluid_force: held.force,
                })
            })
            .collect()
    }
}
