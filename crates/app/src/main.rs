//! `onde`: walk through a level and push the fluid around, or render a
//! level to a PNG without a window.
//!
//! ```text
//! onde [--level NAME|PATH] [--frames N --screenshot FILE] [--width W --height H]
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;
use onde_engine::{AppOptions, DEFAULT_LEVEL, NoFluid, resolve_level};

#[derive(Parser, Debug)]
#[command(
    name = "onde",
    version,
    about = "Onde: real-time SPH fluid you can walk through and push around"
)]
struct Cli {
    /// Level name in levels/ (see the list printed for an unknown name) or a path to a .ron file.
    #[arg(long, short, default_value = DEFAULT_LEVEL)]
    level: String,
    /// Render this many frames offscreen (1/60 s each) and write the last with --screenshot.
    #[arg(long, requires = "screenshot")]
    frames: Option<u32>,
    /// Write a PNG of the level without opening a window.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Width in pixels (window or screenshot).
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Height in pixels (window or screenshot).
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Present as fast as possible instead of waiting for vertical sync.
    #[arg(long)]
    no_vsync: bool,
    /// Quit after this many frames (windowed smoke tests).
    #[arg(long, hide = true)]
    exit_after: Option<u64>,
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("info,wgpu_core=warn,wgpu_hal=warn,naga=warn"),
    )
    .init();
    let cli = Cli::parse();
    let path = match resolve_level(&cli.level) {
        Ok(p) => p,
        Err(e) => {
            // an unknown name lists the available levels
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match run(cli, path) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli, path: PathBuf) -> anyhow::Result<()> {
    if cli.width == 0 || cli.height == 0 {
        anyhow::bail!("--width and --height must be at least 1");
    }
    let size = (cli.width, cli.height);
    if let Some(out) = &cli.screenshot {
        let frames = cli.frames.unwrap_or(1);
        onde_engine::render_to_png(&path, frames, out, size, Box::new(NoFluid))
            .with_context(|| format!("rendering {} to {}", path.display(), out.display()))?;
        println!(
            "wrote {} ({}x{}, {frames} frames)",
            out.display(),
            size.0,
            size.1
        );
        return Ok(());
    }
    let options = AppOptions {
        size,
        vsync: !cli.no_vsync,
        exit_after_frames: cli.exit_after,
        ..AppOptions::new(path)
    };
    onde_engine::run(options)
}
