//! The `vengine` command line. Thin: parse, load, call the libraries, write.

use anyhow::{anyhow, bail, Context};
use clap::{Args, Parser, Subcommand};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use vengine::analytic::rpm_to_rad_s;
use vengine::engine_file::EngineFile;
use vengine::tables;

/// A physics-based cycle-by-cycle virtual spark-ignition engine.
///
/// Every subcommand takes --engine FILE (default: the built-in thesis Appendix A engine) and
/// writes CSV with a header row to stdout, or to --output FILE.
#[derive(Debug, Parser)]
#[command(name = "vengine", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One cylinder's crank-mechanism kinematics over one cycle (thesis Ch. 4).
    Kinematics(KinematicsArgs),
    /// Inertia torque of each cylinder's piston and rod on the crankshaft, and their sum.
    Torque(TorqueArgs),
}

#[derive(Debug, Args)]
struct Common {
    /// Engine file (TOML); the built-in Appendix A engine when omitted.
    #[arg(long, value_name = "FILE")]
    engine: Option<PathBuf>,
    /// Write the table to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct KinematicsArgs {
    #[command(flatten)]
    common: Common,
    /// Engine speed (rev/min), ≥ 0.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    rpm: f64,
    /// Crankshaft angular acceleration (rad/s²).
    #[arg(
        long,
        value_name = "RAD_S2",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    alpha: f64,
    /// Engine-angle step (degrees); rows run from 0 to just below one cycle.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
    /// Cylinder number (1-based).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1,
        allow_negative_numbers = true
    )]
    cylinder: i64,
}

#[derive(Debug, Args)]
struct TorqueArgs {
    #[command(flatten)]
    common: Common,
    /// Engine speed (rev/min), ≥ 0.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    rpm: f64,
    /// Crankshaft angular acceleration (rad/s²).
    #[arg(
        long,
        value_name = "RAD_S2",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    alpha: f64,
    /// Engine-angle step (degrees); rows run from 0 to just below one cycle.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(error) => {
            // One line: the whole cause chain, joined.
            let message = format!("{error:#}").replace('\n', " ");
            eprintln!("vengine: error: {message}");
            ExitCode::from(1)
        }
    }
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
                || matches!(
                    e.kind(),
                    ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                )
            {
                e.print()?;
                return Ok(
                    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                        ExitCode::from(2)
                    } else {
                        ExitCode::SUCCESS
                    },
                );
            }
            // clap's message spans lines (reason, items, usage); keep reason and items.
            let rendered = e.render().to_string();
            let reason: Vec<&str> = rendered
                .split("\n\n")
                .next()
                .unwrap_or("invalid command line")
                .split_whitespace()
                .collect();
            let reason = reason.join(" ");
            let reason = reason.trim_start_matches("error: ");
            eprintln!("vengine: error: {reason} (see vengine --help)");
            return Ok(ExitCode::from(2));
        }
    };
    match cli.command {
        Command::Kinematics(args) => kinematics(args),
        Command::Torque(args) => torque(args),
    }
}

fn load_engine(common: &Common) -> anyhow::Result<EngineFile> {
    Ok(match &common.engine {
        Some(path) => EngineFile::load(path)?,
        None => EngineFile::builtin(),
    })
}

/// Runs `write` on the output (file or stdout); a closed pipe (`| head`) is not an error.
fn with_output(
    common: &Common,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> anyhow::Result<ExitCode> {
    let result = match &common.output {
        Some(path) => {
            let file = File::create(path)
                .with_context(|| format!("cannot create output file {}", path.display()))?;
            let mut out = BufWriter::new(file);
            write(&mut out)
                .and_then(|()| out.flush())
                .with_context(|| format!("cannot write {}", path.display()))
        }
        None => {
            let stdout = io::stdout();
            let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
            match write(&mut out).and_then(|()| out.flush()) {
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
                other => other.context("cannot write to stdout"),
            }
        }
    };
    result.map(|()| ExitCode::SUCCESS)
}

fn check_rpm(rpm: f64) -> anyhow::Result<f64> {
    if !rpm.is_finite() || rpm < 0.0 {
        bail!("--rpm {rpm}: must be a finite engine speed ≥ 0 rev/min");
    }
    Ok(rpm_to_rad_s(rpm))
}

fn check_alpha(alpha: f64) -> anyhow::Result<f64> {
    if !alpha.is_finite() {
        bail!("--alpha {alpha}: must be a finite angular acceleration in rad/s²");
    }
    Ok(alpha)
}

fn torque(args: TorqueArgs) -> anyhow::Result<ExitCode> {
    let omega = check_rpm(args.rpm)?;
    let alpha = check_alpha(args.alpha)?;
    let file = load_engine(&args.common)?;
    let train = file.cranktrain("torque")?;
    let cycle_deg = train.engine().strokes().cycle_angle().to_degrees();
    let rows = tables::row_count(cycle_deg.round(), args.step_deg).map_err(|r| anyhow!(r))?;
    with_output(&args.common, |out| {
        tables::write_torque(out, &train, omega, alpha, args.step_deg, rows)
    })
}

fn kinematics(args: KinematicsArgs) -> anyhow::Result<ExitCode> {
    let omega = check_rpm(args.rpm)?;
    check_alpha(args.alpha)?;
    let file = load_engine(&args.common)?;
    let engine = file.engine("kinematics (the rod_cg_* columns need rod_cg_from_big_end_m)")?;
    let n = engine.cylinder_count();
    if args.cylinder < 1 || args.cylinder as u64 > n as u64 {
        return Err(anyhow!(
            "--cylinder {}: the engine {} has cylinders 1 to {n}",
            args.cylinder,
            file.name
        ));
    }
    let cycle_deg = engine.strokes().cycle_angle().to_degrees();
    let rows = tables::row_count(cycle_deg.round(), args.step_deg).map_err(|r| anyhow!(r))?;
    with_output(&args.common, |out| {
        tables::write_kinematics(
            out,
            &engine,
            (args.cylinder - 1) as usize,
            omega,
            args.alpha,
            args.step_deg,
            rows,
        )
    })
}
