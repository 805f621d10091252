//! `onde`: walk through a level and push the fluid around, or render a
//! level to a PNG without a window.
//!
//! ```text
//! onde [--level NAME|PATH] [--particles N] [--frames N --screenshot FILE] [--width W --height H]
//! onde --headless --level NAME --frames N [--export-dir DIR --export-every K] [--stats FILE]
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;
use onde_engine::fluid::{ColorMode, Controls, SizeOptions, SphHook, build_fluid};
use onde_engine::headless::{HeadlessOptions, run_headless};
use onde_engine::{AppOptions, DEFAULT_LEVEL, Scene, load_level, resolve_level};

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
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,
    /// Write a PNG of the level without opening a window.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// With --screenshot: write every K-th frame (FILE_000020.png, ...) instead of the last.
    #[arg(long, requires = "screenshot", value_parser = clap::value_parser!(u32).range(1..))]
    sequence_every: Option<u32>,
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
    /// About this many particles (the spacing follows); default: the level's spacing.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16_000_000))]
    particles: Option<u32>,
    /// Run the simulation only, no window, at 1/60 s per frame (needs --frames).
    #[arg(long, requires = "frames", conflicts_with = "screenshot")]
    headless: bool,
    /// With --headless: write a PLY file every --export-every frames into this folder.
    #[arg(long, requires = "headless")]
    export_dir: Option<PathBuf>,
    /// With --export-dir: frames between exports.
    #[arg(long, default_value_t = 1, requires = "export_dir", value_parser = clap::value_parser!(u32).range(1..))]
    export_every: u32,
    /// With --headless: JSON lines of statistics, one per frame.
    #[arg(long, requires = "headless")]
    stats: Option<PathBuf>,
    /// The water's colour: speed, density, water or pressure (the panel can change it).
    #[arg(long, default_value = "speed", value_parser = parse_color)]
    color: ColorMode,
}

fn parse_color(name: &str) -> Result<ColorMode, String> {
    ColorMode::ALL
        .into_iter()
        .find(|m| m.label() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = ColorMode::ALL.iter().map(|m| m.label()).collect();
            format!("unknown colour mode `{name}`: one of {}", names.join(", "))
        })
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
    let controls = Controls {
        size: SizeOptions {
            particles: cli.particles.map(|n| n as usize),
        },
        color_mode: cli.color,
        ..Controls::default()
    };
    if cli.headless {
        return headless(&cli, &path, controls.size);
    }
    if cli.frames.is_some() && cli.screenshot.is_none() {
        anyhow::bail!("--frames needs --screenshot (a PNG) or --headless");
    }
    if let (Some(out), Some(every)) = (&cli.screenshot, cli.sequence_every) {
        let frames = cli.frames.unwrap_or(every);
        let written = onde_engine::offscreen::render_sequence(
            &path,
            frames,
            every,
            out,
            size,
            Box::new(SphHook::new(controls)),
        )?;
        println!("wrote {} frames", written.len());
        return Ok(());
    }
    if let Some(out) = &cli.screenshot {
        let frames = cli.frames.unwrap_or(1);
        onde_engine::render_to_png(&path, frames, out, size, Box::new(SphHook::new(controls)))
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
        hook: Box::new(SphHook::new(controls)),
        ..AppOptions::new(path)
    };
    onde_engine::run(options)
}

/// `--headless`: the fluid alone, with a progress bar and a closing summary.
fn headless(cli: &Cli, path: &std::path::Path, size: SizeOptions) -> anyhow::Result<()> {
    let level = load_level(path)?;
    let scene = Scene::from_level(&level);
    let gpu = onde_sph::device::headless()?;
    let mut fluid = build_fluid(&gpu.device, &gpu.queue, &level, &scene, size)
        .with_context(|| format!("building the fluid of {}", path.display()))?;
    let frames = cli.frames.unwrap_or(1);
    eprintln!(
        "{}: {} particles on {}",
        level.name,
        fluid.len(),
        gpu.describe()
    );
    let bar = indicatif::ProgressBar::new(frames as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames, {msg} [{elapsed} < {eta}]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let opts = HeadlessOptions {
        frames,
        frame_dt: 1.0 / 60.0,
        export_dir: cli.export_dir.clone(),
        export_every: cli.export_every,
        stats: cli.stats.clone(),
        size,
    };
    let result = run_headless(&gpu.device, &gpu.queue, &mut fluid, &opts, |f| {
        bar.set_message(format!("t = {:.2} s", f.time));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let summary = result?;
    println!("{summary}");
    Ok(())
}
