//! Onde's levels as Bevy assets: a shipped level loads as the same
//! `Level` Onde's own loader gives, and a level with a mistake fails to
//! load with its file, line and column named.

use std::time::Duration;

use bevy::asset::{AssetPlugin, LoadState};
use bevy::prelude::*;
use onde_bevy::OndeLevel;
use onde_bevy::level::LevelLoader;

fn app(dir: &std::path::Path) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin {
            file_path: dir.display().to_string(),
            ..default()
        },
    ))
    .init_asset::<OndeLevel>()
    .init_asset_loader::<LevelLoader>();
    app
}

fn load(app: &mut App, name: &str) -> (Handle<OndeLevel>, LoadState) {
    let handle: Handle<OndeLevel> = app.world().resource::<AssetServer>().load(name.to_string());
    for _ in 0..500 {
        app.update();
        let state = app.world().resource::<AssetServer>().load_state(&handle);
        if matches!(state, LoadState::Loaded | LoadState::Failed(_)) {
            return (handle, state);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("{name} neither loaded nor failed");
}

#[test]
fn a_shipped_level_loads_as_onde_reads_it() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../engine/levels");
    let mut app = app(std::path::Path::new(dir));
    let (handle, state) = load(&mut app, "harbour.ron");
    assert!(matches!(state, LoadState::Loaded), "{state:?}");
    let loaded = &app
        .world()
        .resource::<Assets<OndeLevel>>()
        .get(&handle)
        .unwrap()
        .0;
    let onde = onde_engine::load_level(format!("{dir}/harbour.ron")).unwrap();
    assert_eq!(*loaded, onde);
}

#[test]
fn a_level_with_a_mistake_names_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../engine/levels/pool.ron"
    ))
    .unwrap()
    .replace(
        "viscosity: 0.4,",
        "viscosity: 0.4,\n        viscositty: 1.0,",
    );
    std::fs::write(dir.path().join("broken.ron"), &text).unwrap();
    let line = text.lines().position(|l| l.contains("viscositty")).unwrap() + 1;
    let mut app = app(dir.path());
    let (_, state) = load(&mut app, "broken.ron");
    let LoadState::Failed(error) = state else {
        panic!("the broken level loaded: {state:?}");
    };
    let message = error.to_string();
    eprintln!("{message}");
    assert!(message.contains("broken.ron"), "{message}");
    assert!(
        message.contains(&format!("{line}:")),
        "no line {line}: {message}"
    );
    assert!(message.contains("viscositty"), "{message}");
}

/// A level that changes (a hot reload replaces the asset) spawns its scene
/// again: the old entities go, the new ones stand where the new level says.
#[test]
fn a_changed_level_respawns_its_scene() {
    use onde_bevy::level::{LevelEntity, LevelScene, spawn_levels};
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../engine/levels");
    let mut app = app(std::path::Path::new(dir));
    app.init_asset::<Mesh>()
        .init_asset::<StandardMaterial>()
        .add_systems(Update, spawn_levels);
    let (handle, state) = load(&mut app, "dam_break.ron");
    assert!(matches!(state, LoadState::Loaded), "{state:?}");
    app.world_mut().spawn(LevelScene(handle.clone()));
    app.update();
    app.update();
    let find = |app: &mut App, name: &str| {
        let mut q = app.world_mut().query::<(&LevelEntity, &Transform)>();
        q.iter(app.world())
            .filter(|(e, _)| e.0 == name)
            .map(|(_, t)| t.translation)
            .collect::<Vec<_>>()
    };
    let before = find(&mut app, "obstacle");
    assert_eq!(before.len(), 1, "{before:?}");
    {
        let mut levels = app.world_mut().resource_mut::<Assets<OndeLevel>>();
        let level = &mut levels.get_mut(&handle).unwrap().0;
        let obstacle = level
            .entities
            .iter_mut()
            .find(|e| e.name == "obstacle")
            .unwrap();
        obstacle.position.x += 0.1;
    }
    app.update();
    app.update();
    let after = find(&mut app, "obstacle");
    assert_eq!(after.len(), 1, "the old scene stayed: {after:?}");
    assert!(
        (after[0].x - before[0].x - 0.1).abs() < 1e-6,
        "{before:?} -> {after:?}"
    );
}
