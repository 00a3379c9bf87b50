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
    /// The engine's cranktrain as URDF (XML), loop closures included.
    Urdf(UrdfArgs),
    /// The analytic equations against the rapier multibody model, point by point.
    Verify(VerifyArgs),
}

#[derive(Debug, Args)]
struct UrdfArgs {
    #[command(flatten)]
    common: Common,
}

#[derive(Debug, Args)]
struct VerifyArgs {
    #[command(flatten)]
    common: Common,
    /// Crank speed (rev/min), > 0.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 9000.0,
        allow_negative_numbers = true
    )]
    rpm: f64,
    /// Crank acceleration in the driven run (rad/s²).
    #[arg(
        long,
        value_name = "RAD_S2",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    alpha: f64,
    /// Revolutions simulated in each of the two runs.
    #[arg(
        long,
        value_name = "R",
        default_value_t = 2.0,
        allow_negative_numbers = true
    )]
    revolutions: f64,
    /// Steps per crank revolution (sets the time step). Default: automatic, 16 000 doubled up
    /// to three times while a quantity misses its tolerance.
    #[arg(long, value_name = "N")]
    steps_per_rev: Option<usize>,
    /// Torque applied to the free crankshaft in the free run (N·m).
    #[arg(
        long,
        value_name = "NM",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    free_torque: f64,
    /// Build the rapier model from this URDF instead of from the engine file (the engine file
    /// still gives the analytic side).
    #[arg(long, value_name = "FILE")]
    urdf: Option<PathBuf>,
    /// Write the report as JSON instead of CSV.
    #[arg(long)]
    json: bool,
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
        Command::Urdf(args) => urdf(args),
        Command::Verify(args) => verify(args),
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

fn urdf(args: UrdfArgs) -> anyhow::Result<ExitCode> {
    let file = load_engine(&args.common)?;
    let train = file.cranktrain("urdf")?;
    let text = vengine::urdf::write_cranktrain(&vengine::urdf::CranktrainUrdf {
        name: &file.name,
        cranktrain: &train,
    });
    with_output(&args.common, |out| out.write_all(text.as_bytes()))
}

/// Exit code of a verification that ran and failed.
const VERIFY_FAILED: u8 = 3;

fn verify(args: VerifyArgs) -> anyhow::Result<ExitCode> {
    if !args.rpm.is_finite() || args.rpm <= 0.0 {
        bail!("--rpm {}: must be a finite speed > 0 rev/min", args.rpm);
    }
    check_alpha(args.alpha)?;
    let file = load_engine(&args.common)?;
    let train = file.cranktrain("verify")?;
    let mut model = match &args.urdf {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("{}: cannot read the URDF", path.display()))?;
            vengine::urdf::load_cranktrain(&text).with_context(|| path.display().to_string())?
        }
        None => {
            let text = vengine::urdf::write_cranktrain(&vengine::urdf::CranktrainUrdf {
                name: &file.name,
                cranktrain: &train,
            });
            vengine::urdf::load_cranktrain(&text)
                .context("the URDF written from the engine did not load (a bug)")?
        }
    };
    let settings = vengine::verify::Settings {
        rpm: args.rpm,
        alpha: args.alpha,
        revolutions: args.revolutions,
        steps_per_revolution: args.steps_per_rev,
        free_torque: args.free_torque,
    };
    let report = vengine::verify::verify(&train, &mut model, &settings)?;
    let passed = report.passed();
    with_output(&args.common, |out| {
        if args.json {
            let json = tables::verify_json(&report, &file.name, &settings);
            writeln!(out, "{json}")
        } else {
            tables::write_verify(out, &report)
        }
    })?;
    let failed = report.quantities.iter().filter(|q| !q.passed()).count();
    eprintln!(
        "vengine verify: {} ({} of {} quantities within tolerance); loop-closure residual {:.2e} m; 2 runs of {} steps of {:.3e} s ({} steps per revolution{}) in {:.2} s",
        if passed { "PASSED" } else { "FAILED" },
        report.quantities.len() - failed,
        report.quantities.len(),
        report.closure_residual,
        report.steps,
        report.time_step,
        report.attempts.last().copied().unwrap_or(0),
        if report.attempts.len() > 1 {
            format!(", after trying {:?}", &report.attempts[..report.attempts.len() - 1])
        } else {
            String::new()
        },
        report.run_time
    );
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(VERIFY_FAILED)
    })
}
