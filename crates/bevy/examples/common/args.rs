//! The examples' command line.

use std::path::PathBuf;

use bevy::prelude::*;
use onde_bevy::prelude::*;

/// The command line.
#[derive(Resource, Clone, Debug)]
pub struct Args {
    /// Frames to run before the screenshot; headless when set.
    pub frames: Option<u32>,
    pub screenshot: Option<PathBuf>,
    pub width: u32,
    pub height: u32,
    /// An HDR camera (Bevy's `Hdr`).
    pub hdr: bool,
    /// MSAA samples: 1 (off) or 4.
    pub msaa: u32,
    pub look: WaterLook,
    /// In a window: quit after this many frames, with their timing.
    pub exit_after: Option<u32>,
    /// The scene without its fluid (to time Bevy's own frame).
    pub no_fluid: bool,
    /// Unlit materials (to time Bevy's frame without its PBR shading).
    pub unlit: bool,
}

impl Default for Args {
    fn default() -> Self {
        Self {
            frames: None,
            screenshot: None,
            width: 1280,
            height: 720,
            hdr: false,
            msaa: 1,
            look: WaterLook::Water,
            exit_after: None,
            no_fluid: false,
            unlit: false,
        }
    }
}

const USAGE: &str = "options: --frames N --screenshot out.png --width W --height H --hdr --msaa 1|4 --spheres \
     --hidden --no-fluid --unlit --exit-after N";

impl Args {
    /// From the process's arguments; a mistake names the option.
    pub fn parse() -> Result<Self, String> {
        Self::from_args(std::env::args().skip(1))
    }

    pub fn from_args(args: impl IntoIterator<Item = String>) -> Result<Self, String> {
        let mut a = Self::default();
        let mut it = args.into_iter();
        let number = |name: &str, v: String, range: std::ops::RangeInclusive<u32>| {
            v.parse::<u32>()
                .ok()
                .filter(|n| range.contains(n))
                .ok_or_else(|| format!("{name}: `{v}` is not a whole number in {range:?}"))
        };
        while let Some(arg) = it.next() {
            let mut value = |name: &str| {
                it.next()
                    .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
            };
            match arg.as_str() {
                "--frames" => {
                    a.frames = Some(number("--frames", value("--frames")?, 1..=1_000_000)?)
                }
                "--screenshot" => a.screenshot = Some(value("--screenshot")?.into()),
                "--width" => a.width = number("--width", value("--width")?, 16..=8192)?,
                "--height" => a.height = number("--height", value("--height")?, 16..=8192)?,
                "--msaa" => {
                    let v = value("--msaa")?;
                    a.msaa = match v.as_str() {
                        "1" => 1,
                        "4" => 4,
                        _ => return Err(format!("--msaa: `{v}` must be 1 or 4")),
                    }
                }
                "--exit-after" => {
                    a.exit_after = Some(number(
                        "--exit-after",
                        value("--exit-after")?,
                        1..=1_000_000,
                    )?)
                }
                "--hdr" => a.hdr = true,
                "--spheres" => a.look = WaterLook::Spheres,
                "--hidden" => a.look = WaterLook::Hidden,
                "--no-fluid" => a.no_fluid = true,
                "--unlit" => a.unlit = true,
                "--help" | "-h" => return Err(USAGE.into()),
                other => return Err(format!("unknown option `{other}`; {USAGE}")),
            }
        }
        if a.screenshot.is_some() && a.frames.is_none() {
            a.frames = Some(90);
        }
        Ok(a)
    }

    pub fn headless(&self) -> bool {
        self.frames.is_some()
    }
}
