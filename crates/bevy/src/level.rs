//! Onde's RON levels as a Bevy asset: `asset_server.load("dam_break.ron")`
//! gives an [`OndeLevel`], and an entity with a [`LevelScene`] of it spawns
//! the level's scene (its entities, colliders and bodies, and the fluid)
//! once it has loaded, and again when the file changes (hot reload). A
//! level with a mistake is refused with its file, line and column, and the
//! scene already spawned stays as it is.

use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use onde_engine::level::{Body, EntityDesc, Level, LevelError, MAX_LEVEL_BYTES, MeshKind};

use crate::components::{FluidBody, FluidCollider, FluidShape, FluidVolume};
use crate::convert::from_onde;

/// A parsed and validated Onde level.
#[derive(Asset, TypePath, Clone, Debug, PartialEq)]
pub struct OndeLevel(pub Level);

/// Loads `.ron` files as [`OndeLevel`]s, with Onde's own parser and checks.
#[derive(Default, TypePath)]
pub struct LevelLoader;

/// Why a level did not load.
#[derive(Debug, thiserror::Error)]
pub enum LevelLoadError {
    /// It could not be read.
    #[error("{file}: {message}")]
    Read {
        /// The asset's path.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// It was read, and is not a valid level (file, line and column named).
    #[error(transparent)]
    Level(#[from] LevelError),
}

impl AssetLoader for LevelLoader {
    type Asset = OndeLevel;
    type Settings = ();
    type Error = LevelLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<OndeLevel, LevelLoadError> {
        let file = load_context.path().path().to_path_buf();
        let read = |message: String| LevelLoadError::Read {
            file: file.display().to_string(),
            message,
        };
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .await
            .map_err(|e| read(e.to_string()))?;
        if bytes.len() as u64 > MAX_LEVEL_BYTES {
            return Err(read(format!("larger than {MAX_LEVEL_BYTES} bytes")));
        }
        let text = String::from_utf8(bytes).map_err(|e| read(e.to_string()))?;
        Ok(OndeLevel(onde_engine::level::parse_level(&text, &file)?))
    }

    fn extensions(&self) -> &[&str] {
        &["ron"]
    }
}

/// Spawns the level's scene as children of this entity once the asset has
/// loaded: a mesh per entity, a [`FluidCollider`] for each collider, a
/// bevy_rapier body for each dynamic entity (feature `rapier`; without it
/// they stand still as colliders), and the [`FluidVolume`] on this entity.
#[derive(Component, Clone, Debug, Default)]
#[require(Transform, Visibility)]
pub struct LevelScene(pub Handle<OndeLevel>);

/// The level a [`LevelScene`] spawned, so a reload can tell what changed.
#[derive(Component, Clone, Debug)]
pub struct SpawnedLevel(pub Level);

/// One of a level's entities, by its name in the level.
#[derive(Component, Clone, Debug, PartialEq, Eq)]
pub struct LevelEntity(pub String);

/// The transform of a level's entity.
pub fn entity_transform(e: &EntityDesc) -> Transform {
    let r = e.rotation_deg;
    Transform::from_translation(from_onde(e.position)).with_rotation(Quat::from_euler(
        EulerRot::XYZ,
        r.x.to_radians(),
        r.y.to_radians(),
        r.z.to_radians(),
    ))
}

/// Where the level's camera starts, looking the way it says (Onde's yaw
/// turns right from −Z, its pitch up).
pub fn camera_transform(level: &Level) -> Transform {
    let c = level.camera;
    let (yaw, pitch) = (c.yaw_deg.to_radians(), c.pitch_deg.to_radians());
    let forward = Vec3::new(
        yaw.sin() * pitch.cos(),
        pitch.sin(),
        -yaw.cos() * pitch.cos(),
    );
    Transform::from_translation(from_onde(c.position)).looking_to(forward, Vec3::Y)
}

/// Onde's own window's lens: 60° vertically, near plane at 2 cm.
pub fn camera_projection() -> Projection {
    Projection::Perspective(PerspectiveProjection {
        fov: 60f32.to_radians(),
        near: 0.02,
        ..default()
    })
}

/// The fluid's shape of a level's mesh.
pub fn fluid_shape(mesh: MeshKind) -> FluidShape {
    match mesh {
        MeshKind::Box { half_extents } => FluidShape::Cuboid {
            half_extents: from_onde(half_extents),
        },
        MeshKind::Sphere { radius } => FluidShape::Sphere { radius },
        MeshKind::Plane { half_size } => FluidShape::Plane {
            half_size: Vec2::new(half_size.0, half_size.1),
        },
    }
}

/// Spawns (or respawns, after a reload) the scenes of loaded levels.
pub fn spawn_levels(
    mut commands: Commands,
    scenes: Query<(
        Entity,
        &LevelScene,
        Option<&SpawnedLevel>,
        Option<&Children>,
    )>,
    levels: Res<Assets<OndeLevel>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (root, scene, spawned, children) in &scenes {
        let Some(OndeLevel(level)) = levels.get(&scene.0) else {
            continue;
        };
        if spawned.is_some_and(|s| s.0 == *level) {
            continue;
        }
        if let Some(children) = children {
            for child in children.iter() {
                commands.entity(child).despawn();
            }
        }
        let mut root_commands = commands.entity(root);
        root_commands.insert((SpawnedLevel(level.clone()), FluidVolume::from_level(level)));
        root_commands.with_children(|parent| {
            for e in &level.entities {
                let mesh = match e.mesh {
                    MeshKind::Box { half_extents } => {
                        meshes.add(Cuboid::from_size(2.0 * from_onde(half_extents)))
                    }
                    MeshKind::Sphere { radius } => {
                        meshes.add(Sphere::new(radius).mesh().uv(32, 18))
                    }
                    MeshKind::Plane { half_size } => meshes.add(
                        Plane3d::default()
                            .mesh()
                            .size(2.0 * half_size.0, 2.0 * half_size.1),
                    ),
                };
                let (r, g, b) = e.color;
                let material = materials.add(StandardMaterial {
                    base_color: Color::linear_rgb(r, g, b),
                    perceptual_roughness: 0.8,
                    ..default()
                });
                let mut child = parent.spawn((
                    Name::new(e.name.clone()),
                    LevelEntity(e.name.clone()),
                    Mesh3d(mesh),
                    MeshMaterial3d(material),
                    entity_transform(e),
                ));
                let collider = e.collider || e.is_dynamic();
                if collider && !matches!(e.mesh, MeshKind::Plane { .. }) {
                    child.insert(FluidCollider(fluid_shape(e.mesh)));
                }
                if let Body::Dynamic { density } = e.body {
                    child.insert(FluidBody { density });
                }
                #[cfg(feature = "rapier")]
                crate::bodies::insert_rapier_body(&mut child, e);
            }
        });
    }
}
