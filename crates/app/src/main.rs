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
use onde_engine::bodies::BodyWorld;
use onde_engine::fluid::{ColorMode, Controls, FluidOptions, SphHook, build_fluid};
use onde_engine::headless::{HeadlessOptions, check_outputs, run_headless};
use onde_engine::level::{MAX_LEVEL_PARTICLES, shown};
use onde_engine::{AppOptions, DEFAULT_LEVEL, Scene, load_level, resolve_level};
use onde_sph::Sim;

#[derive(Parser, Debug)]
#[command(
    name = "onde",
    version,
    about = "Onde: real-time SPH fluid you can walk through and push around"
)]
struct Cli {
    /// Level name (see --list-levels) or a path to a .ron file.
    #[arg(long, short, default_value = DEFAULT_LEVEL)]
    level: String,
    /// A folder of .ron levels that add to the shipped ones or replace them by name (repeatable; after ONDE_LEVELS).
    #[arg(long, value_name = "DIR")]
    levels_dir: Vec<PathBuf>,
    /// Print the levels, each with where it comes from, and exit.
    #[arg(long)]
    list_levels: bool,
    /// Render this many frames offscreen (1/60 s each) and write the last with --screenshot.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,
    /// Write a PNG of the level without opening a window.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// With --screenshot: write every K-th frame (FILE_000020.png, ...) instead of the last.
    #[arg(long, requires = "screenshot", value_parser = clap::value_parser!(u32).range(1..))]
    sequence_every: Option<u32>,
    /// Width in pixels (window or screenshot), at most the adapter's largest texture.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE))]
    width: u32,
    /// Height in pixels (window or screenshot), at most the adapter's largest texture.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE))]
    height: u32,
    /// Present as fast as possible instead of waiting for vertical sync.
    #[arg(long)]
    no_vsync: bool,
    /// Quit after this many frames (windowed smoke tests).
    #[arg(long, hide = true)]
    exit_after: Option<u64>,
    /// About this many particles (the spacing follows), 1 000 to 2 000 000; default: the level's spacing.
    #[arg(long, value_parser = clap::value_parser!(u32).range(MIN_PARTICLES..=MAX_LEVEL_PARTICLES as i64))]
    particles: Option<u32>,
    /// Run the simulation only, no window, at 1/60 s per frame (needs --frames, or --soak).
    #[arg(long, conflicts_with = "screenshot")]
    headless: bool,
    /// With --headless: run every level for --soak-substeps sub-steps, checking for NaN, escapes and compression.
    #[arg(long, requires = "headless", conflicts_with_all = ["frames", "export_dir", "stats"])]
    soak: bool,
    /// With --soak: sub-steps per level.
    #[arg(long, default_value_t = 100_000, requires = "soak", value_parser = clap::value_parser!(u64).range(1..))]
    soak_substeps: u64,
    /// With --soak: soak this level only (repeat for more); default: every level.
    #[arg(long = "soak-level", value_name = "NAME", requires = "soak")]
    soak_levels: Vec<String>,
    /// With --headless: write a PLY file every --export-every frames into this folder.
    #[arg(long, requires = "headless")]
    export_dir: Option<PathBuf>,
    /// With --export-dir: frames between exports.
    #[arg(long, default_value_t = 1, requires = "export_dir", value_parser = clap::value_parser!(u32).range(1..))]
    export_every: u32,
    /// With --headless: JSON lines of statistics, one per frame.
    #[arg(long, requires = "headless")]
    stats: Option<PathBuf>,
    /// Where the simulation runs: gpu, cpu, or auto (the CPU on a software rasterizer such as lavapipe or llvmpipe, else the GPU). Default: ONDE_SIM, else auto.
    #[arg(long, value_parser = parse_sim)]
    sim: Option<Sim>,
    /// The water's colour: speed, density, water or pressure (the panel can change it).
    #[arg(long, default_value = "water", value_parser = parse_color)]
    color: ColorMode,
    /// Draw the particles as lit spheres instead of the water's surface (the panel can change it).
    #[arg(long)]
    spheres: bool,
}

fn parse_sim(name: &str) -> Result<Sim, String> {
    name.parse()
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

/// The largest image side any adapter is asked for (wgpu's guaranteed
/// minimum is 8 192; the adapter's own limit is checked once it is open).
const MAX_SIZE: i64 = 16_384;
/// The fewest particles `--particles` asks for: below, a level's blocks are
/// a handful of particles, not a fluid.
const MIN_PARTICLES: i64 = 1_000;

fn main() -> ExitCode {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("info,wgpu_core=warn,wgpu_hal=warn,naga=warn"),
    )
    .init();
    // Ctrl-C or SIGTERM: no temporary file stays behind (finished files
    // were renamed into place and stay)
    // runs stop at their next frame and leave through main, closing the
    // device and files in order; a run that does not (the window) is ended
    // here after a grace period
    if let Err(e) = ctrlc::set_handler(|| {
        onde_sph::output::interrupt();
        std::thread::sleep(std::time::Duration::from_secs(5));
        onde_sph::output::remove_pending();
        eprintln!("interrupted");
        std::process::exit(130);
    }) {
        log::warn!("cannot catch Ctrl-C: {e}");
    }
    let cli = Cli::parse();
    if cli.headless && !cli.soak && cli.frames.is_none() {
        use clap::CommandFactory;
        Cli::command()
            .error(
                clap::error::ErrorKind::MissingRequiredArgument,
                "--headless needs --frames N (or --soak)",
            )
            .exit();
    }
    onde_engine::level::set_level_dirs(cli.levels_dir.clone());
    if cli.list_levels {
        list_levels();
        return ExitCode::SUCCESS;
    }
    let path = match resolve_level(&cli.level) {
        Ok(p) => p,
        Err(e) => {
            // an unknown name lists the available levels
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = check_soak_levels(&cli.soak_levels) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let result = run(cli, path);
    // temporary files of an interrupted run are gone by now (their
    // OutputFiles dropped); remove any a panic or a device left
    onde_sph::output::remove_pending();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if onde_sph::output::interrupted() => {
            eprintln!("interrupted: {e:#}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// `--list-levels`: name, then where the level comes from.
fn list_levels() {
    for e in onde_engine::level::level_entries() {
        let origin = if e.is_builtin() {
            "shipped (built in)".to_string()
        } else if e.overrides_builtin {
            format!("{} (replaces the shipped one)", printable_path(&e.path))
        } else {
            printable_path(&e.path)
        };
        println!("{}\t{origin}", onde_engine::level::printable(&e.name));
    }
}

fn printable_path(p: &std::path::Path) -> String {
    onde_engine::level::shown(p)
}

fn run(cli: Cli, path: PathBuf) -> anyhow::Result<()> {
    let size = (cli.width, cli.height);
    let sim = match cli.sim {
        Some(sim) => sim,
        None => Sim::from_env()?,
    };
    let controls = Controls {
        fluid: FluidOptions {
            particles: cli.particles.map(|n| n as usize),
            sim,
            fixed_count: false,
        },
        color_mode: cli.color,
        surface: !cli.spheres,
        ..Controls::default()
    };
    if cli.soak {
        return soak(&cli, controls.fluid);
    }
    if cli.headless {
        return headless(&cli, &path, controls.fluid);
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
            .with_context(|| format!("rendering {} to {}", shown(&path), shown(out)))?;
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

/// A progress bar of `len` steps drawn with `template` (indicatif's plain
/// bar if the template is refused).
fn progress(len: u64, template: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Every `--soak-level` names a level; else the message lists them.
fn check_soak_levels(names: &[String]) -> anyhow::Result<()> {
    let entries = onde_engine::level::level_entries();
    if let Some(unknown) = names
        .iter()
        .find(|name| !entries.iter().any(|e| &e.name == *name))
    {
        let known: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
        anyhow::bail!(
            "--soak-level: unknown level {} (levels: {})",
            shown(std::path::Path::new(unknown)),
            known.join(", ")
        );
    }
    Ok(())
}

/// `--headless --soak`: every level for `--soak-substeps` sub-steps, one
/// summary line each; fails if any level went unsound.
fn soak(cli: &Cli, size: FluidOptions) -> anyhow::Result<()> {
    let chosen = onde_engine::level::level_entries()
        .into_iter()
        .filter(|e| cli.soak_levels.is_empty() || cli.soak_levels.contains(&e.name));
    let gpu = onde_sph::device::headless()?;
    eprintln!("soak on {}", gpu.describe());
    let mut failed = Vec::new();
    for entry in chosen {
        let level = load_level(&entry.path)?;
        let scene = Scene::from_level(&level);
        let mut fluid = build_fluid(&gpu.device, &gpu.queue, &level, &scene, size)
            .with_context(|| format!("building the fluid of {}", shown(&entry.path)))?;
        eprintln!(
            "{}: {} particles, simulated on the {}",
            entry.name,
            fluid.len(),
            fluid.sim().name().to_uppercase()
        );
        let bar = progress(
            cli.soak_substeps,
            "{prefix} {bar:30} {pos}/{len} sub-steps, {msg} [{elapsed} < {eta}]",
        );
        bar.set_prefix(entry.name.clone());
        let mut world = BodyWorld::new(scene, fluid.params());
        let summary = onde_engine::headless::soak(
            &gpu.device,
            &gpu.queue,
            &mut fluid,
            &mut world,
            cli.soak_substeps,
            60,
            |s| {
                bar.set_position(s.substeps);
                bar.set_message(format!(
                    "t = {:.1} s, NaN {}, escaped {}",
                    s.simulated, s.nan, s.escaped
                ));
            },
        )?;
        bar.finish_and_clear();
        println!("{summary}");
        if !summary.sound() {
            failed.push(entry.name);
        }
    }
    anyhow::ensure!(failed.is_empty(), "soak failed for {}", failed.join(", "));
    Ok(())
}

/// Why the fluid runs where it does, for the start-up line.
fn sim_reason(asked: Sim) -> &'static str {
    match asked {
        Sim::Auto => "auto: the CPU on a software rasterizer",
        Sim::Gpu | Sim::Cpu => "as asked",
    }
}

/// `--headless`: the fluid alone, with a progress bar and a closing summary.
fn headless(cli: &Cli, path: &std::path::Path, size: FluidOptions) -> anyhow::Result<()> {
    let frames = cli.frames.unwrap_or(1);
    let opts = HeadlessOptions {
        frames,
        frame_dt: 1.0 / 60.0,
        export_dir: cli.export_dir.clone(),
        export_every: cli.export_every,
        stats: cli.stats.clone(),
        fluid: size,
    };
    // outputs are checked before the device opens and the fluid is built
    check_outputs(&opts)?;
    let level = load_level(path)?;
    let scene = Scene::from_level(&level);
    let gpu = onde_sph::device::headless()?;
    let mut fluid =
        build_fluid(&gpu.device, &gpu.queue, &level, &scene, size).with_context(|| {
            let asked = cli
                .particles
                .map_or(String::new(), |n| format!(" with --particles {n}"));
            format!("building the fluid of {}{asked}", shown(path))
        })?;
    eprintln!(
        "{}: {} particles, simulated on the {} ({}), drawn on {}",
        level.name,
        fluid.len(),
        fluid.sim().name().to_uppercase(),
        sim_reason(size.sim),
        gpu.describe()
    );
    let bar = progress(
        frames as u64,
        "{bar:40} {pos}/{len} frames, {msg} [{elapsed} < {eta}]",
    );
    let mut world = BodyWorld::new(scene, fluid.params());
    let result = run_headless(
        &gpu.device,
        &gpu.queue,
        &mut fluid,
        &mut world,
        &opts,
        |f| {
            bar.set_message(format!("t = {:.2} s", f.time));
            bar.inc(1);
        },
    );
    bar.finish_and_clear();
    let summary = result?;
    println!("{summary}");
    Ok(())
}
