//! The plugin's tests, in one binary: each Bevy test program links all of
//! Bevy (hundreds of megabytes), so one link instead of six saves CI minutes
//! and disk. Run them one at a time (`-- --test-threads=1`): each test owns
//! an app, its render thread and a software adapter's cores.

#[path = "../../examples/common/mod.rs"]
mod common;

mod dam_break;
#[cfg(feature = "rapier")]
mod floating;
mod interaction;
mod level_asset;
mod lifecycle;
mod standalone;
