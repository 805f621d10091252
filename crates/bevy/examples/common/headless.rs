//! Headless runs and tests: the view rendered into an image, captured
//! after `--frames`, and frames stepped by hand.

use bevy::app::AppExit;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};

use super::Args;

/// A frame of the headless run (s).
pub const FRAME: f32 = 1.0 / 60.0;

/// The view's image in a headless run.
#[derive(Resource, Clone)]
pub struct Target(pub Handle<Image>);

/// The screenshot, once taken.
#[derive(Resource, Default)]
pub struct Shot(pub Option<Image>);

/// Headless: after `--frames` frames, captures the view; saves it and
/// exits once it arrives.
pub fn capture(
    mut commands: Commands,
    mut frames: Local<u32>,
    args: Res<Args>,
    target: Option<Res<Target>>,
    shot: Res<Shot>,
    mut exit: MessageWriter<AppExit>,
) {
    *frames += 1;
    let Some(wanted) = args.frames else { return };
    if *frames < wanted {
        return;
    }
    if *frames == wanted
        && let Some(target) = target
    {
        commands.spawn(Screenshot::image(target.0.clone())).observe(
            |captured: On<ScreenshotCaptured>, mut shot: ResMut<Shot>| {
                shot.0 = Some(captured.image.clone());
            },
        );
    }
    let Some(image) = &shot.0 else {
        if *frames > wanted.saturating_add(30) {
            error!("no screenshot arrived");
            exit.write(AppExit::error());
        }
        return;
    };
    if let Some(path) = &args.screenshot {
        match image.clone().try_into_dynamic() {
            Ok(img) => match img.to_rgb8().save(path) {
                Ok(()) => info!("wrote {}", path.display()),
                Err(e) => error!("{}: {e}", path.display()),
            },
            Err(e) => error!("the screenshot could not be converted: {e}"),
        }
    }
    exit.write(AppExit::Success);
}

/// For tests: the app ready to be updated by hand.
pub fn ready(mut app: App) -> App {
    app.finish();
    app.cleanup();
    app
}

/// For tests: one frame; panics if Bevy asked to quit (a render error).
pub fn frame(app: &mut App) {
    app.update();
    if let Some(exit) = app.should_exit() {
        panic!("the app asked to quit: {exit:?}");
    }
}

/// For tests: the view's next frame, as Bevy renders it.
pub fn screenshot(app: &mut App) -> Image {
    let target = app.world().resource::<Target>().0.clone();
    app.world_mut().resource_mut::<Shot>().0 = None;
    app.world_mut().spawn(Screenshot::image(target)).observe(
        |captured: On<ScreenshotCaptured>, mut shot: ResMut<Shot>| {
            shot.0 = Some(captured.image.clone());
        },
    );
    for _ in 0..10 {
        frame(app);
        if let Some(image) = app.world_mut().resource_mut::<Shot>().0.take() {
            return image;
        }
    }
    panic!("no screenshot arrived in 10 frames");
}
