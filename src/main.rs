//! The `vengine` command line. Thin: parse, load, call the libraries, write.

use anyhow::{anyhow, bail, Context};
use clap::{Args, Parser, Subcommand};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vengine::analytic::rpm_to_rad_s;
use vengine::engine_file::EngineFile;
use vengine::plot::{Panel, PlotSpec};
use vengine::record::Sink;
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
    /// Throttle flow area and its rate against throttle angle (thesis Ch. 6).
    Throttle(ThrottleArgs),
    /// Throttle position sensor voltage to position, angle and area (thesis Ch. 10).
    Tps(TpsArgs),
    /// Engine inertia: effective inertia of a drive, or its estimate from two run-ups (Ch. 7).
    #[command(subcommand)]
    Inertia(InertiaCommand),
    /// The ideal Otto cycle with constant or variable specific heats (thesis Ch. 8.3).
    Otto(OttoArgs),
    /// The SIES time-domain simulation of the whole engine (thesis Ch. 9).
    Simulate(SimulateArgs),
    /// Valve flow area against lift (thesis Ch. 5.4).
    ValveArea(ValveAreaArgs),
    /// Cam lobes: build a designed lobe, or solve a profile's flat-follower contact (Ch. 5.1–5.2).
    #[command(subcommand)]
    Cam(CamCommand),
    /// Every cylinder's intake and exhaust valve lift and flow area over the cycle (Ch. 5, 9.4).
    Valvetrain(ValvetrainArgs),
    /// Every cylinder's valve lift and flow area from one measured intake and one exhaust valve
    /// lift signal, phase-shifted to the other cylinders (EngMap "valve lift signal", Ch. 10.4.2).
    ValveSignal(ValveSignalArgs),
    /// Free inertial forces and moments on the block, by order (any layout).
    Balance(BalanceArgs),
    /// A Rerun recording of the cranktrain turning, beside its curves.
    Animate(AnimateArgs),
    /// One cylinder turned by a dynamometer, breathing through its valves between a manifold
    /// and an exhaust at fixed states: pressure, temperature and flows over the cycle, or the
    /// per-cycle volumetric efficiency, IMEP and pumping loss.
    Motored(MotoredArgs),
    /// The same cylinder fired: its inducted air burned with fuel at an air–fuel ratio by a
    /// Wiebe heat release from the spark, into burned gas of the fuel's products.
    Cycle(CycleArgs),
    /// Virtual mapping: the fired engine's steady operating points over speed × throttle
    /// angle (MBT spark unless --fixed-spark), in parallel, resuming an interrupted --output.
    Map(Box<MapArgs>),
    /// A throttle step: the cycle-by-cycle engine behind its manifold beside the mean-value
    /// engine `map --fit` made, at a held speed, along a speed ramp (--ramp-to-rpm) or with
    /// the crankshaft free against a dynamometer (--free-crankshaft), step by step or cycle
    /// by cycle.
    Transient(TransientArgs),
}

#[derive(Debug, Args)]
struct TransientArgs {
    #[command(flatten)]
    plot: PlotArg,
    #[command(flatten)]
    common: Common,
    /// The mean-value fit `vengine map --fit` wrote for this engine.
    #[arg(long, value_name = "FILE")]
    fit: PathBuf,
    /// The cycle model's steps per cycle: the step table's rows and the longest Runge–Kutta
    /// step (a multiple of 4, at least 72).
    #[arg(long, value_name = "S", default_value_t = 720)]
    steps_per_cycle: usize,
    /// The cycle model's error control (default: the map's, which the fit keeps).
    #[arg(long, value_name = "TOL", allow_negative_numbers = true)]
    tolerance: Option<f64>,
    /// Engine speed (rev/min): held by the dynamometer, or with --free-crankshaft its
    /// set-point and the speed at the start.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 3000.0,
        allow_negative_numbers = true
    )]
    rpm: f64,
    /// Throttle angle before the step (degrees from closed).
    #[arg(
        long = "from-deg",
        value_name = "A",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    from: f64,
    /// Throttle angle after the step (degrees from closed).
    #[arg(
        long = "to-deg",
        value_name = "A",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    to: f64,
    /// Time of the step after the window opens (s).
    #[arg(
        long = "step-at-s",
        value_name = "T",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    step_at: f64,
    /// Length of the recorded window (s).
    #[arg(
        long = "duration-s",
        value_name = "T",
        default_value_t = 0.4,
        allow_negative_numbers = true
    )]
    duration: f64,
    /// Manifold volume (litres; default the engine file's manifolds.intake_volume_m3, else
    /// twice the displacement, ASSUMED: plenums are typically one to three times it).
    #[arg(long = "manifold-l", value_name = "V", allow_negative_numbers = true)]
    manifold: Option<f64>,
    /// Cycles the cycle model runs at the first throttle angle before the window opens.
    #[arg(long, value_name = "K", default_value_t = 30)]
    settle_cycles: usize,
    /// One row per engine cycle instead of per step.
    #[arg(long)]
    summary: bool,
    /// Give the mean-value engine the fit's polynomial surfaces instead of the map's tables.
    #[arg(long)]
    polynomial: bool,
    /// The cycle model's spark follows the map's (the fit's spark table, MBT or knock-limited,
    /// at each event's speed and manifold pressure) instead of the map's mean spark.
    #[arg(long)]
    spark_map: bool,
    /// Also run the reduced real-time engine beside the two: the cycle model's settled cycle
    /// tabulated step by step at K operating points spanning the mean-value model's manifold
    /// pressures (`CycleTraces`; as --traced-source makes them) and at the speeds of
    /// --traced-rpm-list,
    /// and the whole engine run from those tables behind the same manifold
    /// (`run_traced_engine`): at a held speed, along the ramp or with the crankshaft free as
    /// the cycle model is; without a crankcase or a wall film (and, from one cylinder's
    /// tables, into the fixed exhaust without the spark map); its torque brake where the fit
    /// has friction. K from 2 to 64.
    #[arg(long = "traced", value_name = "K")]
    traced: Option<usize>,
    /// What the reduced engine's tables (--traced K) are made from: `engine`, the whole
    /// four-cylinder cycle model behind its manifold at K steady throttles evenly spaced in
    /// the throttle's angle, its ECU's spark and fuel and its exhaust as the run's, each
    /// settled (`CycleTraces::from_engine`; read at the firing interval's mean MAP);
    /// `cylinder`, one cylinder breathing from a manifold held at each of K pressures
    /// (`CycleTraces::from_model`): quicker to make, but it misses the manifold's coupling
    /// between the cylinders, which puts its torque several per cent high at light load.
    /// Default: engine.
    #[arg(long = "traced-source", value_enum)]
    traced_source: Option<TracedSource>,
    /// The speeds (rev/min, rising) the reduced engine's tables are made at, with --traced;
    /// between them its tables are linear in the speed. Default: --rpm held; along a ramp
    /// from --rpm to --ramp-to-rpm at most 300 rev/min apart; with --free-crankshaft, --rpm
    /// and 10% either side.
    #[arg(
        long = "traced-rpm-list",
        value_name = "N,N,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    traced_rpm: Option<Vec<f64>>,
    /// Write the reduced engine's tables (--traced K) to FILE as CSV, one row per speed,
    /// manifold pressure and step (`rpm, speed_rad_s, map_pa, step, cycle_angle_deg, trapped,
    /// work_j, inducted_kg, cylinder_pa, firing_mean, conditions`), for a real-time or
    /// powertrain model to read; `conditions` is a digest of what they were made from.
    #[arg(long = "traced-tables", value_name = "FILE")]
    traced_tables: Option<PathBuf>,
    /// Run the reduced engine from the tables in FILE (as --traced-tables writes them)
    /// instead of making them: on the run's --steps-per-cycle, at the speeds they hold. Tables
    /// made under other conditions than the run's (engine file, fit, burn and ECU flags,
    /// manifold, exhaust, grid, tolerance: the file's `conditions` digest) are refused; a file
    /// whose `conditions` is 0 does not record them and is run unchecked, with a note.
    #[arg(long = "traced-from", value_name = "FILE", conflicts_with_all = ["traced", "traced_rpm"])]
    traced_from: Option<PathBuf>,
    /// Port injection through the x–τ wall film (Eq. 2.6–2.8): the fraction X of the fuel
    /// that wets the port wall and the film's time constant τ (s). The ECU of both models
    /// injects for the air its speed–density equation (Eq. 2.5, the fit's η_v) estimates
    /// from the MAP; the summary then adds each model's λ.
    #[arg(
        long = "wall-wetting",
        value_name = "X,TAU",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    wall_wetting: Option<Vec<f64>>,
    /// A crankcase volume (litres, with cylinder 1 at TDC) for the cycle model: the gas that
    /// blows by the rings fills it, the breather vents it, and the pistons' undersides feel
    /// its pressure (without it, the ambient's).
    #[arg(long = "crankcase-l", value_name = "V", allow_negative_numbers = true)]
    crankcase_volume: Option<f64>,
    /// Effective blow-by area past each cylinder's rings (mm²), with --crankcase-l.
    #[arg(
        long = "blow-by-mm2",
        value_name = "A",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    blow_by: f64,
    /// Effective area of the crankcase breather to the ambient (mm²), with --crankcase-l.
    #[arg(
        long = "breather-mm2",
        value_name = "A",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    breather: f64,
    /// An exhaust manifold volume (litres) for the cycle model, between the exhaust valves
    /// and a tailpipe to the exhaust back pressure (--exhaust-pa, and --exhaust-k for what
    /// flows back): every cylinder's exhaust flows through it, adiabatic, so that one
    /// cylinder's blowdown raises the pressure another's overlap sees (default the engine
    /// file's manifolds.exhaust_volume_m3, else none). Adds the exhaust pressure to the output
    #[arg(long = "exhaust-l", value_name = "V", allow_negative_numbers = true)]
    exhaust_volume: Option<f64>,
    /// The tailpipe's effective area (mm²), with --exhaust-l or the engine file's exhaust
    /// volume (default: the engine file's manifolds.tailpipe_area_m2, else 1500 mm², ASSUMED: a
    /// 50 mm pipe at a discharge coefficient of about 0.8)
    #[arg(long = "tailpipe-mm2", value_name = "A", allow_negative_numbers = true)]
    tailpipe: Option<f64>,
    /// The cylinder's cycle angle at which its injector fires (degrees; 0 is firing TDC, 180
    /// injects on a closed intake valve in the exhaust stroke).
    #[arg(
        long = "injection-deg",
        value_name = "A",
        default_value_t = 180.0,
        allow_negative_numbers = true
    )]
    injection: f64,
    /// Free the crankshaft: each model turns it with its own torque against a dynamometer that
    /// holds --rpm by PI control, instead of the speed held. The cycle model's crankshaft
    /// takes its gas torque through the exact kinematics with every piston's and rod's J(θ)
    /// from the engine file's [masses] and the fit's Chen–Flynn friction; the mean-value
    /// model's, its torque map on the cycle's mean inertia. Adds the speeds and the
    /// dynamometer's torques to the output.
    #[arg(long)]
    free_crankshaft: bool,
    /// The dynamometer's PI gains with --free-crankshaft: KP (N·m per rad/s) and KI (N·m per
    /// rad), both at least 0 (ASSUMED defaults: on the built-in engine with the rotor below,
    /// a loop of about 2.6 Hz damped 0.8).
    #[arg(
        long = "dyno-gains",
        value_name = "KP,KI",
        requires = "free_crankshaft",
        value_delimiter = ',',
        default_value = "40,400",
        allow_negative_numbers = true
    )]
    dyno_gains: Vec<f64>,
    /// The dynamometer rotor's inertia at the crankshaft (kg·m², ASSUMED default).
    #[arg(
        long = "dyno-inertia-kg-m2",
        value_name = "J",
        requires = "free_crankshaft",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    dyno_inertia: f64,
    /// The dynamometer's torque limit (N·m), either way.
    #[arg(
        long = "dyno-max-nm",
        value_name = "T",
        requires = "free_crankshaft",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    dyno_max: f64,
    /// Ramp the speed from --rpm to N (rev/min) from the window's start, at --ramp-rpm-per-s,
    /// both models following it (the speed prescribed, as a dynamometer's sweep; not with
    /// --free-crankshaft).
    #[arg(long = "ramp-to-rpm", value_name = "N", allow_negative_numbers = true)]
    ramp_to: Option<f64>,
    /// The ramp's rate (rev/min per second, > 0) with --ramp-to-rpm.
    #[arg(
        long = "ramp-rpm-per-s",
        value_name = "R",
        requires = "ramp_to",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    ramp_rate: f64,
    /// Also record the window for review in Rerun (FILE.rrd): the cranktrain turning at the
    /// cycle model's angle, its curves, every cylinder's pressure, both models' MAP, torques
    /// and speeds, one frame per step (720 a cycle: one a degree).
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct MapArgs {
    #[command(flatten)]
    common: Common,
    /// Engine speeds (rev/min).
    #[arg(
        long,
        value_name = "N,…",
        value_delimiter = ',',
        default_value = "1000,2000,3000,4000,5000,6000",
        allow_negative_numbers = true
    )]
    rpm_list: Vec<f64>,
    /// Throttle angles from closed (degrees), each > 0.
    #[arg(
        long,
        value_name = "A,…",
        value_delimiter = ',',
        default_value = "5,10,20,30,45,60,80",
        allow_negative_numbers = true
    )]
    throttle_list: Vec<f64>,
    /// Throttle discharge coefficient: effective area C_D·A_th, (0, 1].
    #[arg(
        long,
        value_name = "C",
        default_value_t = 0.8,
        allow_negative_numbers = true
    )]
    throttle_cd: f64,
    /// Ambient pressure upstream of the throttle (Pa).
    #[arg(
        long = "ambient-pa",
        value_name = "P",
        default_value_t = 1.0e5,
        allow_negative_numbers = true
    )]
    ambient: f64,
    /// Ambient temperature (K); also the manifold's.
    #[arg(
        long = "ambient-k",
        value_name = "T",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    ambient_temperature: f64,
    /// Exhaust back pressure (Pa).
    #[arg(
        long = "exhaust-pa",
        value_name = "P",
        default_value_t = 1.05e5,
        allow_negative_numbers = true
    )]
    exhaust: f64,
    /// Exhaust gas temperature (K), of what flows back in.
    #[arg(
        long = "exhaust-k",
        value_name = "T",
        default_value_t = 900.0,
        allow_negative_numbers = true
    )]
    exhaust_temperature: f64,
    /// Wall temperature for Woschni's heat transfer (K).
    #[arg(
        long = "wall-k",
        value_name = "T",
        default_value_t = 450.0,
        allow_negative_numbers = true
    )]
    wall_temperature: f64,
    /// Valve discharge coefficient, (0, 1]; a valve set whose engine file maps C_D against
    /// L/D (`discharge`) uses its map instead.
    #[arg(
        long,
        value_name = "C",
        default_value_t = 0.7,
        allow_negative_numbers = true
    )]
    valve_cd: f64,
    /// Keep --spark-deg instead of searching MBT at each point.
    #[arg(long)]
    fixed_spark: bool,
    /// Sweep the spark too: each point at each of these sparks (degrees before TDC) instead
    /// of at MBT (a spark map).
    #[arg(
        long,
        value_name = "A,…",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    spark_list: Option<Vec<f64>>,
    /// Sweep the intake cam's phasing: shifts of its lift (crank degrees, positive later)
    /// added to the engine's own.
    #[arg(
        long,
        value_name = "S,…",
        value_delimiter = ',',
        default_value = "0",
        allow_hyphen_values = true
    )]
    intake_shift_list: Vec<f64>,
    /// Sweep the exhaust cam's phasing likewise.
    #[arg(
        long,
        value_name = "S,…",
        value_delimiter = ',',
        default_value = "0",
        allow_hyphen_values = true
    )]
    exhaust_shift_list: Vec<f64>,
    #[command(flatten)]
    burn: BurnArgs,
    /// Chen–Flynn friction coefficients A,B,C,D (Pa, –, Pa·s/m, Pa·s²/m²): torque_nm is then
    /// the brake torque; without them it is the indicated torque.
    #[arg(
        long,
        value_name = "A,B,C,D",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    chen_flynn: Option<Vec<f64>>,
    /// Cycles per evaluation (the one-cylinder model from its start; convergence is reported).
    #[arg(long, value_name = "K", default_value_t = 5)]
    cycles: usize,
    /// Steps per cycle: the grid of the records and of the intake-closing state, and the
    /// longest Runge–Kutta step (a multiple of 4, at least 72).
    #[arg(long, value_name = "S", default_value_t = 144)]
    steps_per_cycle: usize,
    #[command(flatten)]
    tolerance: ToleranceArg,
    /// Worker threads (default, or 0: every core).
    #[arg(long, value_name = "J")]
    jobs: Option<usize>,
    /// Also fit the mean-value engine (Eq. 2.1, 2.5) to the map's points, and write it to
    /// FILE (TOML) for `vengine transient`.
    #[arg(long, value_name = "FILE")]
    fit: Option<PathBuf>,
    /// Also write the map's tables over speed × throttle to FILE (.dcm) as DCM characteristic
    /// maps (KENNFELD, DCM format 2.0), for a calibration tool: torque, MAP, η_v, air, IMEP,
    /// the sparks and the rest of the columns, each under its column's name.
    #[arg(long, value_name = "FILE")]
    dcm: Option<PathBuf>,
    /// With --dcm or --tables-dir, also write the map's torque, air, speed-density η_v
    /// (against the manifold's density), throttle angle, sparks and exhaust temperature over
    /// speed × manifold pressure, at these pressures (Pa, rising), as a speed-density ECU's
    /// tables hold them: linear in MAP along each speed between its mapped points, and beyond
    /// them along its end segments (said; the throttle held within its mapped angles).
    #[arg(
        long = "dcm-map-axis-pa",
        value_name = "P,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    dcm_map_axis: Option<Vec<f64>>,
    /// With --dcm or --tables-dir, also write the map's torque, MAP, throttle angle, sparks
    /// and exhaust temperature over speed × relative load (air charge against the swept
    /// volume at 101325 Pa and 273.15 K, %), at these loads (rising), as a load-based ECU's
    /// tables hold them: linear in load along each speed between its mapped points, and
    /// beyond them along its end segments (said; the throttle held within its mapped angles).
    #[arg(
        long = "dcm-load-axis-pct",
        value_name = "L,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    dcm_load_axis: Option<Vec<f64>>,
    /// With --dcm or --tables-dir, also write the throttle angle, relative load, MAP, sparks,
    /// exhaust temperature, fuel flow and SFC over speed × torque (N·m, rising; torque_nm's:
    /// brake with --chen-flynn, else indicated), as a torque-structured ECU and a powertrain
    /// model's fuel map hold them: linear in torque along each speed between its mapped
    /// points, and beyond them along its end segments (said; the throttle held within its
    /// mapped angles); SFC from the fuel flow at the cell's own torque.
    #[arg(
        long = "dcm-torque-axis-nm",
        value_name = "T,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    dcm_torque_axis: Option<Vec<f64>>,
    /// Also write each table --dcm writes (and those of the axes above) into the directory DIR
    /// as a CSV matrix, DIR/NAME.csv: a header of the speeds, then a row at each value of the
    /// other axis, for a powertrain model's lookup tables (with or without --dcm).
    #[arg(long = "tables-dir", value_name = "DIR")]
    tables_dir: Option<PathBuf>,
    /// Also draw the map against speed, a curve for each throttle angle: torque, MAP, η_v,
    /// the spark, the exhaust temperature, SFC (and with --octane the knock integral).
    #[command(flatten)]
    plot: PlotArg,
}

/// The combustion flags shared by `cycle` and `map`.
#[derive(Debug, Args)]
struct BurnArgs {
    /// Start of combustion, crank degrees before firing TDC (map: the fixed spark, and MBT's
    /// first guess otherwise).
    #[arg(
        long = "spark-deg",
        value_name = "A",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    spark: f64,
    /// Burn duration (crank degrees).
    #[arg(
        long = "burn-deg",
        value_name = "D",
        default_value_t = 50.0,
        allow_negative_numbers = true
    )]
    burn: f64,
    /// Wiebe efficiency parameter a.
    #[arg(
        long,
        value_name = "a",
        default_value_t = 5.0,
        allow_negative_numbers = true
    )]
    wiebe_a: f64,
    /// Wiebe form factor m.
    #[arg(
        long,
        value_name = "m",
        default_value_t = 2.0,
        allow_negative_numbers = true
    )]
    wiebe_m: f64,
    /// Air–fuel mass ratio.
    #[arg(
        long,
        value_name = "R",
        default_value_t = 14.7,
        allow_negative_numbers = true
    )]
    afr: f64,
    /// Fuel's lower heating value (MJ/kg).
    #[arg(
        long = "lhv-mj-kg",
        value_name = "H",
        default_value_t = 43.4,
        allow_negative_numbers = true
    )]
    lhv: f64,
    /// The fuel's hydrogen/carbon atom ratio y of CH_y (1.87 for a typical gasoline, 4 for
    /// methane): with --afr it sets the burned gas's composition (NASA properties only).
    #[arg(
        long = "fuel-hc",
        value_name = "Y",
        default_value_t = 1.87,
        allow_negative_numbers = true
    )]
    fuel_hc: f64,
    /// Ignition delay: crank degrees from the spark to the start of the burn.
    #[arg(
        long = "ignition-delay-deg",
        value_name = "D",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    ignition_delay: f64,
    /// Burn duration against speed, RPM:DEG pairs (e.g. 1000:40,6000:60), linear between and
    /// held beyond; replaces --burn-deg.
    #[arg(
        long = "burn-map",
        value_name = "RPM:DEG,…",
        value_delimiter = ',',
        conflicts_with = "burn"
    )]
    burn_map: Option<Vec<String>>,
    /// Ignition delay against speed, RPM:DEG pairs; replaces --ignition-delay-deg.
    #[arg(
        long = "delay-map",
        value_name = "RPM:DEG,…",
        value_delimiter = ',',
        conflicts_with = "ignition_delay"
    )]
    delay_map: Option<Vec<String>>,
    /// Scale the ignition delay and burn duration with each cycle's mixture (residual gas,
    /// λ, and the charge's pressure and temperature compressed to TDC) by the laminar flame
    /// speed of this fuel (Metghalchi–Keck) and the viscosity: the delay and duration given
    /// then hold at --flame-reference.
    #[arg(long = "flame-speed", value_name = "FUEL")]
    flame_speed: Option<FlameFuel>,
    /// The unburned mixture at TDC at which the given delay and duration hold, for
    /// --flame-speed: pressure (Pa), temperature (K), burned-gas fraction (stoichiometric).
    /// Default 2.1e6,780,0.07 (the built-in engine's at full load, ASSUMED).
    #[arg(
        long = "flame-reference",
        value_name = "P,T,X",
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "flame_speed"
    )]
    flame_reference: Option<Vec<f64>>,
    /// Predict knock for a fuel of this octane number: the end gas's Livengood–Wu integral of
    /// Douaud and Eyzat's autoignition delay (their A = 17.68 ms, B = 3800 K, unless
    /// --knock-constants), from intake closing to the burn's end; 1 or more is knock.
    #[arg(long = "octane", value_name = "ON", allow_negative_numbers = true)]
    octane: Option<f64>,
    /// The knock correlation's A (ms) and B (K) in τ = A·(ON/100)^3.402·(p/1 atm)^−1.7·e^(B/T),
    /// for --octane: an engine's own knock tests recalibrate them.
    #[arg(
        long = "knock-constants",
        value_name = "A_MS,B_K",
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "octane"
    )]
    knock_constants: Option<Vec<f64>>,
    /// The knock margin (°) of --mbt's and map's knock-limited spark: held this much later
    /// than the borderline of knock, as an ECU's spark calibration keeps a few degrees from it
    /// (MBT kept where MBT plus the margin does not knock). Default 0, the borderline itself.
    #[arg(
        long = "knock-margin-deg",
        value_name = "DEG",
        allow_negative_numbers = true,
        requires = "octane"
    )]
    knock_margin_deg: Option<f64>,
}

impl BurnArgs {
    /// The knock model of `--octane` and `--knock-constants`, checked.
    fn knock(&self) -> anyhow::Result<Option<vengine::analytic::KnockModel>> {
        let Some(octane) = self.octane else {
            return Ok(None);
        };
        if !(octane.is_finite() && octane > 0.0 && octane <= 150.0) {
            bail!(
                "--octane {octane}: must be an octane number in (0, 150] (the correlation's data span 80–100)"
            );
        }
        let mut model = vengine::analytic::KnockModel::douaud_eyzat(octane);
        match self.knock_constants.as_deref() {
            None => {}
            Some(&[a, b]) if a.is_finite() && a > 0.0 && b.is_finite() && b > 0.0 => {
                model.prefactor = a * 1e-3;
                model.activation_temperature = b;
            }
            Some(v) => {
                bail!("--knock-constants {v:?}: needs two positive values, A (ms) and B (K)")
            }
        }
        if let Some(margin) = self.knock_margin_deg {
            if !(margin.is_finite() && (0.0..=KNOCK_MARGIN_MAX_DEG).contains(&margin)) {
                bail!(
                    "--knock-margin-deg {margin}: must be from 0 to {KNOCK_MARGIN_MAX_DEG}° (a retard from the knock borderline)"
                );
            }
            model.spark_margin = margin.to_radians();
        }
        Ok(Some(model))
    }
}

/// The map's columns `--dcm` writes, with what each is and its unit: all but the axes, the
/// diagnostics and the settings a map point is keyed by.
const MAP_DCM_COLUMNS: [(&str, &str, &str); 19] = [
    (
        "torque_nm",
        "torque (brake with --chen-flynn, else indicated)",
        "Nm",
    ),
    ("map_pa", "manifold absolute pressure", "Pa"),
    (
        "volumetric_efficiency",
        "volumetric efficiency against the ambient density",
        "-",
    ),
    ("air_mass_kg_per_cycle", "air per cylinder and cycle", "kg"),
    ("imep_pa", "net indicated mean effective pressure", "Pa"),
    (
        "bmep_pa",
        "brake mean effective pressure (Chen-Flynn)",
        "Pa",
    ),
    (
        "fmep_pa",
        "friction mean effective pressure (Chen-Flynn)",
        "Pa",
    ),
    ("spark_deg", "spark advance used", "deg BTDC"),
    ("mbt_spark_deg", "spark advance of MBT", "deg BTDC"),
    ("peak_pressure_pa", "peak cylinder pressure", "Pa"),
    (
        "peak_pressure_deg",
        "cycle angle of the peak cylinder pressure (0 = firing TDC)",
        "deg",
    ),
    (
        "residual_fraction",
        "residual gas fraction at intake closing",
        "-",
    ),
    ("ignition_delay_deg", "ignition delay", "deg"),
    ("burn_deg", "burn duration", "deg"),
    (
        "exhaust_temperature_k",
        "mean temperature of the exhausted gas",
        "K",
    ),
    ("fuel_kg_per_cycle", "fuel per cylinder and cycle", "kg"),
    (
        "sfc_g_kwh",
        "specific fuel consumption on torque_nm's work",
        "g/kWh",
    ),
    ("knock_integral", "knock integral (1 or more knocks)", "-"),
    (
        "knock_onset_deg",
        "cycle angle of the knock onset (0 = firing TDC)",
        "deg",
    ),
];

/// Index of the map CSV's column `name` (one of [`MAP_HEADER`]'s).
fn map_column(name: &str) -> usize {
    MAP_HEADER
        .split(',')
        .position(|h| h == name)
        .expect("a map column")
}

/// `values` sorted, each once: a table's axis.
fn sorted_distinct(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The map's `rows` as a wide table against speed, a column for each quantity at each of
/// `throttles` (`torque_nm at 20°`, …, rows sorted by speed), and the plot `map --plot`
/// draws of it: a panel a quantity, a curve a throttle angle (NaN cells are gaps), the knock
/// integral's panel only with a knock model.
fn map_plot(throttles: &[f64], rows: &[Vec<f64>], knock: bool) -> (String, PlotSpec) {
    let mut quantities = vec![
        ("torque_nm", "torque (N·m)", 1.0),
        ("map_pa", "manifold pressure (kPa)", 1e-3),
        ("volumetric_efficiency", "volumetric efficiency (–)", 1.0),
        ("spark_deg", "spark (° before TDC)", 1.0),
        ("exhaust_temperature_k", "exhaust temperature (K)", 1.0),
        ("sfc_g_kwh", "specific fuel consumption (g/kWh)", 1.0),
    ];
    if knock {
        quantities.push(("knock_integral", "knock integral (–)", 1.0));
    }
    let throttles = sorted_distinct(throttles.iter().copied());
    let speeds = sorted_distinct(rows.iter().map(|r| r[0]));
    let mut table = String::from("rpm");
    for (name, _, _) in &quantities {
        for t in &throttles {
            table.push_str(&format!(",{name} at {t}°"));
        }
    }
    table.push('\n');
    for n in &speeds {
        table.push_str(&n.to_string());
        for (name, _, _) in &quantities {
            let k = map_column(name);
            for &t in &throttles {
                let v = rows
                    .iter()
                    .find(|r| r[0] == *n && r[1] == t)
                    .map_or(f64::NAN, |r| r[k]);
                table.push_str(&format!(",{v}"));
            }
        }
        table.push('\n');
    }
    let spec = PlotSpec {
        title: "vengine map: against speed, a curve a throttle angle".into(),
        x_column: "rpm".into(),
        x_label: "engine speed (rev/min)".into(),
        panels: quantities
            .iter()
            .map(|(name, label, scale)| {
                Panel::new(label, &[&format!("{name} at *")]).scaled(*scale)
            })
            .collect(),
    };
    (table, spec)
}

/// What `--dcm-map-axis-pa` writes over speed × MAP: map columns (described as in
/// [`MAP_DCM_COLUMNS`], the throttle angle as [`THROTTLE_DCM`]) and the speed-density η_v
/// computed from the air and MAP columns ([`SPEED_DENSITY_VE`]).
const MAP_DCM_OVER_MAP: [&str; 7] = [
    "torque_nm",
    "air_mass_kg_per_cycle",
    SPEED_DENSITY_VE.0,
    "throttle_deg",
    "spark_deg",
    "mbt_spark_deg",
    "exhaust_temperature_k",
];

/// What `--dcm-load-axis-pct` writes over speed × relative load: map columns (described as
/// in [`MAP_DCM_COLUMNS`], the throttle angle as [`THROTTLE_DCM`]).
const MAP_DCM_OVER_LOAD: [&str; 6] = [
    "torque_nm",
    "map_pa",
    "throttle_deg",
    "spark_deg",
    "mbt_spark_deg",
    "exhaust_temperature_k",
];

/// What `--dcm-torque-axis-nm` writes over speed × torque, with SFC after the fuel flow
/// ([`FUEL_FLOW`]): map columns (described as in [`MAP_DCM_COLUMNS`], the throttle angle as
/// [`THROTTLE_DCM`]) and the relative load ([`RELATIVE_LOAD`]).
const MAP_DCM_OVER_TORQUE: [&str; 7] = [
    "throttle_deg",
    RELATIVE_LOAD.0,
    "map_pa",
    "spark_deg",
    "mbt_spark_deg",
    "exhaust_temperature_k",
    FUEL_FLOW.0,
];

/// The whole engine's fuel flow `--dcm-torque-axis-nm` writes: its name, what it is, its unit.
const FUEL_FLOW: (&str, &str, &str) = ("fuel_flow_kg_h", "fuel flow of the engine", "kg/h");

/// The largest torque `--dcm-torque-axis-nm` takes, either way (N·m).
const TORQUE_AXIS_MAX_NM: f64 = 1e6;

/// The speed-density η_v `--dcm-map-axis-pa` writes: its name, what it is, its unit.
const SPEED_DENSITY_VE: (&str, &str, &str) = (
    "volumetric_efficiency_manifold",
    "volumetric efficiency against the manifold's density (speed-density)",
    "-",
);

/// The relative load `--dcm` writes over speed × throttle, and `--dcm-load-axis-pct`'s axis:
/// its name, what it is, its unit.
const RELATIVE_LOAD: (&str, &str, &str) = (
    "relative_load_pct",
    "relative air charge: air per cylinder and cycle against the swept volume at 101325 Pa, 273.15 K",
    "%",
);

/// The throttle angle as the tables over MAP and load write it (the inverse of the map's own
/// axis): its name, what it is, its unit.
const THROTTLE_DCM: (&str, &str, &str) = ("throttle_deg", "throttle angle", "deg");

/// The highest relative load `--dcm-load-axis-pct` takes (%): ten times the swept volume's
/// standard charge, beyond any boost.
const RELATIVE_LOAD_MAX_PCT: f64 = 1000.0;

/// The standard conditions the relative load is reckoned against (Pa, K): 1013.25 hPa and
/// 0 °C, as the ECUs' relative air charge is (100% the swept volume full of air at them).
const RELATIVE_LOAD_REFERENCE: (f64, f64) = (101_325.0, 273.15);

/// A map row's value of a quantity `--dcm` writes.
type RowValue<'a> = Box<dyn Fn(&[f64]) -> f64 + 'a>;

/// A quantity `--dcm` writes: its name, what it is, its unit, and its value at a map row.
struct DcmQuantity<'a> {
    name: &'static str,
    description: &'static str,
    unit: &'static str,
    value: RowValue<'a>,
}

impl<'a> DcmQuantity<'a> {
    /// The quantity `(name, description, unit)` whose value at a row is `value`'s.
    fn new(entry: (&'static str, &'static str, &'static str), value: RowValue<'a>) -> Self {
        let (name, description, unit) = entry;
        Self {
            name,
            description,
            unit,
            value,
        }
    }

    /// The map column `name`, described as in [`MAP_DCM_COLUMNS`] (or [`THROTTLE_DCM`]).
    fn column(name: &str) -> Self {
        let entry = *MAP_DCM_COLUMNS
            .iter()
            .chain([&THROTTLE_DCM])
            .find(|c| c.0 == name)
            .expect("a --dcm column");
        let k = map_column(name);
        Self::new(entry, Box::new(move |r| r[k]))
    }
}

/// The relative load (%) of a map row: 100·m_air/(V_s·ρ_0), ρ_0 = p_0/(R·T_0) the air's
/// density at [`RELATIVE_LOAD_REFERENCE`]; `swept_volume` V_s (m³), `gas_constant` R (J/(kg·K)).
fn relative_load(swept_volume: f64, gas_constant: f64) -> RowValue<'static> {
    let (p0, t0) = RELATIVE_LOAD_REFERENCE;
    let per_kg = 100.0 * gas_constant * t0 / (swept_volume * p0);
    let air = map_column("air_mass_kg_per_cycle");
    Box::new(move |r| r[air] * per_kg)
}

/// The axis of DCM tables over speed × a quantity other than the throttle: the flag that gave
/// it, the tables' name suffix (`over_map`), the axis' description (`MAP`) and unit, its
/// values (rising), and its value at a map row.
struct DcmAxis<'a> {
    flag: &'static str,
    suffix: &'static str,
    label: &'static str,
    unit: &'static str,
    at: &'a [f64],
    of_row: RowValue<'a>,
}

/// The map's `rows` as DCM characteristic maps over speed × `axis`, each of `quantities` named
/// `<quantity>_<suffix>`: along each mapped speed the quantity linear in the axis' quantity
/// between the speed's points and along its end segments beyond them (the mean-value engine's
/// own tables, `MapTable`). The throttle angle (the map's own axis, inverted) is held within
/// each speed's mapped angles, and left out where the axis' quantity does not rise with it at
/// some speed, since it is then no function of it. With the quantities left out (as
/// [`map_dcm_tables`]'), and how many cells of the grid lie beyond their speed's mapped points,
/// of how many.
fn map_dcm_over(
    axis: &DcmAxis,
    quantities: &[DcmQuantity],
    rows: &[Vec<f64>],
) -> (
    Vec<vengine::dcm::CharacteristicMap>,
    Vec<LeftOut>,
    (usize, usize),
) {
    let speeds = sorted_distinct(rows.iter().map(|r| r[0]));
    // each speed's rows, by throttle
    let by_speed: Vec<Vec<&Vec<f64>>> = speeds
        .iter()
        .map(|&n| {
            let mut r: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] == n).collect();
            r.sort_by(|a, b| a[1].total_cmp(&b[1]));
            r
        })
        .collect();
    // the cells beyond their speed's mapped points
    let mut outside = 0;
    for at_speed in &by_speed {
        let (lo, hi) = at_speed
            .iter()
            .map(|r| (axis.of_row)(r))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            });
        outside += axis.at.iter().filter(|&&p| p < lo || p > hi).count();
    }
    // the first speed at which the axis' quantity does not rise with the throttle
    let falling = speeds.iter().zip(&by_speed).find_map(|(&n, at_speed)| {
        at_speed
            .windows(2)
            .any(|w| (axis.of_row)(w[0]) >= (axis.of_row)(w[1]))
            .then_some(n)
    });
    let (mut maps, mut left) = (Vec::new(), Vec::new());
    for quantity in quantities {
        let name = format!("{}_{}", quantity.name, axis.suffix);
        if let (true, Some(n)) = (quantity.name == THROTTLE_DCM.0, falling) {
            left.push((
                name,
                Some(format!(
                    "the {} does not rise with the throttle at {n} rev/min, so the throttle is no function of it",
                    axis.label
                )),
            ));
            continue;
        }
        let missing = rows
            .iter()
            .filter(|r| !(quantity.value)(r).is_finite())
            .count();
        if missing == rows.len() {
            left.push((name, None));
            continue;
        }
        if missing > 0 {
            left.push((
                name,
                Some(format!(
                    "no value at {missing} of the map's {} points to interpolate between",
                    rows.len()
                )),
            ));
            continue;
        }
        let points: Vec<(f64, f64, f64)> = rows
            .iter()
            .map(|r| ((axis.of_row)(r), r[0], (quantity.value)(r)))
            .collect();
        let table = match vengine::analytic::MapTable::new(&points) {
            Ok(table) => table,
            Err(e) => {
                left.push((name, Some(format!("no table over {}: {e}", axis.label))));
                continue;
            }
        };
        // the throttle held within each speed's mapped angles: beyond them it is no angle
        // the map has seen, and near full load, where the torque or air hardly rises with it,
        // its end segment's extrapolation runs away
        let held = |i: usize, value: f64| {
            if quantity.name != THROTTLE_DCM.0 {
                return value;
            }
            let angles = &by_speed[i];
            value.clamp(angles[0][1], angles[angles.len() - 1][1])
        };
        maps.push(vengine::dcm::CharacteristicMap {
            name,
            description: format!("{}, over {}", quantity.description, axis.label),
            units: ["1/min".into(), axis.unit.into(), quantity.unit.into()],
            x: speeds.clone(),
            y: axis.at.to_vec(),
            values: axis
                .at
                .iter()
                .map(|&p| {
                    speeds
                        .iter()
                        .enumerate()
                        .map(|(i, &n)| held(i, table.at(p, n)))
                        .collect()
                })
                .collect(),
        });
    }
    (maps, left, (outside, axis.at.len() * speeds.len()))
}

/// `sfc_g_kwh_over_torque`, the specific fuel consumption at each cell of the tables over
/// speed × torque (`torques`, N·m) from their fuel flow ṁ_f (kg/h) at the cell's torque T
/// and speed N: sfc = ṁ_f·10⁶/(T·2πN/60) g/kWh. Left out (with why) where the fuel flow is
/// (then as it), or where the axis reaches a torque that is not positive.
fn over_torque_sfc(
    over: &[vengine::dcm::CharacteristicMap],
    torques: &[f64],
) -> Result<vengine::dcm::CharacteristicMap, LeftOut> {
    let name = "sfc_g_kwh_over_torque".to_string();
    let Some(flow) = over
        .iter()
        .find(|m| m.name == format!("{}_over_torque", FUEL_FLOW.0))
    else {
        return Err((
            name,
            Some("no fuel flow over torque to take it from".into()),
        ));
    };
    if let Some(t) = torques.iter().find(|&&t| t <= 0.0) {
        return Err((
            name,
            Some(format!(
                "the torque axis reaches {t} N·m, where the engine gives no work to reckon it on"
            )),
        ));
    }
    let (_, description, unit) = *MAP_DCM_COLUMNS
        .iter()
        .find(|c| c.0 == "sfc_g_kwh")
        .expect("a --dcm column");
    Ok(vengine::dcm::CharacteristicMap {
        name,
        description: format!("{description}, over torque"),
        units: ["1/min".into(), "Nm".into(), unit.into()],
        x: flow.x.clone(),
        y: flow.y.clone(),
        values: flow
            .values
            .iter()
            .zip(torques)
            .map(|(row, &t)| {
                row.iter()
                    .zip(&flow.x)
                    .map(|(&f, &n)| f * 1e6 / (t * rpm_to_rad_s(n)))
                    .collect()
            })
            .collect(),
    })
}

/// Where the mean-value engine's run `states` takes its manifold pressure beyond the fit's
/// mapped pressures at its speed (by more than 1%; `points` the fit's (rev/min, MAP (Pa), _)):
/// the tables then extrapolate along their end segments (a polynomial beyond its data). At a
/// speed between two mapped ones a pressure is mapped where both speeds' points reach it;
/// beyond the mapped speeds, where the end speed's do. Said of the state furthest out.
fn beyond_mapped_pressures(
    points: &[[f64; 3]],
    states: &[vengine::analytic::MeanValueState],
) -> Option<String> {
    let speeds = sorted_distinct(points.iter().map(|q| q[0]));
    let range = |n: f64| {
        points
            .iter()
            .filter(|q| q[0] == n)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q[1]), hi.max(q[1]))
            })
    };
    let ranges: Vec<(f64, f64)> = speeds.iter().map(|&n| range(n)).collect();
    let mut worst: Option<(f64, &vengine::analytic::MeanValueState, (f64, f64))> = None;
    for st in states {
        let k = speeds.partition_point(|&n| n < st.speed_rpm);
        let (lo, hi) = match k {
            0 => ranges[0],
            k if k == speeds.len() => ranges[k - 1],
            k if speeds[k] == st.speed_rpm => ranges[k],
            k => (
                ranges[k - 1].0.max(ranges[k].0),
                ranges[k - 1].1.min(ranges[k].1),
            ),
        };
        let p = st.manifold_pressure;
        let out = (lo / p - 1.0).max(p / hi - 1.0);
        if out > 0.01 && worst.is_none_or(|w| out > w.0) {
            worst = Some((out, st, (lo, hi)));
        }
    }
    worst.map(|(_, st, (lo, hi))| {
        format!(
            "the mean-value model's MAP reaches {:.1} kPa at {:.0} rev/min ({:.3} s), beyond the fit's mapped pressures there ({:.1} to {:.1} kPa): its tables extrapolate",
            st.manifold_pressure * 1e-3,
            st.speed_rpm,
            st.time,
            lo * 1e-3,
            hi * 1e-3
        )
    })
}

/// A map column `--dcm` leaves out, and why (none where the map did not compute it).
type LeftOut = (String, Option<String>);

/// The map's `rows` (its CSV's columns) as DCM characteristic maps over `rpms` × `throttles`:
/// `quantities` in their order, and those left out: with no value at any point (not
/// computed in this map; no reason), and with a value missing at some (DCM holds none; the
/// reason names the first such point). Errs if a point of the grid has no row.
fn map_dcm_tables(
    rpms: &[f64],
    throttles: &[f64],
    quantities: &[DcmQuantity],
    rows: &[Vec<f64>],
) -> anyhow::Result<(Vec<vengine::dcm::CharacteristicMap>, Vec<LeftOut>)> {
    let (x, y) = (
        sorted_distinct(rpms.iter().copied()),
        sorted_distinct(throttles.iter().copied()),
    );
    let row_at = |rpm: f64, throttle: f64| {
        rows.iter()
            .find(|r| r[0] == rpm && r[1] == throttle)
            .ok_or_else(|| anyhow!("--dcm: no map point at {rpm} rev/min, {throttle}°"))
    };
    let grid: Vec<Vec<&Vec<f64>>> = y
        .iter()
        .map(|&t| x.iter().map(|&n| row_at(n, t)).collect())
        .collect::<anyhow::Result<_>>()?;
    let (mut maps, mut left) = (Vec::new(), Vec::new());
    for quantity in quantities {
        let values: Vec<Vec<f64>> = grid
            .iter()
            .map(|row| row.iter().map(|r| (quantity.value)(r)).collect())
            .collect();
        let missing = values.iter().flatten().filter(|v| !v.is_finite()).count();
        if missing == values.len() * x.len() {
            left.push((quantity.name.to_string(), None));
            continue;
        }
        if missing > 0 {
            let (j, i) = values
                .iter()
                .enumerate()
                .find_map(|(j, r)| r.iter().position(|v| !v.is_finite()).map(|i| (j, i)))
                .expect("a missing value");
            left.push((
                quantity.name.to_string(),
                Some(format!(
                    "no value at {missing} of its {} points (the first at {} rev/min, {}°), and DCM holds numbers only",
                    values.len() * x.len(),
                    x[i],
                    y[j]
                )),
            ));
            continue;
        }
        maps.push(vengine::dcm::CharacteristicMap {
            name: quantity.name.into(),
            description: quantity.description.into(),
            units: ["1/min".into(), "deg".into(), quantity.unit.into()],
            x: x.clone(),
            y: y.clone(),
            values,
        });
    }
    Ok((maps, left))
}

/// Refuses `path` (given to `flag`) where its directory does not exist: for a file written
/// only after a long computation, said before it.
fn check_directory_exists(flag: &str, path: &Path) -> anyhow::Result<()> {
    if let Some(directory) = vengine::tables::missing_directory(path) {
        bail!(
            "{flag} {}: no directory {} to write it in",
            path.display(),
            directory.display()
        );
    }
    Ok(())
}

/// The largest knock margin `--knock-margin-deg` takes (°): a calibration keeps a few.
const KNOCK_MARGIN_MAX_DEG: f64 = 20.0;

/// What the reduced engine's tables are made from (`transient --traced-source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TracedSource {
    /// The whole engine behind its manifold at steady throttles.
    Engine,
    /// One cylinder breathing from a manifold held at each pressure.
    Cylinder,
}

/// The most cycles the whole engine runs at each of the reduced engine's steady throttles
/// (`--traced-source engine`), from where one cylinder's tables have it settle, if its MAP and
/// charge have not stopped moving before (`STOP_CHANGE`): the manifold settles to 1e-4 of its
/// pressure in about 16 at light load, to 1e-5 in about 20; at higher loads in fewer.
const TRACED_ENGINE_CYCLES: usize = 30;

/// A fuel of the laminar flame-speed correlation (`--flame-speed`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum FlameFuel {
    /// Gasoline (the reference fuel RMFD-303).
    Gasoline,
    /// Isooctane.
    Isooctane,
    /// Propane.
    Propane,
    /// Methanol.
    Methanol,
}

impl FlameFuel {
    /// Its coefficients.
    fn coefficients(self) -> vengine::analytic::FlameSpeedFuel {
        use vengine::analytic::FlameSpeedFuel as F;
        match self {
            Self::Gasoline => F::GASOLINE,
            Self::Isooctane => F::ISOOCTANE,
            Self::Propane => F::PROPANE,
            Self::Methanol => F::METHANOL,
        }
    }

    /// Its name on the command line and in a map's record.
    fn name(self) -> String {
        use clap::ValueEnum;
        self.to_possible_value()
            .expect("every fuel has a name")
            .get_name()
            .to_string()
    }

    /// The fuel a map's record names.
    fn named(name: &str) -> anyhow::Result<Self> {
        use clap::ValueEnum;
        Self::from_str(name, false).map_err(|_| {
            anyhow!("flame_speed = {name:?}: not a fuel of the flame-speed correlation")
        })
    }
}

/// A `--burn-map` or `--delay-map`: RPM:DEG pairs, speeds rising, as a speed map (deg).
fn schedule_of(flag: &str, pairs: &[String]) -> anyhow::Result<vengine::analytic::RpmMap> {
    let mut speeds = Vec::new();
    let mut values = Vec::new();
    for pair in pairs {
        let parsed = pair.split_once(':').and_then(|(n, d)| {
            Some((n.trim().parse::<f64>().ok()?, d.trim().parse::<f64>().ok()?))
        });
        match parsed {
            Some((n, d)) if n.is_finite() && n > 0.0 && d.is_finite() => {
                speeds.push(rpm_to_rad_s(n));
                values.push(d);
            }
            _ => bail!("{flag} {pair:?}: each entry must be RPM:DEG with a positive speed"),
        }
    }
    vengine::analytic::RpmMap::new(speeds, values).map_err(|e| anyhow!("{flag} {pairs:?}: {e}"))
}

impl BurnArgs {
    /// The burn duration (°) and the ignition delay (°) at `rpm`, from the maps if given.
    fn at(&self, rpm: f64) -> anyhow::Result<(f64, f64)> {
        let duration = match &self.burn_map {
            Some(m) => schedule_of("--burn-map", m)?.at(rpm_to_rad_s(rpm)),
            None => self.burn,
        };
        let delay = match &self.delay_map {
            Some(m) => schedule_of("--delay-map", m)?.at(rpm_to_rad_s(rpm)),
            None => self.ignition_delay,
        };
        if !(duration.is_finite() && duration > 0.0 && duration <= 360.0) {
            bail!("burn duration {duration}° at {rpm} rev/min: must be in (0, 360] degrees (--burn-deg, --burn-map)");
        }
        if !(delay.is_finite() && (0.0..=90.0).contains(&delay)) {
            bail!("ignition delay {delay}° at {rpm} rev/min: must be in [0, 90] degrees (--ignition-delay-deg, --delay-map)");
        }
        Ok((duration, delay))
    }
}

#[derive(Debug, Args)]
struct CycleArgs {
    #[command(flatten)]
    breathing: MotoredArgs,
    #[command(flatten)]
    burn: BurnArgs,
    /// Search the spark of maximum net IMEP (MBT) from 0 to 60° before TDC and run at it
    /// (--spark-deg is then ignored).
    #[arg(long)]
    mbt: bool,
    /// With --octane: calibrate the knock correlation to a test bed's borderline spark.
    /// Given --spark-deg at the bed's borderline and its conditions, print the A (ms) that
    /// makes the last cycle's knock integral 1 there, for --knock-constants (exact: the
    /// integral goes as 1/A, and nothing else depends on A).
    #[arg(long, requires = "octane", conflicts_with = "mbt")]
    knock_borderline: bool,
}

#[derive(Debug, Args)]
struct MotoredArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    plot: PlotArg,
    /// Engine speed (rev/min).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 3000.0,
        allow_negative_numbers = true
    )]
    rpm: f64,
    /// Intake manifold pressure, MAP (Pa).
    #[arg(
        long = "map-pa",
        value_name = "P",
        default_value_t = 1.0e5,
        allow_negative_numbers = true
    )]
    map: f64,
    /// Intake manifold temperature (K).
    #[arg(
        long = "manifold-k",
        value_name = "T",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    manifold_temperature: f64,
    /// Exhaust back pressure (Pa).
    #[arg(
        long = "exhaust-pa",
        value_name = "P",
        default_value_t = 1.05e5,
        allow_negative_numbers = true
    )]
    exhaust: f64,
    /// Exhaust temperature (K), of the gas that flows back in.
    #[arg(
        long = "exhaust-k",
        value_name = "T",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    exhaust_temperature: f64,
    /// Discharge coefficient of the valves, (0, 1]; a valve set whose engine file maps C_D
    /// against L/D (`discharge`) uses its map instead.
    #[arg(
        long,
        value_name = "C",
        default_value_t = 0.7,
        allow_negative_numbers = true
    )]
    discharge_coefficient: f64,
    /// Cycles to run (the last one is written; its start is the previous ones' end).
    #[arg(long, value_name = "K", default_value_t = 8)]
    cycles: usize,
    /// Steps per 720° cycle, the rows of the step table and the longest Runge–Kutta step (a
    /// multiple of 4, 72 to 1 440 000).
    #[arg(long, value_name = "S", default_value_t = 1440)]
    steps_per_cycle: usize,
    #[command(flatten)]
    tolerance: ToleranceArg,
    /// Working-gas properties.
    #[arg(long, value_enum, default_value = "nasa")]
    properties: Properties,
    /// One row per cycle (masses, volumetric efficiency, IMEP, PMEP, peak, balances) instead of
    /// the last cycle step by step.
    #[arg(long)]
    summary: bool,
    /// Walls at this temperature (K) exchange heat with the gas by Woschni's correlation;
    /// without it the cylinder is adiabatic.
    #[arg(long = "wall-k", value_name = "T", allow_negative_numbers = true)]
    wall_temperature: Option<f64>,
    /// Chen–Flynn friction coefficients A (Pa), B (–), C (Pa·s/m), D (Pa·s²/m²), comma-separated:
    /// adds FMEP = A + B·p_max + C·S̄p + D·S̄p², BMEP = IMEP net − FMEP and the engine's brake
    /// torque BMEP·V_d/(4π) (all its cylinders alike) to the summary.
    #[arg(
        long,
        value_name = "A,B,C,D",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    chen_flynn: Option<Vec<f64>>,
    /// Crankcase pressure (Pa) under the piston, for the step table's gas torque.
    #[arg(
        long = "crankcase-pa",
        value_name = "P",
        default_value_t = 1.0e5,
        allow_negative_numbers = true
    )]
    crankcase: f64,
    /// Hold the valves shut: a closed cylinder compressing and expanding the exhaust-state gas
    /// it starts with at firing TDC (needs no [cams] or [valves]).
    #[arg(long)]
    valves_shut: bool,
}

/// Valves held shut.
struct ShutValves;

impl vengine::analytic::sies::Valvetrain for ShutValves {
    fn areas(&self, _cycle_angle: f64, _speed: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}

#[derive(Debug, Args)]
struct BalanceArgs {
    #[command(flatten)]
    common: Common,
    /// Engine speed (rev/min).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 6000.0,
        allow_negative_numbers = true
    )]
    rpm: f64,
    /// Counterweight: the fraction of each cylinder's reciprocating mass the crank balances
    /// (the rod's rotating share is always balanced).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    counterweight: f64,
    /// Cylinder pitch along the crankshaft (m) of an inline engine without a [[cylinder]]
    /// table; default 1.2 bores.
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pitch_m: Option<f64>,
    /// Highest order listed.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 8.0,
        allow_negative_numbers = true
    )]
    max_order: f64,
    /// The forces and moments over one revolution instead of their orders.
    #[arg(long)]
    time_series: bool,
}

#[derive(Debug, Args)]
struct ValveSignalArgs {
    #[command(flatten)]
    common: Common,
    /// The intake valve's sensor log: CSV with `theta_deg` (engine angle, increasing, over at
    /// least one cycle) and `volts` columns.
    #[arg(long, value_name = "FILE")]
    intake: PathBuf,
    /// The exhaust valve's sensor log, same columns.
    #[arg(long, value_name = "FILE")]
    exhaust: PathBuf,
    /// The cylinder (1-based) whose intake valve carries the sensor.
    #[arg(long, value_name = "K", default_value_t = 1)]
    intake_cylinder: usize,
    /// The cylinder (1-based) whose exhaust valve carries the sensor.
    #[arg(long, value_name = "K", default_value_t = 1)]
    exhaust_cylinder: usize,
    /// Sensor gain (m of lift per volt): lift = gain × (volts − offset), seated below 0.
    #[arg(long, value_name = "G", allow_negative_numbers = true)]
    gain_m_per_v: f64,
    /// Sensor output (V) with the valve seated.
    #[arg(
        long,
        value_name = "V",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    offset_v: f64,
    /// Engine-angle step (degrees) of the output cycle.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
}

#[derive(Debug, Args)]
struct ValvetrainArgs {
    #[command(flatten)]
    common: Common,
    /// Engine speed (rev/min), for the phasing and rocker-ratio maps.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    rpm: f64,
    /// Engine-angle step (degrees).
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
    /// Add the flow-model inputs: the engine's total intake and exhaust valve areas (Fig. 9.22)
    /// and each cylinder's volume rate split into intake and exhaust shares (Eq. 11.1–11.2).
    #[arg(long)]
    flow_inputs: bool,
}

#[derive(Debug, Subcommand)]
enum CamCommand {
    /// A designed lobe (Eq. 5.3–5.6) as a profile: cam angle (deg), radius (mm).
    Build(CamBuildArgs),
    /// A profile's flat-follower lift and effective radius over one cycle (parry contact).
    Solve(CamSolveArgs),
    /// Time an intake and an exhaust lift curve and export them together (Ch. 5.3).
    Time(CamTimeArgs),
}

#[derive(Debug, Args)]
struct CamTimeArgs {
    /// Intake lift file (the thesis' solver output or `cam solve` CSV).
    #[arg(long, value_name = "FILE")]
    intake: PathBuf,
    /// Exhaust lift file.
    #[arg(long, value_name = "FILE")]
    exhaust: PathBuf,
    /// Shift the intake curve by this many crank degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, conflicts_with_all = ["ivo_deg", "ivc_deg"])]
    intake_shift_deg: Option<f64>,
    /// Or: shift it so the intake opens (at the check lift) at this crank angle.
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        conflicts_with = "ivc_deg"
    )]
    ivo_deg: Option<f64>,
    /// Or: shift it so the intake closes (at the check lift) at this crank angle.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    ivc_deg: Option<f64>,
    /// Shift the exhaust curve by this many crank degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, conflicts_with_all = ["evo_deg", "evc_deg"])]
    exhaust_shift_deg: Option<f64>,
    /// Or: shift it so the exhaust opens (at the check lift) at this crank angle.
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        conflicts_with = "evc_deg"
    )]
    evo_deg: Option<f64>,
    /// Or: shift it so the exhaust closes (at the check lift) at this crank angle.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    evc_deg: Option<f64>,
    /// Lift at which opening and closing are read (m); 0 reads them where the lift leaves zero (1 nm).
    #[arg(
        long,
        value_name = "L",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    check_lift_m: f64,
    /// Output format: CSV, or the thesis' five tab-delimited columns in mm.
    #[arg(long, value_enum, default_value = "csv")]
    format: ProfileFormat,
    /// Write to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Follower {
    /// A flat-faced follower (bucket tappet): touches the lobe's convex hull.
    Flat,
    /// An in-line roller of `--roller-radius-m`: rides concave flanks it fits into.
    Roller,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ProfileFormat {
    /// CSV with a header row.
    Csv,
    /// The thesis' tab-delimited, headerless files in mm.
    Thesis,
}

#[derive(Debug, Args)]
struct CamBuildArgs {
    /// Base-circle diameter (m).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    base_diameter_m: f64,
    /// Maximum lobe height (m).
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    max_lift_m: f64,
    /// Opening ramp (cam degrees).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    opening_deg: f64,
    /// Closing ramp (cam degrees).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    closing_deg: f64,
    /// Dwell at full lift (cam degrees).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    dwell_deg: f64,
    /// Smoothing factor u (≥ 1).
    #[arg(
        long,
        value_name = "U",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    smoothing: f64,
    /// Points over the revolution.
    #[arg(long, value_name = "N", default_value_t = 360)]
    points: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: ProfileFormat,
    /// Write to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct CamSolveArgs {
    #[command(flatten)]
    plot: PlotArg,
    /// The lobe profile: cam angle (deg, evenly stepped from 0), radius (mm); tab, comma or space separated.
    #[arg(long, value_name = "FILE")]
    profile: PathBuf,
    /// Valve clearance (m): lift below it does not open the valve.
    #[arg(
        long,
        value_name = "C",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    clearance_m: f64,
    /// Cam rotation seen from the follower's side.
    #[arg(long, value_enum, default_value = "ccw")]
    direction: Direction,
    /// Follower: a flat face (the thesis) or an in-line roller.
    #[arg(long, value_enum, default_value = "flat")]
    follower: Follower,
    /// Roller radius (m), with `--follower roller`.
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    roller_radius_m: Option<f64>,
    /// The base circle's diameter (m), lift measured from it (by micrometer, say); without
    /// it, from the profile's smallest radius (on a noisy reading, its lowest).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    base_diameter_m: Option<f64>,
    /// Valve-spring preload (N) at zero lift: adds `spring_force_n, cam_torque_nm` columns.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    spring_preload_n: Option<f64>,
    /// Valve-spring rate (N/m) at the follower: adds the torque columns too.
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    spring_rate_n_m: Option<f64>,
    /// Crank-angle step (degrees) over 0–720.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
    /// Resample the profile to N points (periodic monotone cubic, PCHIP) before anything else.
    #[arg(long, value_name = "N")]
    resample: Option<usize>,
    /// Savitzky–Golay smoothing of the radius: samples each side (0: none; the window of
    /// 2·H + 1 samples at most a quarter of the profile's).
    #[arg(long, value_name = "H", default_value_t = 0)]
    smooth_half_span: usize,
    /// Savitzky–Golay polynomial degree (below 2·H).
    #[arg(long, value_name = "D", default_value_t = 2)]
    smooth_degree: usize,
    /// Savitzky–Golay passes (1 to 100).
    #[arg(long, value_name = "P", default_value_t = 1)]
    smooth_passes: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: ProfileFormat,
    /// Write to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Direction {
    /// Clockwise.
    Cw,
    /// Counter-clockwise.
    Ccw,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ValveKind {
    /// The engine's [valves.intake].
    Intake,
    /// The engine's [valves.exhaust].
    Exhaust,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ValveModelChoice {
    /// Model 1: π·D·L, limited by π·D²/4.
    Curtain,
    /// Model 2: the seat gap, limited by the port π·D_i²/4.
    Gap,
    /// Model 3: the three-regime restriction area.
    Restriction,
}

#[derive(Debug, Args)]
struct ValveAreaArgs {
    #[command(flatten)]
    plot: PlotArg,
    #[command(flatten)]
    common: Common,
    /// Which valve set of the engine file.
    #[arg(long, value_enum)]
    valve: ValveKind,
    /// Area model.
    #[arg(long, value_enum, default_value = "restriction")]
    model: ValveModelChoice,
    /// Largest lift (m); default: 1.5 × the model's maximum effective lift.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    max_lift_m: Option<f64>,
    /// Number of lifts from 0 to the largest.
    #[arg(long, value_name = "N", default_value_t = 101)]
    points: usize,
    /// Multiply by the valves per cylinder (the cylinder's total area).
    #[arg(long)]
    per_cylinder: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Mode {
    /// Virtual engine: a torque drives the crankshaft, its speed is integrated.
    Torque,
    /// Engine sub-model: the speed is prescribed.
    Speed,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum IntegratorChoice {
    /// Semi-implicit Euler (first order, the thesis' fixed-step scheme).
    Euler,
    /// Classical Runge–Kutta (fourth order).
    Rk4,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Channel {
    /// cyl<i>_volume_m3 and cyl<i>_crr (compression-ratio equivalence).
    Volumes,
    /// crankcase_volume_m3 (needs crankcase_volume_tdc_m3).
    Crankcase,
    /// throttle_deg, throttle_area_m2 (needs a throttle input).
    Throttle,
    /// inertia_torque_nm, connection_torque_nm (and gas_torque_nm with a gas trace).
    Torque,
    /// kinetic_energy_j (crankshaft, connection, pistons and rods).
    Energy,
    /// cyl<i>_intake_area_m2, cyl<i>_exhaust_area_m2 (needs a valvetrain model).
    Valves,
}

#[derive(Debug, Args)]
struct SimulateArgs {
    #[command(flatten)]
    common: Common,
    /// Scenario file (TOML); the flags below override it.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Crankshaft structure.
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    /// Torque mode: torque on the crankshaft (N·m).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    torque_nm: Option<f64>,
    /// Torque mode: speed at t = 0 (rev/min).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    initial_rpm: Option<f64>,
    /// Speed mode: speed (rev/min).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    rpm: Option<f64>,
    /// Speed mode: acceleration of a ramp from --rpm (rad/s²).
    #[arg(long, value_name = "RAD_S2", allow_negative_numbers = true)]
    alpha: Option<f64>,
    /// Simulated time (s).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    duration_s: Option<f64>,
    /// Time step (s); default 1e-4 (Appendix A).
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    step_s: Option<f64>,
    /// Integrator of the virtual engine.
    #[arg(long, value_enum)]
    integrator: Option<IntegratorChoice>,
    /// Write every N-th step.
    #[arg(long, value_name = "N")]
    every: Option<usize>,
    /// Extra channels, comma separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    channels: Vec<Channel>,
    /// Also record the run for review in Rerun: the engine moving at the simulated angle, its
    /// curves, ω and α (FILE.rrd; about one frame per degree of crank angle).
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
    /// The cylinders' gas torque from a pressure trace (`vengine cycle`'s step table: a CSV
    /// with cycle_deg and pressure_pa), every cylinder alike at its phase; overrides [gas].
    #[arg(long, value_name = "FILE")]
    gas_trace: Option<PathBuf>,
    /// Crankcase pressure behind the pistons for the gas torque (Pa); default 1 bar.
    #[arg(long = "crankcase-pa", value_name = "P", allow_negative_numbers = true)]
    crankcase: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Properties {
    /// cp = 3.5·R, k = 1.4 (cold-air standard).
    Constant,
    /// The thesis' polynomial for air (Eq. 8.8), valid 300–1000 K.
    Thesis,
    /// NASA 7-coefficient polynomials of dry air (GRI-Mech 3.0 data), 300–3500 K.
    Nasa,
}

impl Properties {
    /// The name a plot title shows.
    fn title(self) -> &'static str {
        match self {
            Properties::Constant => "constant",
            Properties::Thesis => "thesis-polynomial",
            Properties::Nasa => "NASA-polynomial",
        }
    }
}

#[derive(Debug, Args)]
struct OttoArgs {
    #[command(flatten)]
    plot: PlotArg,
    /// Compression ratio r = V1/V2 (> 1).
    #[arg(
        long,
        value_name = "R",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    compression_ratio: f64,
    /// Temperature at the start of compression (K).
    #[arg(
        long = "t1-k",
        value_name = "T",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    t1: f64,
    /// Pressure at the start of compression (Pa).
    #[arg(
        long = "p1-pa",
        value_name = "P",
        default_value_t = 1.0e5,
        allow_negative_numbers = true
    )]
    p1: f64,
    /// Heat added per kilogram of gas (kJ/kg).
    #[arg(
        long = "heat-kj-kg",
        value_name = "Q",
        default_value_t = 1800.0,
        allow_negative_numbers = true
    )]
    heat: f64,
    /// Working-gas properties.
    #[arg(long, value_enum, default_value = "nasa")]
    properties: Properties,
    /// Efficiency against compression ratio (2 to 20 in steps of 0.5) instead of one cycle.
    #[arg(long, conflicts_with = "pv")]
    sweep: bool,
    /// The cycle's P–V diagram (v_m3_kg, p_pa: 100 points along each isentrope, the constant-volume lines between) instead of its states.
    #[arg(long)]
    pv: bool,
    /// Write JSON instead of CSV (the states and efficiency).
    #[arg(long, conflicts_with_all = ["sweep", "pv"])]
    json: bool,
    /// Write the table to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct ThrottleGeometryArgs {
    /// Throttle bore (m); with --shaft-m and --closed-deg overrides the engine's [throttle].
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    bore_m: Option<f64>,
    /// Shaft diameter (m).
    #[arg(long, value_name = "d", allow_negative_numbers = true)]
    shaft_m: Option<f64>,
    /// Closed plate angle (degrees).
    #[arg(long, value_name = "c", allow_negative_numbers = true)]
    closed_deg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ThrottleModel {
    /// Eq. 6.1–6.11.
    Accurate,
    /// Eq. 6.12–6.15.
    Approximate,
    /// The thesis' literature model 1 (Heywood 1988).
    #[value(name = "literature-1")]
    Literature1,
    /// The thesis' literature model 2 (its ref. [13]).
    #[value(name = "literature-2")]
    Literature2,
}

#[derive(Debug, Args)]
struct ThrottleArgs {
    #[command(flatten)]
    plot: PlotArg,
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    geometry: ThrottleGeometryArgs,
    /// Which area model.
    #[arg(long, value_enum, default_value = "accurate")]
    model: ThrottleModel,
    /// Throttle-angle step (degrees), from closed to wide open.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    step_deg: f64,
}

#[derive(Debug, Args)]
struct TpsArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    geometry: ThrottleGeometryArgs,
    /// Sensor voltage with the throttle closed (V).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    closed_v: f64,
    /// Sensor voltage wide open (V).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    wot_v: f64,
    /// Round the position to the nearest percent (filters sensor noise, Eq. 10.1).
    #[arg(long)]
    round: bool,
    /// Voltages to convert (repeatable); default: 21 steps from closed to wide open.
    #[arg(long = "voltage", value_name = "V", allow_negative_numbers = true)]
    voltages: Vec<f64>,
}

#[derive(Debug, Subcommand)]
enum InertiaCommand {
    /// Effective inertia at the crankshaft of a drive described in a TOML file.
    Effective(EffectiveArgs),
    /// Engine inertia from a baseline run-up and one with a known added inertia.
    Estimate(EstimateArgs),
}

#[derive(Debug, Args)]
struct EffectiveArgs {
    /// Components file: crankshaft_inertia_kg_m2, optional [chain], [[component]] entries.
    #[arg(long, value_name = "FILE")]
    components: PathBuf,
    /// Write the table to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct EstimateArgs {
    /// The engine's own run-up: CSV with time_s, speed_rpm.
    #[arg(long, value_name = "FILE")]
    baseline: PathBuf,
    /// The run-up with the added inertia: CSV with time_s, speed_rpm.
    #[arg(long, value_name = "FILE")]
    added: PathBuf,
    /// The added inertia (kg·m²).
    #[arg(
        long = "added-inertia-kg-m2",
        value_name = "X",
        allow_negative_numbers = true
    )]
    added_inertia: f64,
    /// Speed bin width (rev/min).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 250.0,
        allow_negative_numbers = true
    )]
    bin_rpm: f64,
    /// Samples each side of the smoothing derivative's window.
    #[arg(long, value_name = "N", default_value_t = 15)]
    half_window: usize,
    /// Write JSON instead of CSV.
    #[arg(long)]
    json: bool,
    /// Write the table to FILE instead of stdout.
    #[arg(long, short = 'o', value_name = "FILE")]
    output: Option<PathBuf>,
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
    /// Also record the run for review in Rerun: the rapier bodies, the analytic mechanism as
    /// a ghost, and each quantity's error over time (FILE.rrd).
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
struct SinkArgs {
    /// Write the recording to FILE (.rrd; open it with `rerun FILE`).
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
    /// Start a Rerun viewer (the `rerun` executable on the PATH) and stream to it.
    #[arg(long)]
    spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "ADDR")]
    connect: Option<String>,
}

#[derive(Debug, Args)]
struct AnimateArgs {
    /// Engine file (TOML); the built-in Appendix A engine when omitted.
    #[arg(long, value_name = "FILE")]
    engine: Option<PathBuf>,
    /// Engine speed (rev/min), > 0.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 3000.0,
        allow_negative_numbers = true
    )]
    rpm: f64,
    /// Crankshaft revolutions recorded.
    #[arg(
        long,
        value_name = "R",
        default_value_t = 2.0,
        allow_negative_numbers = true
    )]
    revolutions: f64,
    /// Engine-angle step between frames (whole degrees, 1 to 90).
    #[arg(long, value_name = "D", default_value_t = 1)]
    step_deg: u32,
    /// Cylinder pitch along the crankshaft (m); default 1.2 bores.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pitch_m: Option<f64>,
    #[command(flatten)]
    sink: SinkArgs,
}

/// The cycle model's error control, as `motored`, `cycle` and `map` take it.
#[derive(Debug, Args)]
struct ToleranceArg {
    /// The Runge–Kutta error control: each sub-step's local error at most this fraction of
    /// the charge's mass, temperature and energy ("inf": fixed steps, no control).
    #[arg(
        long,
        value_name = "TOL",
        default_value_t = vengine::analytic::DEFAULT_TOLERANCE,
        allow_negative_numbers = true
    )]
    tolerance: f64,
}

#[derive(Debug, Args)]
struct PlotArg {
    /// Also draw the table's curves, with labelled axes, into FILE (.svg or .png).
    #[arg(long, value_name = "FILE.svg|png")]
    plot: Option<PathBuf>,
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
    plot: PlotArg,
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
    plot: PlotArg,
    #[command(flatten)]
    common: Common,
    /// Engine speed (rev/min), ≥ 0.
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        required_unless_present = "map"
    )]
    rpm: Option<f64>,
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
    /// Instead of the table: its harmonic orders (`series, order, amplitude_nm, phase_deg`),
    /// per cylinder and total, from an FFT over one cycle.
    #[arg(long, conflicts_with = "map")]
    orders: bool,
    /// Highest order listed with --orders.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 12.0,
        allow_negative_numbers = true
    )]
    max_order: f64,
    /// Instead of the table: a torque map over --rpm-list × --alpha-list (long format:
    /// `theta_deg, rpm, alpha_rad_s2, total_nm`).
    #[arg(long)]
    map: bool,
    /// Speeds of the map (rev/min), comma separated.
    #[arg(
        long,
        value_name = "N,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    rpm_list: Vec<f64>,
    /// Accelerations of the map (rad/s²), comma separated; default 0.
    #[arg(
        long,
        value_name = "A,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    alpha_list: Vec<f64>,
    /// With --map: the wide format, `theta_deg` and one `total_nm_<rpm>rpm[_<alpha>rad_s2]`
    /// column per point.
    #[arg(long, requires = "map")]
    wide: bool,
}

/// The cycle model's steps per cycle and error control, as `cycle` and `map` take them.
fn check_integration(steps_per_cycle: usize, tolerance: f64) -> anyhow::Result<()> {
    if !(72..=1_440_000).contains(&steps_per_cycle) || !steps_per_cycle.is_multiple_of(4) {
        bail!("--steps-per-cycle {steps_per_cycle}: must be a multiple of 4 from 72 to 1440000");
    }
    if tolerance.is_nan() || tolerance <= 0.0 {
        bail!("--tolerance {tolerance}: must be positive (inf: fixed steps)");
    }
    Ok(())
}

/// A cycle run's error, its grid or tolerance named by the flag that set it (the library
/// names its settings' fields: `steps_per_cycle = 720: too few …`).
fn cycle_error(e: vengine::analytic::AnalyticError) -> anyhow::Error {
    match e {
        vengine::analytic::AnalyticError::OutOfRange {
            parameter: parameter @ ("steps_per_cycle" | "tolerance"),
            value,
            reason,
        } => {
            if parameter == "tolerance" {
                anyhow!("--tolerance {value:?}: {reason}")
            } else {
                anyhow!("--steps-per-cycle {value}: {reason}")
            }
        }
        other => anyhow!(other),
    }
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
        Command::Throttle(args) => throttle(args),
        Command::Tps(args) => tps(args),
        Command::Inertia(InertiaCommand::Effective(args)) => inertia_effective(args),
        Command::Inertia(InertiaCommand::Estimate(args)) => inertia_estimate(args),
        Command::Otto(args) => otto(args),
        Command::Motored(args) => motored(args, None, false, false),
        Command::Map(args) => map(*args),
        Command::Transient(args) => transient(args),
        Command::Cycle(args) => motored(
            args.breathing,
            Some(&args.burn),
            args.mbt,
            args.knock_borderline,
        ),
        Command::Simulate(args) => simulate(args),
        Command::ValveArea(args) => valve_area(args),
        Command::Cam(CamCommand::Build(args)) => cam_build(args),
        Command::Cam(CamCommand::Solve(args)) => cam_solve(args),
        Command::Cam(CamCommand::Time(args)) => cam_time(args),
        Command::Valvetrain(args) => valvetrain(args),
        Command::ValveSignal(args) => valve_signal(args),
        Command::Balance(args) => balance(args),
        Command::Animate(args) => animate(args),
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

/// [`with_output`], and with `--plot` the same table drawn as `spec()` says.
fn with_output_plotted(
    common: &Common,
    plot: &PlotArg,
    spec: impl FnOnce() -> PlotSpec,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> anyhow::Result<ExitCode> {
    let Some(path) = &plot.plot else {
        return with_output(common, write);
    };
    vengine::plot::check_path(path)?;
    let mut table = Vec::new();
    write(&mut table).context("cannot build the table")?;
    // the plot first: a plot that cannot be drawn leaves no table written either
    vengine::plot::plot_csv(&String::from_utf8_lossy(&table), &spec(), path)?;
    with_output(common, |out| out.write_all(&table))
}

/// Opens the recording `name` of a scene into `sink`, laid out as the default blueprint (the
/// valve-lift view where the scene has valves) with the `extra` views.
fn open_recording(
    name: &str,
    sink: &Sink,
    scene: &vengine::record::Scene,
    extra: &[(&str, &str)],
) -> anyhow::Result<vengine::record::rerun::RecordingStream> {
    Ok(vengine::record::open(
        "vengine",
        name,
        sink,
        vengine::record::blueprint(scene.valves().0.is_some(), extra),
    )?)
}

/// A recording's file sink, checked before any work: the name must end in `.rrd` and the file
/// must be creatable.
fn rrd_sink(path: &Path) -> anyhow::Result<Sink> {
    if path.extension().and_then(|e| e.to_str()) != Some("rrd") {
        bail!("--rrd {}: the file name must end in .rrd", path.display());
    }
    File::create(path)
        .with_context(|| format!("--rrd {}: cannot create the file", path.display()))?;
    Ok(Sink::File(path.to_path_buf()))
}

fn animate(args: AnimateArgs) -> anyhow::Result<ExitCode> {
    if !(args.rpm.is_finite() && args.rpm > 0.0) {
        bail!("--rpm {}: must be a finite speed > 0 rev/min", args.rpm);
    }
    if !(args.revolutions.is_finite() && args.revolutions > 0.0 && args.revolutions <= 1000.0) {
        bail!("--revolutions {}: must be in (0, 1000]", args.revolutions);
    }
    if !(1..=90).contains(&args.step_deg) {
        bail!(
            "--step-deg {}: must be a whole number of degrees from 1 to 90",
            args.step_deg
        );
    }
    if let Some(p) = args.pitch_m {
        if !(p.is_finite() && p > 0.0 && p <= 10.0) {
            bail!("--pitch-m {p}: must be in (0, 10] m");
        }
    }
    let file = load_engine(&Common {
        engine: args.engine.clone(),
        output: None,
    })?;
    let scene = vengine::review::scene(&file, args.pitch_m, "animate").map_err(|e| anyhow!(e))?;
    let sink = match (&args.sink.rrd, args.sink.spawn, &args.sink.connect) {
        (Some(path), _, _) => rrd_sink(path)?,
        (None, true, _) => Sink::Spawn,
        (None, false, Some(address)) => Sink::Connect(address.clone()),
        (None, false, None) => bail!("animate needs one of --rrd FILE, --spawn or --connect ADDR"),
    };
    let rec = open_recording(
        &format!("{} animate at {} rev/min", file.name, args.rpm),
        &sink,
        &scene,
        &[],
    )?;
    let summary = vengine::record::animate(
        &rec,
        &scene,
        &vengine::record::AnimationOptions {
            rpm: args.rpm,
            revolutions: args.revolutions,
            step_deg: args.step_deg,
        },
    )?;
    eprintln!(
        "vengine animate: {}: {} frames over {:.4} s ({} revolutions at {} rev/min){}",
        file.name,
        summary.frames,
        summary.duration_s,
        args.revolutions,
        args.rpm,
        match &sink {
            Sink::File(path) => format!(
                ", written to {} (open it with `rerun {}`)",
                path.display(),
                path.display()
            ),
            Sink::Spawn => ", streamed to the spawned viewer".into(),
            Sink::Connect(a) => format!(", streamed to {a}"),
        }
    );
    Ok(ExitCode::SUCCESS)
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
    let omega = match args.rpm {
        Some(n) => check_rpm(n)?,
        None => 0.0,
    };
    let alpha = check_alpha(args.alpha)?;
    let file = load_engine(&args.common)?;
    let train = file.cranktrain("torque")?;
    let cycle_deg = train.engine().strokes().cycle_angle().to_degrees();
    let rows = tables::row_count(cycle_deg.round(), args.step_deg).map_err(|r| anyhow!(r))?;
    if args.orders {
        let revolutions = train.engine().strokes().count() / 2;
        // the table's samples resolve orders up to half their number a revolution
        let resolved = (rows / 2) as f64 / revolutions as f64;
        if !(args.max_order.is_finite() && args.max_order >= 0.0 && args.max_order <= resolved) {
            bail!(
                "--max-order {}: must be an order from 0 to {resolved}, the highest a table of {}° steps resolves (a finer --step-deg resolves more)",
                args.max_order,
                args.step_deg
            );
        }
        let table = train.torque_table(args.step_deg.to_radians(), omega, alpha)?;
        let n = train.engine().cylinder_count();
        if args.plot.plot.is_some() {
            bail!("--plot draws the crank-angle tables; --orders writes a list of orders");
        }
        return with_output(&args.common, |out| {
            writeln!(out, "series,order,amplitude_nm,phase_deg")?;
            for c in 0..=n {
                let samples: Vec<f64> = table.iter().map(|row| row[c]).collect();
                let name = if c == n {
                    "total".to_string()
                } else {
                    format!("cyl{}", c + 1)
                };
                for o in vengine::analytic::harmonic_orders(&samples, revolutions, args.max_order) {
                    write!(out, "{name},")?;
                    tables::write_row(out, &[o.order, o.amplitude, o.phase.to_degrees()])?;
                }
            }
            Ok(())
        });
    }
    if args.map {
        if args.rpm_list.is_empty() {
            bail!("--map needs --rpm-list");
        }
        let speeds: Vec<f64> = args
            .rpm_list
            .iter()
            .map(|&n| check_rpm(n))
            .collect::<anyhow::Result<_>>()?;
        let alphas: Vec<f64> = if args.alpha_list.is_empty() {
            vec![0.0]
        } else {
            args.alpha_list
                .iter()
                .map(|&a| check_alpha(a))
                .collect::<anyhow::Result<_>>()?
        };
        if speeds.len() * alphas.len() * rows > tables::MAX_ROWS {
            bail!(
                "--rpm-list × --alpha-list × the cycle: more than {} rows",
                tables::MAX_ROWS
            );
        }
        if args.plot.plot.is_some() && !args.wide {
            bail!("--plot with --map needs --wide (one curve per speed and acceleration)");
        }
        let spec = || PlotSpec {
            title: format!("{}: total inertia torque", file.name),
            x_column: "theta_deg".into(),
            x_label: "engine angle θ (°)".into(),
            panels: vec![Panel::new("inertia torque (N·m)", &["total_nm_*"])],
        };
        return with_output_plotted(&args.common, &args.plot, spec, |out| {
            let total = |theta: f64, w: f64, a: f64| train.inertia_torque(theta, w, a);
            if args.wide {
                let mut header = vec!["theta_deg".to_string()];
                for n in &args.rpm_list {
                    for a in &alphas {
                        header.push(if alphas.len() == 1 {
                            format!("total_nm_{n}rpm")
                        } else {
                            format!("total_nm_{n}rpm_{a}rad_s2")
                        });
                    }
                }
                writeln!(out, "{}", header.join(","))?;
                let mut row = Vec::with_capacity(header.len());
                for k in 0..rows {
                    let deg = k as f64 * args.step_deg;
                    row.clear();
                    row.push(deg);
                    for &w in &speeds {
                        for &a in &alphas {
                            row.push(total(deg.to_radians(), w, a));
                        }
                    }
                    tables::write_row(out, &row)?;
                }
            } else {
                writeln!(out, "theta_deg,rpm,alpha_rad_s2,total_nm")?;
                for (n, &w) in args.rpm_list.iter().zip(&speeds) {
                    for &a in &alphas {
                        for k in 0..rows {
                            let deg = k as f64 * args.step_deg;
                            tables::write_row(out, &[deg, *n, a, total(deg.to_radians(), w, a)])?;
                        }
                    }
                }
            }
            Ok(())
        });
    }
    let spec = || PlotSpec {
        title: format!(
            "{}: inertia torque at {} rev/min, {} rad/s²",
            file.name,
            args.rpm.unwrap_or(0.0),
            alpha
        ),
        x_column: "theta_deg".into(),
        x_label: "engine angle θ (°)".into(),
        panels: vec![Panel::new("inertia torque (N·m)", &["cyl*_nm", "total_nm"])],
    };
    with_output_plotted(&args.common, &args.plot, spec, |out| {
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
    let spec = || PlotSpec {
        title: format!(
            "{}: cylinder {} at {} rev/min",
            file.name, args.cylinder, args.rpm
        ),
        x_column: "theta_deg".into(),
        x_label: "engine angle θ (°)".into(),
        panels: vec![
            Panel::new("piston from TDC x_cyl (mm)", &["x_m"]).scaled(1e3),
            Panel::new("piston velocity (m/s)", &["v_m_s"]),
            Panel::new("piston acceleration (m/s²)", &["a_m_s2"]),
            Panel::new("cylinder volume (cm³)", &["volume_m3"]).scaled(1e6),
            Panel::new("rod angle τ (°)", &["rod_angle_rad"]).scaled(180.0 / std::f64::consts::PI),
        ],
    };
    with_output_plotted(&args.common, &args.plot, spec, |out| {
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

/// Frames a revolution in a `verify --rrd` recording (one a degree).
const VERIFY_FRAMES_PER_REV: usize = 360;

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
            let text = vengine::logs::read_text(path, vengine::logs::INPUT_LIMIT_BYTES)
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
    let sink = args.rrd.as_deref().map(rrd_sink).transpose()?;
    let mut recorder = vengine::review::VerifyRecorder::new(train.clone(), VERIFY_FRAMES_PER_REV);
    // a setting refused is named by its flag
    let flagged = |e: vengine::verify::VerifyError| match e {
        vengine::verify::VerifyError::Setting {
            setting,
            value,
            reason,
        } => {
            let flag = match setting {
                "steps_per_revolution" => "--steps-per-rev",
                "free_torque" => "--free-torque",
                "revolutions" => "--revolutions",
                "alpha" => "--alpha",
                _ => "--rpm",
            };
            anyhow!("{flag} {value}: {reason}")
        }
        other => anyhow!(other),
    };
    let report = if sink.is_some() {
        vengine::verify::verify_observed(&train, &mut model, &settings, &mut |o| {
            recorder.observe(o)
        })
        .map_err(flagged)?
    } else {
        vengine::verify::verify(&train, &mut model, &settings).map_err(flagged)?
    };
    if let Some(sink) = &sink {
        let scene = vengine::review::scene(&file, None, "verify --rrd").map_err(|e| anyhow!(e))?;
        let rec = open_recording(
            &format!("{} verify at {} rev/min", file.name, args.rpm),
            sink,
            &scene,
            &vengine::review::VERIFY_ERROR_VIEWS,
        )?;
        recorder.log(&rec, &scene, &report)?;
        eprintln!(
            "vengine verify: recorded {} frames of both runs",
            recorder.frame_count()
        );
    }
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
    if !passed {
        if let Some(hint) = verify_speed_hint(&settings, &train) {
            eprintln!("vengine verify: {hint}");
        }
    }
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(VERIFY_FAILED)
    })
}

/// Why a verification may have failed, where its settings say: a run whose speed ends more than
/// twice or less than half the start's (or reverses), so that the time step set from `--rpm`
/// covers several times the crank angle per step it was set for. The driven run's end speed is
/// ω₀ + α·T; the free run's, under `--free-torque` alone, ω₀ + T·torque/J with J the
/// crankshaft's reduced inertia at θ = 0 (an estimate: J varies about it).
fn verify_speed_hint(
    settings: &vengine::verify::Settings,
    train: &vengine::analytic::Cranktrain,
) -> Option<String> {
    let omega0 = settings.rpm * std::f64::consts::PI / 30.0;
    let duration = settings.revolutions * 2.0 * std::f64::consts::PI / omega0;
    let inertia = train.reduced_inertia(0.0).inertia;
    let per_rev = settings
        .steps_per_revolution
        .map_or("a larger --steps-per-rev".to_string(), |n| {
            format!("more than --steps-per-rev {n}")
        });
    let far = |end: f64| !(0.5 * omega0..=2.0 * omega0).contains(&end);
    let rpm = |w: f64| w * 30.0 / std::f64::consts::PI;
    let driven = omega0 + settings.alpha * duration;
    let free = omega0 + duration * settings.free_torque / inertia;
    if far(driven) {
        Some(format!(
            "the driven run's speed goes from {} to {:.0} rev/min (--alpha {} over {:.3e} s), \
             and its time step was set from --rpm: give a smaller --alpha or {per_rev}",
            settings.rpm,
            rpm(driven),
            settings.alpha,
            duration
        ))
    } else if far(free) {
        Some(format!(
            "the free run's speed goes from {} to about {:.0} rev/min (--free-torque {} N·m on \
             {:.3e} kg·m² over {:.3e} s), and its time step was set from --rpm: give a smaller \
             --free-torque or {per_rev}",
            settings.rpm,
            rpm(free),
            settings.free_torque,
            inertia,
            duration
        ))
    } else {
        None
    }
}

/// The throttle from the flags, or else from the engine file's [throttle].
fn throttle_from(
    common: &Common,
    g: &ThrottleGeometryArgs,
) -> anyhow::Result<vengine::analytic::Throttle> {
    use vengine::analytic::{Throttle, ThrottleGeometry};
    let geometry = match (g.bore_m, g.shaft_m, g.closed_deg) {
        (Some(bore), Some(shaft), Some(closed)) => ThrottleGeometry {
            bore,
            shaft_diameter: shaft,
            closed_angle: closed.to_radians(),
        },
        (None, None, None) => {
            let file = load_engine(common)?;
            let t = file.throttle.ok_or_else(|| {
                anyhow!(
                    "{}: the throttle needs the [throttle] section, which the file does not have (or give --bore-m, --shaft-m and --closed-deg)",
                    file.source
                )
            })?;
            ThrottleGeometry {
                bore: t.bore,
                shaft_diameter: t.shaft_diameter,
                closed_angle: t.closed_angle,
            }
        }
        _ => bail!("give all three of --bore-m, --shaft-m and --closed-deg, or none"),
    };
    // a flag's name and its value as given (the closed angle in degrees); a refusal of the
    // engine file's [throttle] is the library's own
    let flag = |p: &str| match p {
        "bore" => ("--bore-m", g.bore_m),
        "shaft_diameter" => ("--shaft-m", g.shaft_m),
        _ => ("--closed-deg", g.closed_deg),
    };
    Throttle::new(geometry).map_err(|e| match e {
        vengine::analytic::AnalyticError::OutOfRange {
            parameter, reason, ..
        } if g.bore_m.is_some() => {
            let (flag, value) = flag(parameter);
            anyhow!("{flag} {}: {reason}", value.unwrap_or(f64::NAN))
        }
        vengine::analytic::AnalyticError::NotFinite { parameter, .. } if g.bore_m.is_some() => {
            let (flag, value) = flag(parameter);
            anyhow!(
                "{flag} {}: must be a finite number",
                value.unwrap_or(f64::NAN)
            )
        }
        other => anyhow!("{other}"),
    })
}

fn throttle(args: ThrottleArgs) -> anyhow::Result<ExitCode> {
    let t = throttle_from(&args.common, &args.geometry)?;
    let wot = t.wide_open_angle().to_degrees();
    if args.step_deg.is_finite() && args.step_deg > wot {
        bail!(
            "--step-deg {}: must not exceed the plate's travel from closed to wide open ({wot:.3}°)",
            args.step_deg
        );
    }
    let rows = tables::row_count(wot, args.step_deg).map_err(|r| anyhow!(r))?;
    let spec = || PlotSpec {
        title: format!("Throttle flow area ({:?} model)", args.model),
        x_column: "alpha_deg".into(),
        x_label: "throttle angle α (°)".into(),
        panels: vec![
            Panel::new("flow area (mm²)", &["area_m2"]).scaled(1e6),
            Panel::new("dA/dα (mm²/rad)", &["darea_dalpha_m2_rad"]).scaled(1e6),
        ],
    };
    with_output_plotted(&args.common, &args.plot, spec, |out| {
        writeln!(out, "alpha_deg,area_m2,darea_dalpha_m2_rad")?;
        let mut angles: Vec<f64> = (0..rows).map(|i| i as f64 * args.step_deg).collect();
        angles.push(wot);
        for deg in angles {
            let a = deg.to_radians();
            let (area, rate) = match args.model {
                ThrottleModel::Accurate => {
                    let (area, rate) = t.area_and_rate_coefficient(a);
                    (Some(area), Some(rate))
                }
                ThrottleModel::Approximate => (
                    Some(t.approximate_area(a)),
                    Some(t.approximate_rate_coefficient(a)),
                ),
                ThrottleModel::Literature1 => (t.literature_area_1(a), None),
                ThrottleModel::Literature2 => (t.literature_area_2(a), None),
            };
            tables::write_optional_row(out, &[Some(deg), area, rate])?;
        }
        Ok(())
    })
}

fn tps(args: TpsArgs) -> anyhow::Result<ExitCode> {
    let t = throttle_from(&args.common, &args.geometry)?;
    let cal = vengine::analytic::TpsCalibration::new(args.closed_v, args.wot_v, args.round)
        .map_err(|_| anyhow!("--closed-v and --wot-v must be finite and differ"))?;
    let voltages: Vec<f64> = if args.voltages.is_empty() {
        (0..=20)
            .map(|i| args.closed_v + (args.wot_v - args.closed_v) * i as f64 / 20.0)
            .collect()
    } else {
        if let Some(v) = args.voltages.iter().find(|v| !v.is_finite()) {
            bail!("--voltage {v}: must be a finite voltage");
        }
        // beyond the calibration's ends the position is past the stops: a fault, not a throttle
        if let Some(v) = args
            .voltages
            .iter()
            .find(|&&v| !(0.0..=100.0).contains(&cal.percent(v)))
        {
            bail!(
                "--voltage {v}: a throttle position of {:.1}%, outside 0–100% (closed at {} V, wide open at {} V): a sensor fault or another calibration, not a throttle position",
                cal.percent(*v),
                args.closed_v,
                args.wot_v
            );
        }
        args.voltages.clone()
    };
    let closed = t.geometry().closed_angle;
    with_output(&args.common, |out| {
        writeln!(out, "voltage_v,tps_percent,alpha_deg,area_m2")?;
        for v in voltages {
            let p = cal.percent(v);
            let a = vengine::analytic::throttle_angle_from_tps(p, closed);
            tables::write_row(out, &[v, p, a.to_degrees(), t.area(a)])?;
        }
        Ok(())
    })
}

fn output_of(output: &Option<PathBuf>) -> Common {
    Common {
        engine: None,
        output: output.clone(),
    }
}

fn inertia_effective(args: EffectiveArgs) -> anyhow::Result<ExitCode> {
    let c = vengine::logs::read_components(&args.components).map_err(|e| anyhow!(e))?;
    let (mass, radius) = c.chain.unwrap_or((0.0, 0.0));
    let total =
        vengine::analytic::effective_inertia(c.crankshaft_inertia, &c.components, mass, radius)
            .map_err(|e| anyhow!("{}: {e}", args.components.display()))?;
    with_output(&output_of(&args.output), |out| {
        writeln!(out, "component,inertia_kg_m2,speed_ratio,effective_kg_m2")?;
        let row = |out: &mut dyn Write, name: &str, cells: [Option<f64>; 3]| {
            write!(out, "{},", name.replace(',', ";"))?;
            tables::write_optional_row(out, &cells)
        };
        let j = c.crankshaft_inertia;
        row(out, "crankshaft", [Some(j), Some(1.0), Some(j)])?;
        for p in &c.components {
            let eff = p.speed_ratio * p.speed_ratio * p.inertia;
            row(
                out,
                &p.name,
                [Some(p.inertia), Some(p.speed_ratio), Some(eff)],
            )?;
        }
        if c.chain.is_some() {
            row(out, "chain", [None, None, Some(mass * radius * radius)])?;
        }
        row(out, "total", [None, None, Some(total)])
    })
}

fn inertia_estimate(args: EstimateArgs) -> anyhow::Result<ExitCode> {
    use std::f64::consts::PI;
    let base = vengine::logs::read_run_up(&args.baseline).map_err(|e| anyhow!(e))?;
    let added = vengine::logs::read_run_up(&args.added).map_err(|e| anyhow!(e))?;
    if !(args.added_inertia.is_finite() && args.added_inertia > 0.0) {
        bail!(
            "--added-inertia-kg-m2 {}: must be a positive inertia",
            args.added_inertia
        );
    }
    if !(args.bin_rpm.is_finite() && args.bin_rpm > 0.0) {
        bail!("--bin-rpm {}: must be a positive speed", args.bin_rpm);
    }
    let e = vengine::analytic::estimate_inertia(
        &base,
        &added,
        args.added_inertia,
        args.bin_rpm * PI / 30.0,
        args.half_window,
    )
    .map_err(|e| match e {
        vengine::analytic::AnalyticError::OutOfRange {
            parameter: "half_window",
            ..
        } => {
            anyhow!("--half-window {}: must be at least 2", args.half_window)
        }
        vengine::analytic::AnalyticError::OutOfRange {
            parameter: "bin_width",
            reason,
            ..
        } => anyhow!("--bin-rpm {:?}: {reason}", args.bin_rpm),
        vengine::analytic::AnalyticError::OutOfRange { reason, .. } => anyhow!("{reason}"),
        other => anyhow!("{other}"),
    })?;
    with_output(&output_of(&args.output), |out| {
        if args.json {
            let bins: Vec<serde_json::Value> = e
                .bins
                .iter()
                .map(|b| {
                    serde_json::json!({
                        "speed_rpm": b.speed * 30.0 / PI,
                        "baseline_alpha_rad_s2": b.baseline_acceleration,
                        "added_alpha_rad_s2": b.added_acceleration,
                        "inertia_kg_m2": b.inertia,
                    })
                })
                .collect();
            let v = serde_json::json!({
                "mean_inertia_kg_m2": e.mean,
                "spread_kg_m2": e.spread,
                "bins": bins,
            });
            writeln!(out, "{v}")
        } else {
            writeln!(
                out,
                "speed_rpm,baseline_alpha_rad_s2,added_alpha_rad_s2,inertia_kg_m2"
            )?;
            for b in &e.bins {
                tables::write_row(
                    out,
                    &[
                        b.speed * 30.0 / PI,
                        b.baseline_acceleration,
                        b.added_acceleration,
                        b.inertia,
                    ],
                )?;
            }
            Ok(())
        }
    })?;
    eprintln!(
        "mean_inertia_kg_m2 = {:.5} (spread {:.5} over {} bins of {} rpm)",
        e.mean,
        e.spread,
        e.bins.len(),
        args.bin_rpm
    );
    Ok(ExitCode::SUCCESS)
}

/// The map's header (the resume check compares it).
const MAP_HEADER: &str = "rpm,throttle_deg,torque_nm,map_pa,volumetric_efficiency,air_mass_kg_per_cycle,imep_pa,mbt_spark_deg,peak_pressure_pa,peak_pressure_deg,residual_fraction,fmep_pa,bmep_pa,convergence,spark_deg,intake_shift_deg,exhaust_shift_deg,ignition_delay_deg,burn_deg,exhaust_temperature_k,fuel_kg_per_cycle,sfc_g_kwh,knock_integral,knock_onset_deg";

/// The key of one operating point of a map: speed (rev/min), throttle (°), the spark (° before TDC;
/// `None`: MBT searched, or the fixed --spark-deg), the intake and exhaust cam shifts (°).
#[derive(Debug, Clone, Copy, PartialEq)]
struct MapKey {
    rpm: f64,
    throttle: f64,
    spark: Option<f64>,
    intake_shift: f64,
    exhaust_shift: f64,
}

impl MapKey {
    /// The point a map row holds (its columns as MAP_HEADER orders them), of a map whose
    /// points are all at its fixed spark (`--fixed-spark`) or not.
    fn of_row(row: &[f64], fixed_spark: bool) -> Option<Self> {
        if row.len() != MAP_HEADER.split(',').count() {
            return None;
        }
        Some(Self {
            rpm: row[0],
            throttle: row[1],
            // a searched MBT is recorded in mbt_spark_deg, a given spark only in spark_deg (a
            // searched point that misfired has neither); a fixed spark is no point's own
            spark: if !fixed_spark && row[7].is_nan() && !row[14].is_nan() {
                Some(row[14])
            } else {
                None
            },
            intake_shift: row[15],
            exhaust_shift: row[16],
        })
    }

    fn same(&self, other: &Self) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        close(self.rpm, other.rpm)
            && close(self.throttle, other.throttle)
            && match (self.spark, other.spark) {
                (None, None) => true,
                (Some(a), Some(b)) => close(a, b),
                _ => false,
            }
            && close(self.intake_shift, other.intake_shift)
            && close(self.exhaust_shift, other.exhaust_shift)
    }
}

fn map(args: MapArgs) -> anyhow::Result<ExitCode> {
    use rayon::prelude::*;
    use std::sync::Mutex;
    use vengine::analytic::{GasModel, MotoredSettings, Reservoir, WallHeat};
    if args.rpm_list.is_empty() || args.throttle_list.is_empty() {
        bail!("--rpm-list and --throttle-list need at least one value each");
    }
    for &n in &args.rpm_list {
        if !(n.is_finite() && n > 0.0 && n <= 30_000.0) {
            bail!("--rpm-list {n}: every speed must be in (0, 30000] rev/min");
        }
    }
    let file = load_engine(&args.common)?;
    let throttle = file.throttle_model("map")?;
    let wide_open = throttle.wide_open_angle().to_degrees();
    for &a in &args.throttle_list {
        if !(a.is_finite() && a > 0.0 && a <= wide_open + 1e-9) {
            bail!("--throttle-list {a}: every angle must be in (0, {wide_open:.2}] degrees (wide open)");
        }
    }
    for (flag, v, ok) in [
        (
            "--throttle-cd",
            args.throttle_cd,
            args.throttle_cd > 0.0 && args.throttle_cd <= 1.0,
        ),
        (
            "--valve-cd",
            args.valve_cd,
            args.valve_cd > 0.0 && args.valve_cd <= 1.0,
        ),
        (
            "--ambient-pa",
            args.ambient,
            args.ambient > 0.0 && args.ambient <= 1e7,
        ),
        (
            "--exhaust-pa",
            args.exhaust,
            args.exhaust > 0.0 && args.exhaust <= 1e7,
        ),
        (
            "--ambient-k",
            args.ambient_temperature,
            args.ambient_temperature > 0.0 && args.ambient_temperature <= 3000.0,
        ),
        (
            "--exhaust-k",
            args.exhaust_temperature,
            args.exhaust_temperature > 0.0 && args.exhaust_temperature <= 3000.0,
        ),
        (
            "--wall-k",
            args.wall_temperature,
            args.wall_temperature > 0.0 && args.wall_temperature <= 3000.0,
        ),
    ] {
        if !(v.is_finite() && ok) {
            bail!("{flag} {v}: out of range");
        }
    }
    if !(2..=1000).contains(&args.cycles) {
        bail!("--cycles {}: must be from 2 to 1000", args.cycles);
    }
    check_integration(args.steps_per_cycle, args.tolerance.tolerance)?;
    let friction = match &args.chen_flynn {
        None => None,
        Some(c) if c.len() == 4 && c.iter().all(|v| v.is_finite() && *v >= 0.0) => {
            Some([c[0], c[1], c[2], c[3]])
        }
        Some(c) => {
            bail!("--chen-flynn {c:?}: needs four finite coefficients A,B,C,D, none negative")
        }
    };
    if let Some(path) = &args.fit {
        // checked before the work: the fit is written after it
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            bail!("--fit {}: must name a .toml file", path.display());
        }
    }
    if let Some(path) = &args.dcm {
        if path.extension().and_then(|e| e.to_str()) != Some("dcm") {
            bail!("--dcm {}: must name a .dcm file", path.display());
        }
    }
    for (flag, given) in [
        ("--dcm-map-axis-pa", args.dcm_map_axis.is_some()),
        ("--dcm-load-axis-pct", args.dcm_load_axis.is_some()),
        ("--dcm-torque-axis-nm", args.dcm_torque_axis.is_some()),
    ] {
        if given && args.dcm.is_none() && args.tables_dir.is_none() {
            bail!("{flag}: adds tables to --dcm FILE or --tables-dir DIR; give one of them");
        }
    }
    if let Some(dir) = &args.tables_dir {
        if !dir.is_dir() {
            bail!(
                "--tables-dir {}: no such directory to write the tables in",
                dir.display()
            );
        }
    }
    if let Some(axis) = &args.dcm_map_axis {
        if axis.len() < 2
            || axis
                .iter()
                .any(|p| !(p.is_finite() && *p > 0.0 && *p <= 1e7))
            || axis.windows(2).any(|w| w[0] >= w[1])
        {
            bail!("--dcm-map-axis-pa {axis:?}: needs two or more pressures in (0, 1e7] Pa, rising");
        }
        if args.throttle_list.len() < 2 {
            bail!(
                "--dcm-map-axis-pa: the tables over MAP need at least two throttle angles (two pressures at each speed)"
            );
        }
    }
    if let Some(axis) = &args.dcm_torque_axis {
        if axis.len() < 2
            || axis
                .iter()
                .any(|t| !(t.is_finite() && t.abs() <= TORQUE_AXIS_MAX_NM))
            || axis.windows(2).any(|w| w[0] >= w[1])
        {
            bail!(
                "--dcm-torque-axis-nm {axis:?}: needs two or more torques within ±{TORQUE_AXIS_MAX_NM:e} N·m, rising"
            );
        }
        if args.throttle_list.len() < 2 {
            bail!(
                "--dcm-torque-axis-nm: the tables over torque need at least two throttle angles (two torques at each speed)"
            );
        }
    }
    if let Some(axis) = &args.dcm_load_axis {
        if axis.len() < 2
            || axis
                .iter()
                .any(|l| !(l.is_finite() && *l > 0.0 && *l <= RELATIVE_LOAD_MAX_PCT))
            || axis.windows(2).any(|w| w[0] >= w[1])
        {
            bail!(
                "--dcm-load-axis-pct {axis:?}: needs two or more relative loads in (0, {RELATIVE_LOAD_MAX_PCT}] %, rising"
            );
        }
        if args.throttle_list.len() < 2 {
            bail!(
                "--dcm-load-axis-pct: the tables over load need at least two throttle angles (two loads at each speed)"
            );
        }
    }
    // written after the work (the output row by row, after its resume record), so their
    // directories are checked before it (the plot's with its name, below)
    for (flag, path) in [
        ("--output", &args.common.output),
        ("--fit", &args.fit),
        ("--dcm", &args.dcm),
    ] {
        if let Some(path) = path {
            check_directory_exists(flag, path)?;
        }
    }
    let gas = GasModel::nasa_air();
    // checked at every speed before the work
    for &rpm in &args.rpm_list {
        burn_of(&args.burn, &gas, rpm)?;
    }
    if file.strokes != vengine::analytic::Strokes::Four {
        bail!("{}: map needs a four-stroke engine", file.source);
    }
    let mechanism = vengine::analytic::Mechanism::new(file.geometry("map")?)?;
    let valves = vengine::valvetrain::valvetrain(&file, "map").map_err(|e| anyhow!(e))?;
    let cylinders = file.cylinder_count();
    let ambient = Reservoir {
        pressure: args.ambient,
        temperature: args.ambient_temperature,
    };
    if let Some(list) = &args.spark_list {
        if list.is_empty()
            || list
                .iter()
                .any(|a| !(a.is_finite() && (-90.0..=180.0).contains(a)))
        {
            bail!("--spark-list {list:?}: every spark must be from -90 to 180 degrees before TDC");
        }
    }
    for (flag, list) in [
        ("--intake-shift-list", &args.intake_shift_list),
        ("--exhaust-shift-list", &args.exhaust_shift_list),
    ] {
        if list.is_empty() || list.iter().any(|s| !(s.is_finite() && s.abs() <= 90.0)) {
            bail!("{flag} {list:?}: every shift must be within ±90 crank degrees");
        }
    }
    // a value twice would compute its points twice and write them twice
    for (flag, list) in [
        ("--rpm-list", &args.rpm_list),
        ("--throttle-list", &args.throttle_list),
        (
            "--spark-list",
            args.spark_list.as_ref().unwrap_or(&Vec::new()),
        ),
        ("--intake-shift-list", &args.intake_shift_list),
        ("--exhaust-shift-list", &args.exhaust_shift_list),
    ] {
        if let Some(v) = list
            .iter()
            .enumerate()
            .find_map(|(i, v)| list[..i].contains(v).then_some(v))
        {
            bail!("{flag} {list:?}: {v} is given twice");
        }
    }
    let sparks: Vec<Option<f64>> = match &args.spark_list {
        Some(list) => list.iter().map(|a| Some(*a)).collect(),
        None => vec![None],
    };
    let phasings = args.intake_shift_list.len() * args.exhaust_shift_list.len();
    if args.fit.is_some() && (sparks.len() > 1 || phasings > 1) {
        bail!(
            "--fit: the mean-value engine is fitted at one spark and one cam phasing; give --spark-list and the shift lists one value each"
        );
    }
    for (flag, given) in [
        ("--dcm", args.dcm.is_some()),
        ("--tables-dir", args.tables_dir.is_some()),
    ] {
        if given && (sparks.len() > 1 || phasings > 1) {
            bail!(
                "{flag}: a table holds one value at each speed and throttle; give --spark-list and the shift lists one value each"
            );
        }
    }
    if let Some(path) = &args.plot.plot {
        vengine::plot::check_path(path)?;
        if sparks.len() > 1 || phasings > 1 {
            bail!(
                "--plot: the map's plot draws one curve a throttle angle; give --spark-list and the shift lists one value each"
            );
        }
    }
    let mut points: Vec<MapKey> = Vec::new();
    for &rpm in &args.rpm_list {
        for &throttle in &args.throttle_list {
            for &spark in &sparks {
                for &intake_shift in &args.intake_shift_list {
                    for &exhaust_shift in &args.exhaust_shift_list {
                        points.push(MapKey {
                            rpm,
                            throttle,
                            spark,
                            intake_shift,
                            exhaust_shift,
                        });
                    }
                }
            }
        }
    }
    // what the rows are computed with, kept beside --output so that a resumed map adds rows
    // of the same engine and conditions only
    let conditions = vengine::mean_value_file::Conditions {
        ambient_pa: args.ambient,
        ambient_k: args.ambient_temperature,
        exhaust_pa: args.exhaust,
        exhaust_k: args.exhaust_temperature,
        wall_k: args.wall_temperature,
        valve_cd: args.valve_cd,
        throttle_cd: args.throttle_cd,
        burn_deg: args.burn.burn,
        ignition_delay_deg: args.burn.ignition_delay,
        burn_map: args.burn.burn_map.clone(),
        delay_map: args.burn.delay_map.clone(),
        wiebe_a: args.burn.wiebe_a,
        wiebe_m: args.burn.wiebe_m,
        afr: args.burn.afr,
        lhv_mj_kg: args.burn.lhv,
        fuel_hc: args.burn.fuel_hc,
        flame_speed: args.burn.flame_speed.map(FlameFuel::name),
        flame_reference: args.burn.flame_reference.clone(),
        octane: args.burn.octane,
        knock_constants: args.burn.knock_constants.clone(),
        knock_margin_deg: args.burn.knock_margin_deg,
        steps_per_cycle: args.steps_per_cycle,
        tolerance: args.tolerance.tolerance,
    };
    let engine_text = match &args.common.engine {
        Some(p) => vengine::logs::read_text(p, vengine::logs::INPUT_LIMIT_BYTES)
            .with_context(|| format!("--engine {}: cannot read it", p.display()))?,
        None => vengine::engine_file::BUILTIN_ENGINE_TOML.to_string(),
    };
    let run_record = vengine::mean_value_file::MapRun {
        engine: file.name.clone(),
        engine_digest: vengine::mean_value_file::MapRun::digest(&engine_text),
        cycles: args.cycles,
        fixed_spark: args.fixed_spark,
        chen_flynn: friction,
        conditions: conditions.clone(),
    };
    // resume: the points an earlier run already wrote to --output
    let mut done: Vec<MapKey> = Vec::new();
    if let Some(path) = &args.common.output {
        let record = vengine::mean_value_file::MapRun::path_for(path);
        if path.exists() {
            match vengine::mean_value_file::MapRun::read(&record) {
                Err(e) => bail!(
                    "{}: cannot resume it without the record of what its rows were computed with ({e}); remove it or choose another --output",
                    path.display()
                ),
                Ok(earlier) if earlier != run_record => bail!(
                    "{}: its rows were computed with other settings ({} differ from this run's, per {}); remove it or choose another --output",
                    path.display(),
                    earlier.differences(&run_record).join(", "),
                    record.display()
                ),
                Ok(_) => {}
            }
        } else {
            std::fs::write(&record, run_record.to_toml())
                .with_context(|| format!("cannot write {}", record.display()))?;
        }
        if path.exists() {
            let mut text = vengine::logs::read_text(path, vengine::logs::LOG_LIMIT_BYTES)
                .with_context(|| format!("cannot read {} to resume it", path.display()))?;
            if text.lines().next() != Some(MAP_HEADER) {
                bail!(
                    "{}: exists and is not a map with these columns; remove it or choose another --output",
                    path.display()
                );
            }
            // every row is written whole with its newline: a last one without it was cut off
            // mid-write (a full disk, a power loss), its numbers maybe cut short too, and a
            // row appended to it would run on from it; it is taken off and its point computed
            // again
            if !text.ends_with('\n') {
                let mend = |end: Option<usize>| {
                    let mut f = std::fs::OpenOptions::new();
                    match end {
                        Some(len) => f.write(true).open(path).and_then(|f| f.set_len(len as u64)),
                        None => f
                            .append(true)
                            .open(path)
                            .and_then(|mut f| f.write_all(b"\n")),
                    }
                    .with_context(|| format!("cannot mend the cut-off end of {}", path.display()))
                };
                match text.rfind('\n') {
                    // the header alone, short of its newline: given it
                    None => {
                        mend(None)?;
                        text.push('\n');
                    }
                    Some(i) => {
                        mend(Some(i + 1))?;
                        eprintln!(
                            "vengine map: {}: line {}: the last row was cut off mid-write ({:?}): taken off, its point computed again",
                            path.display(),
                            text.lines().count(),
                            &text[i + 1..]
                        );
                        text.truncate(i + 1);
                    }
                }
            }
            let mut lines = text.lines().enumerate();
            lines.next();
            for (index, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
                let row: Option<Vec<f64>> =
                    line.split(',').map(|v| v.parse::<f64>().ok()).collect();
                match row
                    .as_deref()
                    .and_then(|r| MapKey::of_row(r, args.fixed_spark))
                {
                    Some(p) => done.push(p),
                    None => bail!(
                        "{}: line {}: cannot resume from the row {line:?}",
                        path.display(),
                        index + 1
                    ),
                }
            }
        }
    }
    let todo: Vec<MapKey> = points
        .iter()
        .copied()
        .filter(|p| !done.iter().any(|d| d.same(p)))
        .collect();
    eprintln!(
        "vengine map: {}: {} points, {} already in the output, {} to compute",
        file.name,
        points.len(),
        points.len() - todo.len(),
        todo.len()
    );
    let displacement = mechanism.swept_volume() * cylinders as f64;
    let ambient_density = args.ambient / (gas.gas_constant() * args.ambient_temperature);
    let shifted = |intake: f64, exhaust: f64| {
        let mut v = valves.clone();
        v.intake.peak_angle += intake.to_radians();
        v.exhaust.peak_angle += exhaust.to_radians();
        v
    };
    let evaluate = |point: MapKey| -> anyhow::Result<Vec<f64>> {
        let (rpm, angle) = (point.rpm, point.throttle);
        let valves = shifted(point.intake_shift, point.exhaust_shift);
        let mut combustion = burn_of(&args.burn, &gas, rpm)?;
        let delay = args.burn.at(rpm)?.1;
        if let Some(spark) = point.spark {
            combustion.start = (720.0 - (spark - delay)).rem_euclid(720.0).to_radians();
        }
        let search = point.spark.is_none() && !args.fixed_spark;
        let settings = MotoredSettings {
            speed: rpm_to_rad_s(rpm),
            manifold: ambient,
            exhaust: Reservoir {
                pressure: args.exhaust,
                temperature: args.exhaust_temperature,
            },
            discharge_coefficient: args.valve_cd,
            steps_per_cycle: args.steps_per_cycle,
            tolerance: args.tolerance.tolerance,
            combustion: Some(combustion),
            wall_heat: Some(WallHeat {
                wall_temperature: args.wall_temperature,
            }),
        };
        let area = args.throttle_cd * throttle.area(angle.to_radians());
        let operating = vengine::analytic::steady_operating_point(
            &gas,
            &mechanism,
            &valves,
            &settings,
            area,
            ambient,
            cylinders,
            args.cycles,
            search.then_some(MBT_SEARCH),
        )
        .with_context(|| format!("the point at {rpm} rev/min, {angle}°"))?;
        let c = operating.cycle;
        let misfired = c.burn_duration.is_nan();
        let flame = args.burn.flame_speed.is_some();
        // a warning a line of its own, past a terminal's progress counter
        let warn = |what: String| {
            if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                eprintln!();
            }
            eprintln!("vengine map: warning: at {rpm} rev/min, {angle}°: {what}");
        };
        if search && !misfired && at_mbt_search_limit(operating.mbt_before_tdc) {
            warn(format!(
                "the best spark is at the search's limit (the burn starting {:.0}° before TDC, over {:.0}°); the true MBT lies earlier",
                MBT_SEARCH.1.to_degrees(),
                c.burn_duration.to_degrees()
            ));
        }
        let margin = combustion.knock.map_or(0.0, |k| k.spark_margin);
        if let Some(what) =
            knocking_at_search_limit(operating.spark_before_tdc, c.knock_integral, margin)
                .filter(|_| search && !misfired)
        {
            warn(what);
        }
        if let Some(what) = autoignition_before_burn(&c) {
            warn(what);
        }
        if let Some(what) = loose_energy_balance(&c, args.tolerance.tolerance) {
            warn(what);
        }
        if operating.convergence > MAP_CONVERGENCE {
            warn(format!(
                "the point did not settle: its inducted mass changed by {:.2e} from the cycle before the last (more than {MAP_CONVERGENCE:.0e}); more --cycles may settle it",
                operating.convergence
            ));
        }
        let mean_piston_speed = mechanism.stroke() * rpm_to_rad_s(rpm) / std::f64::consts::PI;
        let fmep = friction.map_or(f64::NAN, |k| {
            vengine::analytic::chen_flynn_fmep(k, c.peak_pressure, mean_piston_speed)
        });
        let bmep = c.imep_net - fmep;
        let torque_mep = if friction.is_some() { bmep } else { c.imep_net };
        let mut row = vec![
            rpm,
            angle,
            torque_mep * displacement / (4.0 * std::f64::consts::PI),
            operating.manifold_pressure,
            c.inducted_mass / (ambient_density * mechanism.swept_volume()),
            c.inducted_mass,
            c.imep_net,
            // a point that misfires (--flame-speed: no flame in its mixture) has no best spark
            if search && !misfired {
                operating.mbt_before_tdc.to_degrees() + delay
            } else {
                f64::NAN
            },
            c.peak_pressure,
            c.peak_pressure_angle.to_degrees(),
            c.residual_fraction,
            fmep,
            bmep,
            operating.convergence,
            // the spark given, or MBT's, or with --octane the knock-limited one (none where
            // the point misfires)
            match point.spark {
                Some(spark) => spark,
                None if misfired => f64::NAN,
                None => operating.spark_before_tdc.to_degrees() + delay,
            },
            point.intake_shift,
            point.exhaust_shift,
        ];
        // the burn of the last cycle, its exhausted gas's temperature, its fuel and the fuel
        // consumption on torque_nm's work (brake with friction, else indicated)
        row.extend(reported_burn(&c, flame, delay));
        row.extend([
            c.exhaust_temperature,
            c.fuel_mass,
            vengine::analytic::specific_fuel_consumption(
                c.fuel_mass,
                torque_mep,
                mechanism.swept_volume(),
            ) * 3.6e9,
            c.knock_integral,
            c.knock_onset_angle.to_degrees(),
        ]);
        Ok(row)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let total = todo.len();
    let tick = || {
        let k = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if progress {
            eprint!("\rvengine map: {k}/{total} points");
            if k == total {
                eprintln!();
            }
        }
    };
    let rows: Vec<Vec<f64>> = match &args.common.output {
        Some(path) => {
            // each finished point is appended at once, so an interrupted run resumes
            let fresh = !path.exists();
            let mut out = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .with_context(|| format!("cannot open {}", path.display()))?;
            if fresh {
                // in one write, as each row is
                out.write_all(format!("{MAP_HEADER}\n").as_bytes())?;
            }
            let out = Mutex::new(out);
            pool.install(|| {
                todo.par_iter().try_for_each(|&p| -> anyhow::Result<()> {
                    let row = evaluate(p)?;
                    let mut line = Vec::new();
                    tables::write_row(&mut line, &row)?;
                    let mut f = out.lock().expect("no writer panics");
                    f.write_all(&line)
                        .and_then(|()| f.flush())
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    drop(f);
                    tick();
                    Ok(())
                })
            })?;
            if args.fit.is_none()
                && args.dcm.is_none()
                && args.tables_dir.is_none()
                && args.plot.plot.is_none()
            {
                return Ok(ExitCode::SUCCESS);
            }
            // the fit, the DCM tables and the plot take the file's rows of this run's points,
            // resumed ones too (rows of other sparks or phasings an earlier run wrote stay out)
            let text = vengine::logs::read_text(path, vengine::logs::LOG_LIMIT_BYTES)
                .with_context(|| format!("cannot read {} back", path.display()))?;
            let mut rows = Vec::new();
            for (n, l) in text.lines().enumerate().skip(1) {
                if l.trim().is_empty() {
                    continue;
                }
                let row: Option<Vec<f64>> = l.split(',').map(|v| v.parse::<f64>().ok()).collect();
                let Some((row, point)) = row.and_then(|r| {
                    let point = MapKey::of_row(&r, args.fixed_spark)?;
                    Some((r, point))
                }) else {
                    bail!(
                        "{}: line {}: cannot read back the row {l:?}",
                        path.display(),
                        n + 1
                    );
                };
                if points.iter().any(|p| p.same(&point)) {
                    rows.push(row);
                }
            }
            rows
        }
        None => {
            let rows: Vec<Vec<f64>> = pool.install(|| {
                todo.par_iter()
                    .map(|&p| {
                        let r = evaluate(p);
                        tick();
                        r
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })?;
            with_output(&args.common, |out| {
                writeln!(out, "{MAP_HEADER}")?;
                for row in &rows {
                    tables::write_row(out, row)?;
                }
                Ok(())
            })?;
            rows
        }
    };
    if let Some(path) = &args.plot.plot {
        let (wide, spec) = map_plot(&args.throttle_list, &rows, args.burn.octane.is_some());
        vengine::plot::plot_csv(&wide, &spec, path)?;
    }
    if args.dcm.is_some() || args.tables_dir.is_some() {
        let load = || relative_load(mechanism.swept_volume(), gas.gas_constant());
        // the columns, the relative load after the air it is reckoned from
        let mut quantities: Vec<DcmQuantity> = Vec::new();
        for (column, _, _) in MAP_DCM_COLUMNS {
            quantities.push(DcmQuantity::column(column));
            if column == "air_mass_kg_per_cycle" {
                quantities.push(DcmQuantity::new(RELATIVE_LOAD, load()));
            }
        }
        let (mut maps, mut left) =
            map_dcm_tables(&args.rpm_list, &args.throttle_list, &quantities, &rows)?;
        let density_per_pa =
            mechanism.swept_volume() * gas.gas_constant().recip() / args.ambient_temperature;
        let (air, map) = (map_column("air_mass_kg_per_cycle"), map_column("map_pa"));
        let over_map = || {
            MAP_DCM_OVER_MAP
                .iter()
                .map(|&q| match q {
                    q if q == SPEED_DENSITY_VE.0 => DcmQuantity::new(
                        SPEED_DENSITY_VE,
                        Box::new(move |r| r[air] / (r[map] * density_per_pa)),
                    ),
                    q => DcmQuantity::column(q),
                })
                .collect::<Vec<_>>()
        };
        let fuel = map_column("fuel_kg_per_cycle");
        let over_torque = || {
            MAP_DCM_OVER_TORQUE
                .iter()
                .map(|&q| match q {
                    q if q == RELATIVE_LOAD.0 => DcmQuantity::new(RELATIVE_LOAD, load()),
                    // kg a cylinder and cycle × cylinders × cycles an hour (n/2 · 60)
                    q if q == FUEL_FLOW.0 => DcmQuantity::new(
                        FUEL_FLOW,
                        Box::new(move |r| r[fuel] * cylinders as f64 * r[0] * 30.0),
                    ),
                    q => DcmQuantity::column(q),
                })
                .collect::<Vec<_>>()
        };
        let over_load = || {
            MAP_DCM_OVER_LOAD
                .iter()
                .map(|&q| DcmQuantity::column(q))
                .collect::<Vec<_>>()
        };
        let axes = [
            args.dcm_map_axis.as_deref().map(|at| {
                let axis = DcmAxis {
                    flag: "--dcm-map-axis-pa",
                    suffix: "over_map",
                    label: "MAP",
                    unit: "Pa",
                    at,
                    of_row: Box::new(move |r| r[map]),
                };
                (axis, over_map())
            }),
            args.dcm_load_axis.as_deref().map(|at| {
                let axis = DcmAxis {
                    flag: "--dcm-load-axis-pct",
                    suffix: "over_load",
                    label: "relative load",
                    unit: "%",
                    at,
                    of_row: load(),
                };
                (axis, over_load())
            }),
            args.dcm_torque_axis.as_deref().map(|at| {
                let torque = map_column("torque_nm");
                let axis = DcmAxis {
                    flag: "--dcm-torque-axis-nm",
                    suffix: "over_torque",
                    label: "torque",
                    unit: "Nm",
                    at,
                    of_row: Box::new(move |r| r[torque]),
                };
                (axis, over_torque())
            }),
        ];
        for (axis, quantities) in axes.iter().flatten() {
            let (mut over, left_over, outside) = map_dcm_over(axis, quantities, &rows);
            if axis.suffix == "over_torque" {
                let sfc = over_torque_sfc(&over, axis.at);
                left.extend(sfc.as_ref().err().cloned());
                over.extend(sfc.ok());
            }
            maps.extend(over);
            left.extend(left_over);
            if outside.0 > 0 {
                eprintln!(
                    "vengine map: warning: {} reaches beyond the mapped {} at {} of its {} cells (speed × {}); those are extrapolated along each speed's end segments, the throttle held within its mapped angles",
                    axis.flag,
                    match axis.suffix {
                        "over_map" => "pressures",
                        "over_load" => "loads",
                        _ => "torques",
                    },
                    outside.0,
                    outside.1,
                    axis.label
                );
            }
        }
        if let Some(path) = &args.dcm {
            let text = vengine::dcm::file(
                &[format!(
                    "vengine map of {}: {} speeds × {} throttle angles, one value a point \
                     (the columns of its CSV)",
                    file.name,
                    maps.first().map_or(0, |m| m.x.len()),
                    maps.first().map_or(0, |m| m.y.len()),
                )],
                &maps,
            )
            .map_err(|e| anyhow!("--dcm {}: {e}", path.display()))?;
            std::fs::write(path, text)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(dir) = &args.tables_dir {
            for m in &maps {
                let y = match m.name.rsplit_once("_over_") {
                    Some((_, "map")) => "map_pa",
                    Some((_, "load")) => RELATIVE_LOAD.0,
                    Some((_, "torque")) => "torque_nm",
                    _ => "throttle_deg",
                };
                let text = m
                    .to_csv(y)
                    .map_err(|e| anyhow!("--tables-dir {}: {e}", dir.display()))?;
                let path = dir.join(format!("{}.csv", m.name));
                std::fs::write(&path, text)
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
        }
        let (absent, partial): (Vec<_>, Vec<_>) = left.iter().partition(|(_, why)| why.is_none());
        let flag = if args.dcm.is_some() {
            "--dcm"
        } else {
            "--tables-dir"
        };
        if !absent.is_empty() {
            let names: Vec<&str> = absent.iter().map(|(c, _)| c.as_str()).collect();
            eprintln!(
                "vengine map: {flag}: not computed in this map, so not written: {}",
                names.join(", ")
            );
        }
        for (column, why) in partial {
            eprintln!(
                "vengine map: warning: {flag} leaves out {column}: {}",
                why.as_deref().unwrap_or_default()
            );
        }
        for (flag, place) in [
            ("DCM characteristic maps", &args.dcm),
            ("CSV tables", &args.tables_dir),
        ] {
            if let Some(place) = place {
                eprintln!("vengine map: {} {flag} to {}", maps.len(), place.display());
            }
        }
    }
    if let Some(path) = &args.fit {
        use vengine::mean_value_file::{fit_map, FitContext};
        // points that did not settle were warned of when computed, perhaps in an earlier run
        // of a resumed map: the fit says again which it takes
        let unsettled: Vec<String> = rows
            .iter()
            .filter(|r| r[13] > MAP_CONVERGENCE)
            .map(|r| format!("{} rev/min, {}° ({:.1e})", r[0], r[1], r[13]))
            .collect();
        if !unsettled.is_empty() {
            eprintln!(
                "vengine map: warning: the fit takes {} point(s) that did not settle (inducted mass changing by more than {MAP_CONVERGENCE:.0e} a cycle; more --cycles may settle them): {}",
                unsettled.len(),
                unsettled.join("; ")
            );
        }
        let points: Vec<vengine::mean_value_file::MapPoint> = rows
            .iter()
            .map(|r| vengine::mean_value_file::MapPoint {
                rpm: r[0],
                torque_nm: r[2],
                map_pa: r[3],
                air_mass_kg_per_cycle: r[5],
                spark_deg: r[14],
                // a searched spark is recorded in mbt_spark_deg too (NaN where given)
                spark_searched: !r[7].is_nan(),
            })
            .collect();
        let fit = fit_map(
            &points,
            &FitContext {
                engine: file.name.clone(),
                cylinders,
                swept_volume: mechanism.swept_volume(),
                gas_constant: gas.gas_constant(),
                gamma: gas.gamma(args.ambient_temperature),
                chen_flynn: friction,
                conditions: conditions.clone(),
            },
        )?;
        std::fs::write(path, fit.to_toml())
            .with_context(|| format!("cannot write {}", path.display()))?;
        let surfaces = match (
            &fit.volumetric_efficiency.polynomial,
            &fit.torque_nm.polynomial,
        ) {
            (Some(eta), Some(torque)) => format!(
                "and polynomials with rms residuals {:.2e} in η_v, {:.3} N·m in torque",
                eta.rms, torque.rms
            ),
            // both maps stand on the same points, so both have a surface or neither
            _ => format!(
                "no polynomials: {}",
                fit.volumetric_efficiency.why_no_surface()
            ),
        };
        eprintln!(
            "vengine map: mean-value engine of {} points to {}: their tables, {surfaces}",
            fit.points,
            path.display(),
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn transient(args: TransientArgs) -> anyhow::Result<ExitCode> {
    use std::f64::consts::PI;
    use vengine::analytic::{
        chen_flynn_fmep, run_engine_fueled, EngineSettings, GasModel, Intake, Reservoir, WallHeat,
    };
    // the plot's file is refused before the run, not after it
    if let Some(path) = &args.plot.plot {
        vengine::plot::check_path(path)?;
    }
    let fit = vengine::mean_value_file::FitFile::read(&args.fit)?;
    let file = load_engine(&args.common)?;
    if fit.engine != file.name || fit.cylinders != file.cylinder_count() {
        bail!(
            "--fit {}: fitted to {:?} ({} cylinders), not to this engine {:?} ({}); run `vengine map --fit` on it",
            args.fit.display(),
            fit.engine,
            fit.cylinders,
            file.name,
            file.cylinder_count()
        );
    }
    let omega = check_rpm(args.rpm)?;
    if !(args.rpm > 0.0 && args.rpm <= 30_000.0) {
        bail!("--rpm {}: must be in (0, 30000] rev/min", args.rpm);
    }
    let throttle = file.throttle_model("transient")?;
    let wide_open = throttle.wide_open_angle().to_degrees();
    for (flag, a) in [("--from-deg", args.from), ("--to-deg", args.to)] {
        if !(a.is_finite() && a > 0.0 && a <= wide_open + 1e-9) {
            bail!("{flag} {a}: must be in (0, {wide_open:.2}] degrees (wide open)");
        }
    }
    if !(args.duration.is_finite() && args.duration > 0.0 && args.duration <= 60.0) {
        bail!("--duration-s {}: must be in (0, 60] s", args.duration);
    }
    if !(args.step_at.is_finite() && args.step_at >= 0.0 && args.step_at < args.duration) {
        bail!(
            "--step-at-s {}: must be in [0, {}) s (the window)",
            args.step_at,
            args.duration
        );
    }
    if !(1..=1000).contains(&args.settle_cycles) {
        bail!(
            "--settle-cycles {}: must be from 1 to 1000",
            args.settle_cycles
        );
    }
    let manifolds = file
        .manifolds
        .unwrap_or(vengine::engine_file::ManifoldsSection {
            intake_volume: None,
            exhaust: None,
        });
    let manifold_volume = match args.manifold {
        // the engine file's, else twice the displacement (ASSUMED)
        None => manifolds.intake_volume.unwrap_or(2.0 * fit.displacement_m3),
        Some(l) if l.is_finite() && l > 0.0 && l <= 1000.0 => l * 1e-3,
        Some(l) => bail!("--manifold-l {l}: must be in (0, 1000] litres"),
    };
    let c = &fit.conditions;
    let gas = GasModel::nasa_air();
    let burn = BurnArgs {
        spark: fit.spark_deg,
        burn: c.burn_deg,
        wiebe_a: c.wiebe_a,
        wiebe_m: c.wiebe_m,
        afr: c.afr,
        lhv: c.lhv_mj_kg,
        fuel_hc: c.fuel_hc,
        ignition_delay: c.ignition_delay_deg,
        burn_map: c.burn_map.clone(),
        delay_map: c.delay_map.clone(),
        flame_speed: c
            .flame_speed
            .as_deref()
            .map(FlameFuel::named)
            .transpose()
            .with_context(|| format!("--fit {}", args.fit.display()))?,
        flame_reference: c.flame_reference.clone(),
        // a map made with a knock model: the transient follows each cycle's knock too
        octane: c.octane,
        knock_constants: c.knock_constants.clone(),
        knock_margin_deg: c.knock_margin_deg,
    };
    let mut combustion =
        burn_of(&burn, &gas, args.rpm).with_context(|| format!("--fit {}", args.fit.display()))?;
    let film = match &args.wall_wetting {
        None => None,
        Some(v) if v.len() == 2 && (0.0..1.0).contains(&v[0]) && v[1] > 0.0 && v[1] <= 100.0 => {
            Some((v[0], v[1]))
        }
        Some(v) => {
            bail!("--wall-wetting {v:?}: needs X,TAU with X in [0, 1) and TAU in (0, 100] s")
        }
    };
    if !(args.injection.is_finite() && (0.0..720.0).contains(&args.injection)) {
        bail!("--injection-deg {}: must be in [0, 720)", args.injection);
    }
    let stoichiometric = vengine::analytic::stoichiometric_air_fuel_ratio(c.fuel_hc);
    if let Some((x, tau)) = film {
        combustion.fuel = vengine::analytic::Fuel::PortInjection {
            lower_heating_value: c.lhv_mj_kg * 1e6,
            stoichiometric_ratio: stoichiometric,
            wall_wetting: vengine::analytic::WallWetting {
                fraction: x,
                time_constant: tau,
                injection_angle: args.injection.to_radians(),
            },
        };
    }
    let engine = file.engine("transient")?;
    let valves = vengine::valvetrain::valvetrain(&file, "transient").map_err(|e| anyhow!(e))?;
    let mechanism = engine.mechanism();
    let ambient = Reservoir {
        pressure: c.ambient_pa,
        temperature: c.ambient_k,
    };
    let steps_per_cycle = args.steps_per_cycle;
    let tolerance = args.tolerance.unwrap_or(c.tolerance);
    check_integration(steps_per_cycle, tolerance)?;
    // a speed ramp from the window's start: (rate (rpm/s), final speed (rpm))
    let ramp = match args.ramp_to {
        None => None,
        Some(_) if args.free_crankshaft => {
            bail!("--ramp-to-rpm: the ramp prescribes the speed; --free-crankshaft lets it go (choose one)")
        }
        Some(n) if n.is_finite() && n > 0.0 && n <= 30_000.0 && n != args.rpm => {
            if !(args.ramp_rate.is_finite() && args.ramp_rate > 0.0 && args.ramp_rate <= 1e6) {
                bail!(
                    "--ramp-rpm-per-s {}: must be in (0, 1e6] rev/min per second",
                    args.ramp_rate
                );
            }
            Some((args.ramp_rate * (n - args.rpm).signum(), n))
        }
        Some(n) => bail!(
            "--ramp-to-rpm {n}: must be in (0, 30000] rev/min and differ from --rpm {}",
            args.rpm
        ),
    };
    let cycle_time = 4.0 * PI / omega;
    let dt = cycle_time / steps_per_cycle as f64;
    // the window's cycles: those the crankshaft turns in --duration-s (along a ramp, the
    // angle it covers then)
    let window_cycles = match ramp {
        None => (args.duration / cycle_time).ceil() as usize,
        Some((rate, to)) => {
            let (alpha, w1) = (rpm_to_rad_s(rate), rpm_to_rad_s(to));
            let ramp_time = ((w1 - omega) / alpha).min(args.duration);
            let angle = omega * ramp_time
                + 0.5 * alpha * ramp_time * ramp_time
                + w1 * (args.duration - ramp_time);
            (angle / (4.0 * PI)).ceil().max(1.0) as usize
        }
    };
    let settle = args.settle_cycles as f64 * cycle_time;
    let area_of = |deg: f64| c.throttle_cd * throttle.area(deg.to_radians());
    let (before, after) = (area_of(args.from), area_of(args.to));
    let area = |t: f64| {
        if t < settle + args.step_at {
            before
        } else {
            after
        }
    };
    for (flag, v) in [
        ("--blow-by-mm2", args.blow_by),
        ("--breather-mm2", args.breather),
    ] {
        if !(v.is_finite() && (0.0..=1e4).contains(&v)) {
            bail!("{flag} {v}: must be in [0, 10000] mm²");
        }
    }
    let crankcase = match args.crankcase_volume {
        None => None,
        Some(l) if l.is_finite() && l > 0.0 && l <= 1000.0 => Some(vengine::analytic::Crankcase {
            volume_at_tdc: l * 1e-3,
            blow_by_area: args.blow_by * 1e-6,
            breather_area: args.breather * 1e-6,
            ambient,
            // held at its oil's temperature, ASSUMED 360 K
            temperature: Some(360.0),
        }),
        Some(l) => bail!("--crankcase-l {l}: must be in (0, 1000] litres"),
    };
    if let Some(a) = args.tailpipe {
        if !(a.is_finite() && a > 0.0 && a <= 1e5) {
            bail!("--tailpipe-mm2 {a}: must be in (0, 100000] mm²");
        }
    }
    // the flag's tailpipe, else the engine file's, else 1500 mm² (ASSUMED)
    let tailpipe = |file_area: Option<f64>| {
        args.tailpipe
            .map(|a| a * 1e-6)
            .or(file_area)
            .unwrap_or(1500e-6)
    };
    let exhaust_volume = match args.exhaust_volume {
        // the engine file's, if it has one
        None => manifolds
            .exhaust
            .map(|(volume, area)| vengine::analytic::ExhaustVolume {
                volume,
                tailpipe_area: tailpipe(area),
                temperature: None,
            }),
        Some(l) if l.is_finite() && l > 0.0 && l <= 1000.0 => {
            Some(vengine::analytic::ExhaustVolume {
                volume: l * 1e-3,
                tailpipe_area: tailpipe(manifolds.exhaust.and_then(|e| e.1)),
                temperature: None,
            })
        }
        Some(l) => bail!("--exhaust-l {l}: must be in (0, 1000] litres"),
    };
    if args.tailpipe.is_some() && exhaust_volume.is_none() {
        bail!(
            "--tailpipe-mm2: the tailpipe is an exhaust volume's outlet; give --exhaust-l (or the engine file's manifolds.exhaust_volume_m3)"
        );
    }
    if let Some(k) = args.traced {
        if !(2..=64).contains(&k) {
            bail!("--traced {k}: the tables need from 2 to 64 manifold pressures");
        }
    }
    if args.traced_tables.is_some() && args.traced.is_none() {
        bail!("--traced-tables: it writes the tables --traced K makes; give --traced K");
    }
    if args.traced_source.is_some() && args.traced.is_none() {
        bail!(
            "--traced-source: what the tables --traced K makes are made from (a file's tables, --traced-from, say so themselves); give --traced K"
        );
    }
    let traced_source = args.traced_source.unwrap_or(TracedSource::Engine);
    // the file the tables go to, opened before the run so that a path that cannot be written
    // is refused in one line
    let mut traced_tables_out = args
        .traced_tables
        .as_ref()
        .map(|path| {
            std::fs::File::create(path)
                .with_context(|| format!("--traced-tables {}: cannot write", path.display()))
        })
        .transpose()?;
    // the reduced engine's tables from a file: read before the run is announced, and refused
    // in one line where the run cannot use them
    let traced_file = match &args.traced_from {
        None => None,
        Some(path) => {
            let read =
                vengine::traces_file::read(path).map_err(|e| anyhow!("--traced-from {e}"))?;
            let steps = read.traces.traces()[0].steps();
            if steps != steps_per_cycle {
                bail!(
                    "--traced-from {}: its tables have {steps} steps a cycle; the run's --steps-per-cycle is {steps_per_cycle}",
                    path.display()
                );
            }
            Some(read)
        }
    };
    let (traced_file, traced_file_conditions) = match traced_file {
        Some(read) => (Some(read.traces), read.conditions),
        None => (None, vengine::traces_file::UNRECORDED),
    };
    if args.traced.is_some() || traced_file.is_some() {
        for (flag, given) in [
            ("--crankcase-l", crankcase.is_some()),
            ("--wall-wetting", film.is_some()),
        ] {
            if given {
                bail!(
                    "--traced: the reduced engine runs without a crankcase or a wall film; not with {flag}"
                );
            }
        }
        // one cylinder's tables breathed from a held manifold into the fixed exhaust at the
        // map's mean spark
        let one_cylinder = match &traced_file {
            Some(t) => t.traces()[0].index == vengine::analytic::TracesIndex::Instantaneous,
            None => traced_source == TracedSource::Cylinder,
        };
        for (flag, given) in [
            ("--exhaust-l", exhaust_volume.is_some()),
            ("--spark-map", args.spark_map),
        ] {
            if given && one_cylinder {
                bail!(
                    "--traced: one cylinder's tables run into the fixed exhaust without the spark map; not with {flag} (the whole engine's, --traced-source engine, hold them)"
                );
            }
        }
    }
    // the reduced engine's speeds (rev/min): the flag's, else about the run's
    let traced_rpms = match (&args.traced_rpm, args.traced) {
        (Some(_), None) => {
            bail!("--traced-rpm-list: the speeds of the reduced engine's tables need --traced K")
        }
        (_, None) => vec![],
        (Some(list), Some(_)) => {
            if list.is_empty()
                || list.len() > 64
                || list
                    .iter()
                    .any(|n| !(n.is_finite() && *n > 0.0 && *n <= 30_000.0))
                || list.windows(2).any(|w| w[0] >= w[1])
            {
                bail!("--traced-rpm-list {list:?}: needs 1 to 64 speeds in (0, 30000] rev/min, strictly rising");
            }
            list.clone()
        }
        (None, Some(_)) => match ramp {
            _ if args.free_crankshaft => vec![0.9 * args.rpm, args.rpm, 1.1 * args.rpm],
            Some((_, to)) => {
                let (lo, hi) = (args.rpm.min(to), args.rpm.max(to));
                let k = ((hi - lo) / 300.0).ceil().max(1.0) as usize;
                (0..=k)
                    .map(|j| lo + (hi - lo) * j as f64 / k as f64)
                    .collect()
            }
            None => vec![args.rpm],
        },
    };
    // the run's speeds (its start and a ramp's end) within the tables' (to 1%): beyond them
    // the tables extrapolate from the start
    let table_rpms: Vec<f64> = match &traced_file {
        Some(t) => t.speeds().iter().map(|w| w * 30.0 / PI).collect(),
        None => traced_rpms.clone(),
    };
    // tables at one speed run only held at it (the library's rule, said before the run)
    if let [rpm] = table_rpms[..] {
        if args.free_crankshaft || ramp.is_some() || (rpm / args.rpm - 1.0).abs() > 1e-12 {
            let source = match &args.traced_from {
                Some(path) => format!("--traced-from {}", path.display()),
                None => format!("--traced-rpm-list {rpm}"),
            };
            bail!(
                "{source}: the reduced engine's tables are at one speed ({rpm} rev/min) and run only held at it (--rpm {}); a moving speed needs two or more",
                args.rpm
            );
        }
    }
    if let (Some(&first), Some(&last)) = (table_rpms.first(), table_rpms.last()) {
        for (flag, n) in [
            ("--rpm", Some(args.rpm)),
            ("--ramp-to-rpm", ramp.map(|r| r.1)),
        ] {
            if let Some(n) = n.filter(|&n| n < 0.99 * first || n > 1.01 * last) {
                bail!(
                    "{flag} {n}: beyond the reduced engine's tables' speeds ({first:.0} to {last:.0} rev/min), which would extrapolate there; tabulate over it (--traced-rpm-list)"
                );
            }
        }
    }
    let settings = EngineSettings {
        speed: omega,
        intake: Intake::Manifold {
            volume: manifold_volume,
            ambient,
            // isothermal at the ambient temperature, as the map's manifold and the mean-value
            // model's are
            temperature: Some(ambient.temperature),
            start_pressure: None,
        },
        exhaust: Reservoir {
            pressure: c.exhaust_pa,
            temperature: c.exhaust_k,
        },
        discharge_coefficient: c.valve_cd,
        steps_per_cycle,
        tolerance,
        combustion: Some(combustion),
        wall_heat: Some(WallHeat {
            wall_temperature: c.wall_k,
        }),
        crankcase,
        crankshaft: None,
        ramp: None,
        exhaust_volume,
    };
    let phases = engine.phases().to_vec();
    let sink = args.rrd.as_deref().map(rrd_sink).transpose()?;
    let scene = match sink {
        Some(_) => {
            Some(vengine::review::scene(&file, None, "transient --rrd").map_err(|e| anyhow!(e))?)
        }
        None => None,
    };
    let dyno_gains = if args.free_crankshaft {
        let gains = match args.dyno_gains[..] {
            [kp, ki] if kp.is_finite() && ki.is_finite() && kp >= 0.0 && ki >= 0.0 => (kp, ki),
            _ => bail!(
                "--dyno-gains {:?}: needs KP,KI, both finite and at least 0",
                args.dyno_gains
            ),
        };
        if !(args.dyno_inertia.is_finite() && (0.0..=1e4).contains(&args.dyno_inertia)) {
            bail!(
                "--dyno-inertia-kg-m2 {}: must be in [0, 10000] kg·m²",
                args.dyno_inertia
            );
        }
        if !(args.dyno_max.is_finite() && args.dyno_max > 0.0 && args.dyno_max <= 1e6) {
            bail!("--dyno-max-nm {}: must be in (0, 1e6] N·m", args.dyno_max);
        }
        Some(gains)
    } else {
        None
    };
    // per recorded step: (time in the window, throttle area, MAP, the cylinders' gas torque,
    // the crankcase pressure (NaN without its model), speed, the dynamometer's torque, the
    // engine angle, the acceleration, the exhaust pressure)
    let mut steps: Vec<[f64; 10]> = Vec::new();
    // for a recording: each step's engine angle (rad) and cylinder pressures (Pa)
    let mut frames: Vec<(f64, Vec<f64>)> = Vec::new();
    // the mean-value engine, before the run is announced: a fit without the surfaces asked for
    // is refused in one line
    let mv = fit
        .engine(manifold_volume, args.polynomial)
        .map_err(|e| anyhow!("{}: {e}", args.fit.display()))?;
    // the map's sparks for the cycle model to follow, refused in one line where it has none
    let spark_map = if args.spark_map {
        let Some(points) = &fit.spark_table else {
            bail!(
                "--spark-map: {} holds no spark table (its map was made at a fixed spark or a spark list, or before the fits kept one); run `vengine map --fit` again with the sparks searched",
                args.fit.display()
            );
        };
        let table = vengine::mean_value_file::spark_table(points)
            .map_err(|e| anyhow!("{}: spark_table: {e}", args.fit.display()))?;
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q[2]), hi.max(q[2]))
            });
        Some((table, (lo, hi)))
    } else {
        None
    };
    // where the speed moves, the burn follows the fit's maps of it
    let follows =
        (args.free_crankshaft || ramp.is_some()) && (c.burn_map.is_some() || c.delay_map.is_some());
    // what the reduced engine's tables are made from besides the speed and the MAP, as the
    // tables file records it: the engine, the gas, the run's settings but its speed (the
    // ambient, manifold, exhaust, valves' C_D, grid, tolerance, burn at --rpm, walls, exhaust
    // volume), the burn's flags and whether it follows the fit's maps, and the ECU's fuel
    // and sparks (the fit's mean-value engine, its AFR, the spark map); a file's tables made
    // under others are refused before the run (only where a tables file is read or written:
    // the description holds every lift table)
    let conditions = if args.traced_from.is_some() || args.traced_tables.is_some() {
        vengine::traces_file::conditions_digest(&format!(
            "{:?}",
            (
                mechanism,
                &phases,
                &valves,
                &gas,
                EngineSettings {
                    speed: 0.0,
                    ..settings
                },
                &burn,
                follows,
                (c.afr, &spark_map, &mv),
            )
        ))
    } else {
        vengine::traces_file::UNRECORDED
    };
    if let Some(path) = args.traced_from.as_deref() {
        if traced_file_conditions == vengine::traces_file::UNRECORDED {
            eprintln!(
                "vengine transient: note: --traced-from {}: the file does not record the conditions its tables were made under (conditions 0), so they are not checked against this run's",
                path.display()
            );
        } else if traced_file_conditions != conditions {
            bail!(
                "--traced-from {}: its tables were made under other conditions than this run's (conditions {traced_file_conditions} against {conditions}, a digest of the engine file, the fit's conditions, burn and ECU, the ambient, manifold, exhaust, --steps-per-cycle and --tolerance, which a file made by another version of vengine may not match either); make them for this run with --traced K --traced-tables FILE",
                path.display()
            );
        }
    }
    eprintln!(
        "vengine transient: {}: {} settling cycles at {}°, then {} cycles with the step to {}° at {} s{}",
        file.name,
        args.settle_cycles,
        args.from,
        window_cycles,
        args.to,
        args.step_at,
        match ramp {
            _ if args.free_crankshaft => ", the crankshaft free against the dynamometer".into(),
            Some((rate, to)) => format!(", the speed ramped to {to} rev/min at {rate} rev/min/s"),
            None => String::new(),
        }
    );
    // the ECU: fuel for the air the speed–density equation (the fit's η_v) estimates
    let swept = mechanism.swept_volume();
    struct SpeedDensity<'a> {
        engine: &'a vengine::analytic::MeanValueEngine,
        cylinders: f64,
        target: f64,
        /// The burn's flags, and whether the burn follows its maps of the speed (where the
        /// speed moves).
        burn: (&'a BurnArgs, &'a GasModel),
        follows: bool,
        /// The map's sparks (`--spark-map`), and the range they span (°).
        spark: Option<(vengine::analytic::MapTable, (f64, f64))>,
    }
    impl vengine::analytic::Fueling for SpeedDensity<'_> {
        fn injected(
            &self,
            _cylinder: usize,
            _time: f64,
            manifold_pressure: f64,
            speed: f64,
        ) -> f64 {
            // one cylinder's share of a cycle's air, ṁ_cyl·120/N over the cylinders, at the
            // speed it measures
            let rpm = speed * 30.0 / PI;
            self.engine.cylinder_flow(manifold_pressure, rpm) * 120.0
                / rpm
                / self.cylinders
                / self.target
        }

        fn burn(&self, _cylinder: usize, speed: f64, manifold: f64) -> Option<(f64, f64)> {
            if !self.follows && self.spark.is_none() {
                return None;
            }
            // the fit's burn duration and delay at the speed of the cycle's start (a map that
            // cannot give them there is refused by the run, as NaN), and with the spark map
            // its spark at that speed and manifold pressure, held within the map's sparks
            let (burn, gas) = self.burn;
            let rpm = speed * 30.0 / PI;
            let Ok(c) = burn_of(burn, gas, rpm) else {
                return Some((f64::NAN, f64::NAN));
            };
            let start = match (&self.spark, burn.at(rpm)) {
                (None, _) => c.start,
                (Some((table, (lo, hi))), Ok((_, delay))) => {
                    let spark = table.at(manifold, rpm).clamp(*lo, *hi);
                    (720.0 - (spark - delay)).rem_euclid(720.0).to_radians()
                }
                (Some(_), Err(_)) => f64::NAN,
            };
            Some((start, c.duration))
        }
    }
    let ecu = SpeedDensity {
        engine: &mv,
        cylinders: phases.len() as f64,
        target: c.afr,
        burn: (&burn, &gas),
        follows,
        spark: spark_map,
    };
    // the mean-value engine from its own steady state at the first angle
    let rate =
        |p: f64| mv.pressure_rate(p, args.rpm, before, (ambient.pressure, ambient.temperature));
    let (mut lo, mut hi) = (1e-3 * ambient.pressure, ambient.pressure);
    if rate(hi)?.0 >= 0.0 {
        lo = hi;
    }
    while hi - lo > 1e-6 * ambient.pressure {
        let mid = 0.5 * (lo + hi);
        if rate(mid)?.0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mv_start = 0.5 * (lo + hi);
    // the dynamometer of a free crankshaft, its integrator primed to absorb the mean-value
    // model's torque there (the settling cycles finish the cycle model's)
    let dynamometer = if let Some((kp, ki)) = dyno_gains {
        let absorbed = mv.torque.at(mv_start, args.rpm);
        Some(vengine::analytic::sies::Dynamometer {
            inertia: args.dyno_inertia,
            setpoint: omega,
            proportional: kp,
            integral: ki,
            max_torque: args.dyno_max,
            error_integral: if ki > 0.0 { -absorbed / ki } else { 0.0 },
        })
    } else {
        None
    };
    // the moving parts: the step table's inertia torque, a free crankshaft's J(θ)
    let train = file.cranktrain("transient")?;
    let settings = EngineSettings {
        crankshaft: dynamometer.map(|d| vengine::analytic::CrankshaftDynamics {
            masses: *train.cylinder().masses(),
            friction: fit.chen_flynn,
            load: vengine::analytic::Load::Dynamometer(d),
        }),
        ramp: ramp.map(|(rate, to)| vengine::analytic::SpeedRamp {
            start_angle: args.settle_cycles as f64 * 4.0 * PI,
            acceleration: rpm_to_rad_s(rate),
            final_speed: rpm_to_rad_s(to),
        }),
        ..settings
    };
    let run = run_engine_fueled(
        &gas,
        mechanism,
        &phases,
        &valves,
        &settings,
        &area,
        Some(&ecu),
        args.settle_cycles + window_cycles,
        |st| {
            if st.cycle < args.settle_cycles {
                return;
            }
            let k = st.cycle * steps_per_cycle + st.step + 1;
            let engine_angle = k as f64 * 4.0 * PI / steps_per_cycle as f64;
            steps.push([
                st.time - settle,
                st.throttle_area,
                st.manifold_pressure,
                st.gas_torque,
                st.crankcase_pressure,
                st.speed,
                st.load_torque,
                engine_angle,
                st.acceleration,
                st.exhaust_pressure,
            ]);
            if scene.is_some() {
                frames.push((
                    engine_angle,
                    st.cylinders.iter().map(|c| c.pressure).collect(),
                ));
            }
        },
    )
    .map_err(cycle_error)?;
    // a speed beyond the map's (by more than 1%): the mean-value model's tables hold their end
    // values there
    let (slowest, fastest) = fit
        .volumetric_efficiency
        .points
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), q| {
            (lo.min(q[0]), hi.max(q[0]))
        });
    let (low, high) = steps.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), st| {
        (lo.min(st[5] * 30.0 / PI), hi.max(st[5] * 30.0 / PI))
    });
    if low < 0.99 * slowest || high > 1.01 * fastest {
        eprintln!(
            "vengine transient: note: the speed runs from {low:.0} to {high:.0} rev/min, beyond the fit's map speeds ({slowest} to {fastest}): the mean-value model extrapolates there"
        );
    }
    // the worst cylinder's energy balance over the compared cycles, warned of once
    if let Some((w, k, what)) = run[args.settle_cycles..]
        .iter()
        .enumerate()
        .flat_map(|(w, c)| c.cylinders.iter().enumerate().map(move |(k, s)| (w, k, s)))
        .filter(|(_, _, s)| !s.energy_balance.is_nan())
        .max_by(|a, b| a.2.energy_balance.total_cmp(&b.2.energy_balance))
        .and_then(|(w, k, s)| loose_energy_balance(s, tolerance).map(|what| (w, k, what)))
    {
        eprintln!(
            "vengine transient: warning: cylinder {} in cycle {} of the comparison: {what}",
            k + 1,
            w + 1
        );
    }
    // the mean-value engine over the same time (a free crankshaft's may run past the held
    // window), on the cycle's mean inertia
    let mv_crankshaft = match dynamometer {
        Some(d) => {
            let n = 720;
            let inertia = (0..n)
                .map(|k| {
                    train
                        .reduced_inertia(k as f64 * 4.0 * PI / n as f64)
                        .inertia
                })
                .sum::<f64>()
                / n as f64;
            Some(vengine::analytic::MeanValueCrankshaft {
                inertia,
                load: vengine::analytic::Load::Dynamometer(d),
            })
        }
        None => None,
    };
    let last_time = steps.last().map_or(0.0, |st| st[0]);
    let mv_duration = (window_cycles as f64 * cycle_time).max(((last_time / dt).ceil() + 1.0) * dt);
    // the same ramp in the window's time
    let ramped = |t: f64| match ramp {
        Some((rate, to)) if rate > 0.0 => (args.rpm + rate * t).min(to),
        Some((rate, to)) => (args.rpm + rate * t).max(to),
        None => args.rpm,
    };
    let mv_speed = match (mv_crankshaft, ramp) {
        (Some(c), _) => vengine::analytic::MeanValueSpeed::Free(args.rpm, c),
        (None, Some(_)) => vengine::analytic::MeanValueSpeed::Prescribed(&ramped),
        (None, None) => vengine::analytic::MeanValueSpeed::Held(args.rpm),
    };
    let mean = mv.run_with_speed(
        mv_speed,
        (ambient.pressure, ambient.temperature),
        &|t| if t < args.step_at { before } else { after },
        mv_start,
        mv_duration,
        dt,
        film.map(|(x, tau)| vengine::analytic::MeanValueFuel {
            target_ratio: c.afr,
            wall_fraction: x,
            time_constant: tau,
        }),
    )?;
    if let Some(note) = beyond_mapped_pressures(&fit.volumetric_efficiency.points, &mean) {
        eprintln!("vengine transient: note: {note}");
    }
    // the reduced engine: its tables over the mean-value model's pressures, then its run over
    // the cycle model's cycles, its window's steps beside the cycle model's
    // the tables: the file's, else made now (and written where asked)
    let traced_tables = match (args.traced, traced_file) {
        (None, None) => None,
        (_, Some(t)) => {
            let path = args.traced_from.as_deref().unwrap_or(Path::new(""));
            let p = &t.traces()[0].pressures;
            eprintln!(
                "vengine transient: the reduced engine: {} tables of {} ({:.0} to {:.0} kPa) at {} speeds from {}",
                p.len(),
                match t.traces()[0].index {
                    vengine::analytic::TracesIndex::Instantaneous => "the cylinder's cycle",
                    vengine::analytic::TracesIndex::FiringMean => "the whole engine's cycle",
                },
                p[0] * 1e-3,
                p[p.len() - 1] * 1e-3,
                t.traces().len(),
                path.display()
            );
            Some(t)
        }
        (Some(k), None) => {
            let (lo, hi) = mean.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
                (lo.min(m.manifold_pressure), hi.max(m.manifold_pressure))
            });
            let (lo, hi) = (0.9 * lo, (1.05 * hi).min(ambient.pressure));
            let pressures: Vec<f64> = (0..k)
                .map(|j| lo + (hi - lo) * j as f64 / (k - 1) as f64)
                .collect();
            let made = std::time::Instant::now();
            // each speed's tables, the burn at that speed where it follows the fit's maps
            let tables = traced_rpms
                .iter()
                .map(|&rpm| {
                    let burned = if follows {
                        Some(burn_of(&burn, &gas, rpm).with_context(|| {
                            format!("--traced-rpm-list: the burn at {rpm} rev/min")
                        })?)
                    } else {
                        settings.combustion
                    };
                    let cylinder = vengine::analytic::MotoredSettings {
                        speed: rpm_to_rad_s(rpm),
                        manifold: Reservoir {
                            pressure: hi,
                            temperature: ambient.temperature,
                        },
                        exhaust: settings.exhaust,
                        discharge_coefficient: c.valve_cd,
                        steps_per_cycle,
                        tolerance,
                        combustion: burned,
                        wall_heat: settings.wall_heat,
                    };
                    let failed = |e: vengine::analytic::AnalyticError| {
                        anyhow!("--traced: the tables at {rpm} rev/min: {e}")
                    };
                    let one = vengine::analytic::CycleTraces::from_model(
                        &gas, mechanism, &valves, &cylinder, &pressures, 5,
                    )
                    .map_err(failed)?;
                    if traced_source == TracedSource::Cylinder {
                        return Ok(one);
                    }
                    // the whole engine at K steady throttles over the same span of pressures,
                    // up to the throttle wide open, placed by where one cylinder's tables have
                    // the engine settle
                    let held = vengine::analytic::TracedSettings {
                        manifold_volume,
                        manifold_temperature: ambient.temperature,
                        ambient,
                        gas: &gas,
                        start_pressure: hi,
                    };
                    let cylinders = phases.len();
                    let wide_open = area_of(90.0);
                    let beyond = |p: f64| {
                        p >= ambient.pressure
                            || one
                                .throttle_area_at(p, &held, cylinders)
                                .map_or(true, |a| a > wide_open)
                    };
                    // the highest x in [below, above] found `under` (below is), by bisection
                    let bisect = |mut below: f64, mut above: f64, under: &dyn Fn(f64) -> bool| {
                        for _ in 0..60 {
                            let mid = 0.5 * (below + above);
                            if under(mid) {
                                below = mid;
                            } else {
                                above = mid;
                            }
                        }
                        below
                    };
                    let top = if beyond(hi) {
                        bisect(lo, hi, &|p| !beyond(p))
                    } else {
                        hi
                    };
                    // the points evenly spaced in the throttle's angle between those of
                    // the span's ends (a map's grid: in the pressure, the points crowd the
                    // light loads and leave few where the torque still climbs near the
                    // throttle wide open), each started where one cylinder's tables have it
                    // settle
                    let area_at = |p: f64| one.throttle_area_at(p, &held, cylinders);
                    let (low_area, top_area) =
                        (area_at(lo).map_err(failed)?, area_at(top).map_err(failed)?);
                    let angle_of = |a: f64| bisect(0.0, 90.0, &|deg| area_of(deg) < a);
                    let (first, last) = (angle_of(low_area), angle_of(top_area));
                    let points = (0..k)
                        .map(|j| {
                            let area = match j {
                                0 => low_area,
                                j if j + 1 == k => top_area,
                                j => area_of(first + (last - first) * j as f64 / (k - 1) as f64),
                            };
                            let start = bisect(lo, top, &|p| area_at(p).is_ok_and(|a| a < area));
                            vengine::analytic::SteadyThrottle {
                                throttle_area: area,
                                start_pressure: start,
                            }
                        })
                        .collect::<Vec<_>>();
                    let engine = EngineSettings {
                        speed: rpm_to_rad_s(rpm),
                        crankshaft: None,
                        ramp: None,
                        ..settings
                    };
                    vengine::analytic::CycleTraces::from_engine(
                        &gas,
                        mechanism,
                        &phases,
                        &valves,
                        &engine,
                        Some(&ecu),
                        &points,
                        TRACED_ENGINE_CYCLES,
                    )
                    .map_err(failed)
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let tables = vengine::analytic::SpeedTraces::new(tables)
                .map_err(|e| anyhow!("--traced: the tables: {e}"))?;
            let made = made.elapsed().as_secs_f64();
            let p = &tables.traces()[0].pressures;
            eprintln!(
                "vengine transient: the reduced engine: {k} tables of {} ({:.0} to {:.0} kPa) at {} speed{} made in {:.0} ms",
                match traced_source {
                    TracedSource::Cylinder => "the cylinder's cycle",
                    TracedSource::Engine => "the whole engine's cycle",
                },
                p[0] * 1e-3,
                p[p.len() - 1] * 1e-3,
                traced_rpms.len(),
                if traced_rpms.len() == 1 { "" } else { "s" },
                made * 1e3,
            );
            if let (Some(path), Some(file)) = (&args.traced_tables, traced_tables_out.as_mut()) {
                let mut out = std::io::BufWriter::new(file);
                vengine::traces_file::write(&mut out, &tables, conditions)
                    .and_then(|()| out.flush())
                    .with_context(|| format!("--traced-tables {}: cannot write", path.display()))?;
            }
            Some(tables)
        }
    };
    let traced: Option<(Vec<[f64; 4]>, Vec<vengine::analytic::TracedCycle>)> = match traced_tables {
        None => None,
        Some(tables) => {
            let speed = match (settings.crankshaft, settings.ramp) {
                (Some(d), _) => vengine::analytic::TracedSpeed::Free(omega, d),
                (None, Some(r)) => vengine::analytic::TracedSpeed::Ramp(omega, r),
                (None, None) => vengine::analytic::TracedSpeed::Held(omega),
            };
            let cycles = args.settle_cycles + window_cycles;
            let mut window = Vec::with_capacity(window_cycles * steps_per_cycle);
            let (mut slowest, mut fastest) = (f64::INFINITY, 0.0f64);
            let ran = std::time::Instant::now();
            let run = vengine::analytic::run_traced_engine(
                &tables,
                mechanism,
                &phases,
                &vengine::analytic::TracedSettings {
                    manifold_volume,
                    manifold_temperature: ambient.temperature,
                    ambient,
                    gas: &gas,
                    start_pressure: mv_start,
                },
                &speed,
                &area,
                cycles,
                |st| {
                    (slowest, fastest) = (slowest.min(st.speed), fastest.max(st.speed));
                    if st.cycle >= args.settle_cycles {
                        window.push([
                            st.manifold_pressure,
                            st.gas_torque,
                            st.speed,
                            st.load_torque,
                        ]);
                    }
                },
            )
            .map_err(|e| anyhow!("--traced: {e}"))?;
            let ran = ran.elapsed().as_secs_f64();
            let simulated: f64 = run.iter().map(|r| r.duration).sum();
            eprintln!(
                "vengine transient: the reduced engine: its {cycles} cycles run in {:.2} ms, {:.0} times faster than real time",
                ran * 1e3,
                simulated / ran
            );
            // a speed beyond the tables' (by more than 1%): they extrapolate there
            let speeds = tables.speeds();
            let (first, last) = (speeds[0] * 30.0 / PI, speeds[speeds.len() - 1] * 30.0 / PI);
            let (low, high) = (slowest * 30.0 / PI, fastest * 30.0 / PI);
            if low < 0.99 * first || high > 1.01 * last {
                eprintln!(
                    "vengine transient: note: the reduced engine's speed runs from {low:.0} to {high:.0} rev/min, beyond its tables' speeds ({first:.0} to {last:.0}): it extrapolates there; give them with --traced-rpm-list"
                );
            }
            Some((window, run))
        }
    };
    // the mean-value states at the cycle model's times: the step of that time (the same
    // steps at a held speed), else linear between the two about it
    let mv_at = |time: f64| -> vengine::analytic::MeanValueState {
        let x = (time / dt).clamp(0.0, (mean.len() - 1) as f64);
        let j = x.round();
        if (x - j).abs() < 1e-6 {
            return mean[j as usize];
        }
        let (k, f) = (x.floor() as usize, x - x.floor());
        let (a, b) = (&mean[k], &mean[(k + 1).min(mean.len() - 1)]);
        let lerp = |u: f64, v: f64| u + f * (v - u);
        vengine::analytic::MeanValueState {
            time,
            manifold_pressure: lerp(a.manifold_pressure, b.manifold_pressure),
            throttle_flow: lerp(a.throttle_flow, b.throttle_flow),
            cylinder_flow: lerp(a.cylinder_flow, b.cylinder_flow),
            torque: lerp(a.torque, b.torque),
            film: lerp(a.film, b.film),
            fuel_flow: lerp(a.fuel_flow, b.fuel_flow),
            speed_rpm: lerp(a.speed_rpm, b.speed_rpm),
            load_torque: lerp(a.load_torque, b.load_torque),
        }
    };
    let free = args.free_crankshaft;
    // the speed varies: its columns and panel
    let moving = free || ramp.is_some();
    let angle_of = |a: f64| if a == before { args.from } else { args.to };
    let spec = || {
        let with_traced = |columns: &[&'static str], traced_column: &'static str| {
            let mut c = columns.to_vec();
            if traced.is_some() {
                c.push(traced_column);
            }
            c
        };
        let mut panels = if args.summary {
            vec![
                Panel::new(
                    "MAP (bar)",
                    &with_traced(&["map_pa", "map_pa_mean_value"], "map_pa_traced"),
                )
                .scaled(1e-5),
                Panel::new(
                    "air per cycle (mg)",
                    &with_traced(
                        &["air_mass_kg", "air_mass_kg_mean_value"],
                        "air_mass_kg_traced",
                    ),
                )
                .scaled(1e6),
                Panel::new(
                    "torque (N·m)",
                    &with_traced(&["torque_nm", "torque_nm_mean_value"], "torque_nm_traced"),
                ),
            ]
        } else {
            vec![
                Panel::new(
                    "MAP (bar)",
                    &with_traced(&["map_pa", "map_pa_mean_value"], "map_pa_traced"),
                )
                .scaled(1e-5),
                Panel::new(
                    "torque (N·m)",
                    &with_traced(
                        &["gas_torque_nm", "inertia_torque_nm", "torque_nm_mean_value"],
                        "gas_torque_nm_traced",
                    ),
                ),
            ]
        };
        if moving {
            panels.push(Panel::new(
                "speed (rev/min)",
                &with_traced(&["speed_rpm", "speed_rpm_mean_value"], "speed_rpm_traced"),
            ));
        }
        if exhaust_volume.is_some() {
            panels.push(Panel::new("exhaust (bar)", &["exhaust_pa"]).scaled(1e-5));
        }
        PlotSpec {
            title: format!(
                "{}: throttle {}° → {}° at {} rev/min{}",
                file.name,
                args.from,
                args.to,
                args.rpm,
                match (free, ramp) {
                    (true, _) => ", crankshaft free".to_string(),
                    (false, Some((rate, to))) => format!(", ramped to {to} at {rate} rev/min/s"),
                    _ => String::new(),
                }
            ),
            x_column: "time_s".into(),
            x_label: "time (s)".into(),
            panels,
        }
    };
    let to_rpm = 30.0 / PI;
    let knock = combustion.knock.is_some();
    let code = with_output_plotted(&args.common, &args.plot, spec, |out| {
        if args.summary {
            write!(out, "cycle,time_s,throttle_deg,map_pa,map_pa_mean_value,air_mass_kg,air_mass_kg_mean_value,torque_nm,torque_nm_mean_value,exhaust_temperature_k")?;
            if traced.is_some() {
                write!(out, ",map_pa_traced,air_mass_kg_traced,torque_nm_traced")?;
            }
            if film.is_some() {
                write!(out, ",lambda,lambda_mean_value")?;
            }
            if crankcase.is_some() {
                write!(out, ",blow_by_kg,breather_kg")?;
            }
            if moving {
                write!(out, ",speed_rpm,speed_rpm_mean_value")?;
                if traced.is_some() {
                    write!(out, ",speed_rpm_traced")?;
                }
            }
            if exhaust_volume.is_some() {
                write!(out, ",exhaust_pa")?;
            }
            if knock {
                write!(out, ",knock_integral_max")?;
            }
            // what the cycle model's integrator did over the cycle
            write!(out, ",sub_steps,rejected_sub_steps,evaluations")?;
            writeln!(out)?;
            for (w, c) in run[args.settle_cycles..].iter().enumerate() {
                // the cycle's window in the mean-value model's steps: the cycle model's times
                // (at a held speed exactly its steps)
                let start = if w == 0 {
                    steps[0][0] - (steps[1][0] - steps[0][0])
                } else {
                    steps[w * steps_per_cycle - 1][0]
                };
                let end = steps[(w + 1) * steps_per_cycle - 1][0];
                // (the mean-value run ends a step or more past the cycle model's last; the
                // window keeps at least one step whatever the rounding)
                let j0 = ((start / dt).round().max(0.0) as usize).min(mean.len().saturating_sub(2));
                let j1 = ((end / dt).round() as usize)
                    .max(j0 + 1)
                    .min(mean.len() - 1);
                let mv_steps = &mean[j0 + 1..=j1];
                let n = mv_steps.len() as f64;
                let mv_map = mv_steps.iter().map(|s| s.manifold_pressure).sum::<f64>() / n;
                // ∫ṁ_cyl dt over the cycle, trapezoidal
                let mv_air = (j0..j1)
                    .map(|j| 0.5 * (mean[j].cylinder_flow + mean[j + 1].cylinder_flow) * dt)
                    .sum::<f64>();
                let mv_torque = mv_steps.iter().map(|s| s.torque).sum::<f64>() / n;
                let air: f64 = c.cylinders.iter().map(|s| s.inducted_mass).sum();
                let mean_piston_speed =
                    mechanism.stroke() * if moving { c.mean_speed() } else { omega } / PI;
                let torque: f64 = c
                    .cylinders
                    .iter()
                    .map(|s| {
                        let fmep = fit.chen_flynn.map_or(0.0, |k| {
                            chen_flynn_fmep(k, s.peak_pressure, mean_piston_speed)
                        });
                        (s.imep_net - fmep) * swept / (4.0 * PI)
                    })
                    .sum();
                let last = steps[(w + 1) * steps_per_cycle - 1];
                let mut row = vec![
                    (w + 1) as f64,
                    last[0],
                    angle_of(last[1]),
                    c.manifold_pressure,
                    mv_map,
                    air,
                    mv_air,
                    torque,
                    mv_torque,
                    // the cycle model's cylinders' exhausted gas together
                    c.exhaust_temperature,
                ];
                if let Some((_, cycles)) = &traced {
                    // brake where the fit has friction: a free crankshaft's, its own over the
                    // cycle; else Chen–Flynn, linear in the peak pressure, so the cylinders'
                    // mean peak gives their summed FMEP, at the cycle's mean speed
                    let braked = |r: &vengine::analytic::TracedCycle| {
                        if free {
                            return r.torque - r.friction_torque;
                        }
                        let fmep = fit.chen_flynn.map_or(0.0, |k| {
                            chen_flynn_fmep(
                                k,
                                r.peak_pressure,
                                mechanism.stroke() * r.mean_speed() / PI,
                            )
                        });
                        r.torque - phases.len() as f64 * fmep * swept / (4.0 * PI)
                    };
                    let r = cycles.get(args.settle_cycles + w);
                    row.extend(r.map_or([f64::NAN; 3], |r| {
                        [
                            r.manifold_pressure,
                            r.inducted_mass * phases.len() as f64,
                            braked(r),
                        ]
                    }));
                }
                if film.is_some() {
                    // the cycle's events, and the mean-value flows' ratio over the cycle
                    let lambda = c.cylinders.iter().map(|s| s.lambda).sum::<f64>()
                        / c.cylinders.len() as f64;
                    let mv_fuel = (j0..j1)
                        .map(|j| 0.5 * (mean[j].fuel_flow + mean[j + 1].fuel_flow) * dt)
                        .sum::<f64>();
                    row.extend([lambda, mv_air / (mv_fuel * stoichiometric)]);
                }
                if crankcase.is_some() {
                    let blown: f64 = c.cylinders.iter().map(|s| s.blow_by_mass).sum();
                    row.extend([blown, c.breather_mass]);
                }
                if moving {
                    let mv_speed = mv_steps.iter().map(|s| s.speed_rpm).sum::<f64>() / n;
                    row.extend([c.mean_speed() * to_rpm, mv_speed]);
                    // the reduced engine's after the other models'
                    if let Some((_, cycles)) = &traced {
                        row.push(
                            cycles
                                .get(args.settle_cycles + w)
                                .map_or(f64::NAN, |r| r.mean_speed() * to_rpm),
                        );
                    }
                }
                if exhaust_volume.is_some() {
                    row.push(c.exhaust_pressure);
                }
                if knock {
                    // the most knocking cylinder's window closed in the cycle (NaN: none)
                    row.push(
                        c.cylinders
                            .iter()
                            .map(|s| s.knock_integral)
                            .filter(|k| !k.is_nan())
                            .fold(f64::NAN, f64::max),
                    );
                }
                let solver = c.solver;
                row.extend([
                    solver.sub_steps as f64,
                    solver.rejected_sub_steps as f64,
                    solver.evaluations as f64,
                ]);
                tables::write_row(out, &row)?;
            }
        } else {
            write!(out, "time_s,throttle_deg,map_pa,map_pa_mean_value,gas_torque_nm,air_flow_kg_s_mean_value,torque_nm_mean_value,inertia_torque_nm")?;
            if traced.is_some() {
                write!(out, ",map_pa_traced,gas_torque_nm_traced")?;
            }
            if crankcase.is_some() {
                write!(out, ",crankcase_pa")?;
            }
            if moving {
                write!(out, ",speed_rpm,speed_rpm_mean_value")?;
            }
            if free {
                write!(out, ",dyno_torque_nm,dyno_torque_nm_mean_value")?;
            }
            // the reduced engine's speed and dynamometer after the other models' (the plots'
            // colours follow the columns: the cycle model's first, the reduced engine's last)
            if traced.is_some() && moving {
                write!(out, ",speed_rpm_traced")?;
            }
            if traced.is_some() && free {
                write!(out, ",dyno_torque_nm_traced")?;
            }
            if exhaust_volume.is_some() {
                write!(out, ",exhaust_pa")?;
            }
            writeln!(out)?;
            for (j, st) in steps.iter().enumerate() {
                let m = mv_at(st[0]);
                let mut row = vec![
                    st[0],
                    angle_of(st[1]),
                    st[2],
                    m.manifold_pressure,
                    st[3],
                    m.cylinder_flow,
                    m.torque,
                    train.inertia_torque(st[7], st[5], st[8]),
                ];
                // the reduced engine's at the same step of the same grid
                let w = traced
                    .as_ref()
                    .map(|(window, _)| window.get(j).copied().unwrap_or([f64::NAN; 4]));
                if let Some(w) = w {
                    row.extend([w[0], w[1]]);
                }
                if crankcase.is_some() {
                    row.push(st[4]);
                }
                if moving {
                    row.extend([st[5] * to_rpm, m.speed_rpm]);
                }
                if free {
                    row.extend([st[6], m.load_torque]);
                }
                if let (Some(w), true) = (w, moving) {
                    row.push(w[2] * to_rpm);
                }
                if let (Some(w), true) = (w, free) {
                    row.push(w[3]);
                }
                if exhaust_volume.is_some() {
                    row.push(st[9]);
                }
                tables::write_row(out, &row)?;
            }
        }
        Ok(())
    })?;
    if let (Some(sink), Some(scene)) = (&sink, &scene) {
        let run_steps: Vec<vengine::review::EngineRunStep> = steps
            .iter()
            .zip(frames)
            .enumerate()
            .map(|(j, (st, (engine_angle, pressures)))| {
                let m = mv_at(st[0]);
                // the reduced engine's at the same step of the same grid
                let reduced = match traced.as_ref().and_then(|(window, _)| window.get(j)) {
                    Some(w) => [w[0], w[1], w[2] * to_rpm],
                    None => [f64::NAN; 3],
                };
                vengine::review::EngineRunStep {
                    time: st[0],
                    engine_angle,
                    omega: st[5],
                    alpha: st[8],
                    pressures,
                    manifold_pressure: st[2],
                    mean_value_manifold_pressure: m.manifold_pressure,
                    gas_torque: st[3],
                    mean_value_torque: m.torque,
                    load_torque: st[6],
                    mean_value_speed_rpm: m.speed_rpm,
                    exhaust_pressure: if exhaust_volume.is_some() {
                        st[9]
                    } else {
                        f64::NAN
                    },
                    reduced,
                }
            })
            .collect();
        let rec = open_recording(
            &format!("{} transient", file.name),
            sink,
            scene,
            &vengine::review::ENGINE_RUN_VIEWS,
        )?;
        vengine::review::log_engine_run(&rec, scene, &run_steps)?;
    }
    Ok(code)
}

/// The MBT search's range of burn starts before TDC (rad), in `cycle --mbt` and `map`.
const MBT_SEARCH: (f64, f64) = (0.0, 60.0 * std::f64::consts::PI / 180.0);

/// What `map` warns of as a point that did not settle: a last cycle's inducted mass more than
/// this far (relative) from the one before's. The built-in engine's points settle to 1e-6 or
/// less in the default 5 cycles.
const MAP_CONVERGENCE: f64 = 1e-3;

/// How far a cycle's energy balance ([`vengine::analytic::CycleSummary::energy_balance`]) may
/// be, in multiples of the integrator's tolerance, before a command warns of it: the bound the
/// tests hold every engine to. The tolerance bounds each sub-step's local error; on an extreme
/// valve schedule (flow reversing through a valve open at odd places) the cycle's balance can
/// go past it, and a tighter tolerance shrinks it about in proportion (one fuzzed engine stays
/// 12–15 times its tolerance from 1e-3 to 1e-8).
const ENERGY_BALANCE_TOLERANCES: f64 = 5.0;

/// The warning (without its prefix) for a cycle whose energy balance is more than
/// [`ENERGY_BALANCE_TOLERANCES`] times the tolerance `tolerance`: its figures carry an
/// integration error larger than the tolerance suggests; `None` otherwise.
fn loose_energy_balance(c: &vengine::analytic::CycleSummary, tolerance: f64) -> Option<String> {
    (c.energy_balance > ENERGY_BALANCE_TOLERANCES * tolerance).then(|| {
        format!(
            "the cycle's energy balance is out by {:.1e} of its largest m·c_v·T, more than {ENERGY_BALANCE_TOLERANCES}× the tolerance {tolerance:e}: the integration error is large for this engine here; a tighter --tolerance gives figures nearer the converged ones",
            c.energy_balance
        )
    })
}

/// Whether an MBT search, which ends within 0.05° of the best, ended at its earliest bound:
/// the best spark then lies earlier than the search can go.
fn at_mbt_search_limit(burn_start_before_tdc: f64) -> bool {
    burn_start_before_tdc > MBT_SEARCH.1 - 0.1f64.to_radians()
}

/// The warning (without its prefix) for a knock-limited spark (`--octane`) pulled back to the
/// search's latest, TDC: where its cycle still knocks (a knock integral of 1 or more), or,
/// with a knock margin `margin` (rad), where the spark was held there because the margin
/// earlier knocks; `None` otherwise.
fn knocking_at_search_limit(
    burn_start_before_tdc: f64,
    knock_integral: f64,
    margin: f64,
) -> Option<String> {
    if burn_start_before_tdc > MBT_SEARCH.0 {
        return None;
    }
    let latest = MBT_SEARCH.0.to_degrees();
    if knock_integral >= 1.0 {
        Some(format!(
            "the engine knocks even at the latest spark searched (the burn starting {latest:.0}° before TDC): knock integral {knock_integral:.3}"
        ))
    } else {
        (margin > 0.0).then(|| {
            format!(
                "the spark is held at the latest searched (the burn starting {latest:.0}° before TDC), short of the {:.1}° knock margin: knock integral {knock_integral:.3} there",
                margin.to_degrees()
            )
        })
    }
}

/// The warning (without its prefix) for a cycle whose knock onset came before its burn
/// started ([`vengine::analytic::CycleSummary::knock_before_burn`]): the charge autoigniting
/// in compression, which the spark cannot hold back; `None` otherwise.
fn autoignition_before_burn(c: &vengine::analytic::CycleSummary) -> Option<String> {
    c.knock_before_burn.then(|| {
        format!(
            "the charge autoignites before its burn starts (knock integral 1 at {:.1}° of the cycle, 0 = firing TDC): compression autoignition, which retarding the spark does not prevent",
            c.knock_onset_angle.to_degrees()
        )
    })
}

/// A cycle's burn as the tables report it, `[ignition_delay_deg, burn_deg]`: the scaled ones
/// with `--flame-speed` (`scaled`); without it the library folds the delay into the burn's
/// start, so the delay is the one given (`given_delay_deg`); NaN both where nothing burned.
fn reported_burn(
    c: &vengine::analytic::CycleSummary,
    scaled: bool,
    given_delay_deg: f64,
) -> [f64; 2] {
    let delay = if scaled || c.burn_duration.is_nan() {
        c.ignition_delay.to_degrees()
    } else {
        given_delay_deg
    };
    [delay, c.burn_duration.to_degrees()]
}

/// The combustion the flags describe, burning in `gas`: its burned gas is the fuel's products
/// at the mixture's λ for NASA properties, the fresh gas itself for the constant and thesis
/// models (which have no species).
fn burn_of(
    args: &BurnArgs,
    gas: &vengine::analytic::GasModel,
    rpm: f64,
) -> anyhow::Result<vengine::analytic::Combustion> {
    use vengine::analytic::{
        stoichiometric_air_fuel_ratio, Combustion, FlameMixture, FlameSpeedScaling, Fuel, GasModel,
    };
    if !(args.spark.is_finite() && (-90.0..=180.0).contains(&args.spark)) {
        bail!(
            "--spark-deg {}: must be from -90 (after TDC) to 180 degrees before TDC",
            args.spark
        );
    }
    if !(args.burn.is_finite() && args.burn > 0.0 && args.burn <= 360.0) {
        bail!("--burn-deg {}: must be in (0, 360] degrees", args.burn);
    }
    // the burn starts an ignition delay after the spark
    let (duration, delay) = args.at(rpm)?;
    if !(args.wiebe_a.is_finite() && args.wiebe_a > 0.0 && args.wiebe_a <= 50.0) {
        bail!("--wiebe-a {}: must be in (0, 50]", args.wiebe_a);
    }
    if !(args.wiebe_m.is_finite() && (0.0..=10.0).contains(&args.wiebe_m)) {
        bail!("--wiebe-m {}: must be in [0, 10]", args.wiebe_m);
    }
    if !(args.afr.is_finite() && args.afr >= 1.0 && args.afr <= 100.0) {
        bail!(
            "--afr {}: must be an air-fuel mass ratio in [1, 100]",
            args.afr
        );
    }
    if !(args.lhv.is_finite() && args.lhv > 0.0 && args.lhv <= 200.0) {
        bail!("--lhv-mj-kg {}: must be in (0, 200] MJ/kg", args.lhv);
    }
    if !(args.fuel_hc.is_finite() && args.fuel_hc > 0.0 && args.fuel_hc <= 4.0) {
        bail!(
            "--fuel-hc {}: must be a hydrogen/carbon ratio in (0, 4]",
            args.fuel_hc
        );
    }
    let products = match gas {
        GasModel::Nasa(_) => {
            let stoichiometric = stoichiometric_air_fuel_ratio(args.fuel_hc);
            let lambda = args.afr / stoichiometric;
            GasModel::burned_gas(args.fuel_hc, lambda).map_err(|_| {
                anyhow!(
                    "--afr {}: λ = {lambda:.3} (stoichiometric {stoichiometric:.2} for H/C {}); \
                     the burned gas is modelled for λ in [0.5, 10]",
                    args.afr,
                    args.fuel_hc
                )
            })?
        }
        _ => *gas,
    };
    let flame_speed = match args.flame_speed {
        None => None,
        Some(fuel) => {
            if args.delay_map.is_some() {
                bail!("--flame-speed scales one reference delay: give --ignition-delay-deg, not --delay-map");
            }
            let reference = match args.flame_reference.as_deref() {
                None => FlameSpeedScaling::FULL_LOAD,
                Some(v @ &[pressure, temperature, diluent_fraction]) => {
                    let given = FlameMixture {
                        pressure,
                        temperature,
                        diluent_fraction,
                        equivalence_ratio: 1.0,
                    };
                    // the reference must itself burn (the built-in one does); the run's
                    // mixtures are checked at each event
                    vengine::analytic::laminar_flame_speed(&fuel.coefficients(), &given)
                        .map_err(|e| anyhow!("--flame-reference {v:?}: {e}"))?;
                    given
                }
                Some(v) => bail!(
                    "--flame-reference {v:?}: needs three values, pressure (Pa), temperature (K) and burned-gas fraction"
                ),
            };
            let scaling = FlameSpeedScaling {
                fuel: fuel.coefficients(),
                reference,
                ignition_delay: delay.to_radians(),
                equivalence_ratio: stoichiometric_air_fuel_ratio(args.fuel_hc) / args.afr,
            };
            Some(scaling)
        }
    };
    Ok(Combustion {
        start: (720.0 - (args.spark - delay))
            .rem_euclid(720.0)
            .to_radians(),
        duration: duration.to_radians(),
        wiebe_a: args.wiebe_a,
        wiebe_m: args.wiebe_m,
        fuel: Fuel::AirFuelRatio {
            ratio: args.afr,
            lower_heating_value: args.lhv * 1e6,
        },
        products,
        flame_speed,
        knock: args.knock()?,
    })
}

fn motored(
    args: MotoredArgs,
    burn: Option<&BurnArgs>,
    mbt: bool,
    knock_borderline: bool,
) -> anyhow::Result<ExitCode> {
    use vengine::analytic::{motored_cycles, GasModel, MotoredSettings, Reservoir};
    let command = if burn.is_some() { "cycle" } else { "motored" };
    // the plot's file is refused before the cycles are run, not after them
    if let Some(path) = &args.plot.plot {
        vengine::plot::check_path(path)?;
    }
    let omega = check_rpm(args.rpm)?;
    if !(args.rpm > 0.0 && args.rpm <= 30_000.0) {
        bail!("--rpm {}: must be in (0, 30000] rev/min", args.rpm);
    }
    for (flag, v, lo, hi) in [
        ("--map-pa", args.map, 0.0, 1e7),
        ("--exhaust-pa", args.exhaust, 0.0, 1e7),
        ("--manifold-k", args.manifold_temperature, 0.0, 3000.0),
        ("--exhaust-k", args.exhaust_temperature, 0.0, 3000.0),
    ] {
        if !(v.is_finite() && v > lo && v <= hi) {
            bail!("{flag} {v}: must be in ({lo}, {hi}]");
        }
    }
    if !(args.discharge_coefficient > 0.0 && args.discharge_coefficient <= 1.0) {
        bail!(
            "--discharge-coefficient {}: must be in (0, 1]",
            args.discharge_coefficient
        );
    }
    if let Some(t) = args.wall_temperature {
        if !(t.is_finite() && t > 0.0 && t <= 3000.0) {
            bail!("--wall-k {t}: must be a wall temperature in (0, 3000] K");
        }
    }
    if !(args.crankcase.is_finite() && args.crankcase >= 0.0 && args.crankcase <= 1e7) {
        bail!("--crankcase-pa {}: must be in [0, 1e7] Pa", args.crankcase);
    }
    if let Some(c) = &args.chen_flynn {
        if c.len() != 4 || c.iter().any(|v| !v.is_finite() || *v < 0.0) {
            bail!("--chen-flynn {c:?}: needs four finite coefficients A,B,C,D, none negative");
        }
    }
    if !(1..=10_000).contains(&args.cycles) {
        bail!("--cycles {}: must be from 1 to 10000", args.cycles);
    }
    check_integration(args.steps_per_cycle, args.tolerance.tolerance)?;
    let file = load_engine(&args.common)?;
    if file.strokes != vengine::analytic::Strokes::Four {
        bail!(
            "{}: {command} needs a four-stroke engine (its valves open once per 720° cycle)",
            file.source
        );
    }
    let mechanism = vengine::analytic::Mechanism::new(file.geometry(command)?)?;
    let valves: Box<dyn vengine::analytic::sies::Valvetrain> = if args.valves_shut {
        Box::new(ShutValves)
    } else {
        Box::new(vengine::valvetrain::valvetrain(&file, command).map_err(|e| anyhow!(e))?)
    };
    let valves = valves.as_ref();
    let gas = match args.properties {
        Properties::Constant => GasModel::constant_air(),
        Properties::Thesis => GasModel::Thesis,
        Properties::Nasa => GasModel::nasa_air(),
    };
    let combustion = burn.map(|b| burn_of(b, &gas, args.rpm)).transpose()?;
    let delay = match burn {
        Some(b) => b.at(args.rpm)?.1,
        None => 0.0,
    };
    let settings = MotoredSettings {
        speed: omega,
        manifold: Reservoir {
            pressure: args.map,
            temperature: args.manifold_temperature,
        },
        exhaust: Reservoir {
            pressure: args.exhaust,
            temperature: args.exhaust_temperature,
        },
        discharge_coefficient: args.discharge_coefficient,
        steps_per_cycle: args.steps_per_cycle,
        tolerance: args.tolerance.tolerance,
        combustion,
        wall_heat: args
            .wall_temperature
            .map(|wall_temperature| vengine::analytic::WallHeat { wall_temperature }),
    };
    let mut settings = settings;
    if mbt {
        // with a knock model, MBT and the knock-limited spark where MBT knocks
        let knock = settings.combustion.is_some_and(|c| c.knock.is_some());
        if knock && args.cycles < 2 {
            bail!(
                "--cycles {}: --mbt with --octane needs at least 2 (a cycle's knock window opens in the one before)",
                args.cycles
            );
        }
        let limited = if knock {
            Some(vengine::analytic::knock_limited_spark(
                &gas,
                &mechanism,
                valves,
                &settings,
                args.cycles,
                MBT_SEARCH,
            )?)
        } else {
            None
        };
        let (spark, imep) = match &limited {
            Some(l) => (l.mbt_before_tdc, l.mbt_cycle.imep_net),
            None => vengine::analytic::mbt_spark(
                &gas,
                &mechanism,
                valves,
                &settings,
                args.cycles,
                MBT_SEARCH,
            )?,
        };
        // the search moves the start of the burn; the spark is an ignition delay before it
        eprintln!(
            "vengine {command}: MBT spark {:.1}° before TDC (net IMEP {:.0} Pa)",
            spark.to_degrees() + delay,
            imep
        );
        if at_mbt_search_limit(spark) {
            eprintln!(
                "vengine {command}: warning: the best spark is at the search's limit (the burn starting {:.0}° before TDC); the true MBT lies earlier",
                MBT_SEARCH.1.to_degrees()
            );
        }
        let mut chosen = spark;
        if let Some(l) = limited {
            chosen = l.spark_before_tdc;
            let margin = settings
                .combustion
                .and_then(|c| c.knock)
                .map_or(0.0, |k| k.spark_margin);
            if chosen < spark {
                let within = if margin > 0.0 {
                    format!(" or within {:.1}° of knocking", margin.to_degrees())
                } else {
                    String::new()
                };
                eprintln!(
                    "vengine {command}: MBT knocks{within} (knock integral {:.3}): knock-limited spark {:.1}° before TDC (net IMEP {:.0} Pa)",
                    l.mbt_cycle.knock_integral,
                    chosen.to_degrees() + delay,
                    l.cycle.imep_net
                );
            }
            if let Some(what) = knocking_at_search_limit(chosen, l.cycle.knock_integral, margin) {
                eprintln!("vengine {command}: warning: {what}");
            }
        }
        settings.combustion = settings.combustion.map(|c| c.started_before_tdc(chosen));
    }
    let last = args.cycles - 1;
    let mut steps = Vec::new();
    let summaries = motored_cycles(&gas, &mechanism, valves, &settings, args.cycles, |s| {
        if s.cycle == last {
            steps.push(*s);
        }
    })
    .map_err(cycle_error)?;
    let (lo, hi) = gas.valid_range();
    let hottest = steps.iter().map(|s| s.temperature).fold(0.0, f64::max);
    if !gas.in_range(hottest) {
        eprintln!(
            "vengine {command}: warning: the gas reaches {hottest:.0} K, outside the {:?} properties' valid range {lo:.0}–{hi:.0} K",
            args.properties
        );
    }
    if knock_borderline {
        let model = settings
            .combustion
            .and_then(|c| c.knock)
            .expect("--knock-borderline requires --octane");
        let (last, spark) = (
            summaries.last().expect("at least one cycle"),
            burn.map_or(f64::NAN, |b| b.spark),
        );
        let integral = last.knock_integral;
        if !(integral.is_finite() && integral > 0.0) {
            bail!(
                "--knock-borderline: the last cycle has no knock integral ({integral}): its window opens at the intake's closing in the cycle before, so give --cycles 2 or more"
            );
        }
        // I ∝ 1/A: the A that makes this integral 1
        let a_ms = model.prefactor * integral * 1e3;
        eprintln!(
            "vengine {command}: knock borderline: A = {a_ms} ms (B = {} K) makes the {spark}° spark the borderline here (knock integral {integral:.6} with A = {} ms); run with --knock-constants {a_ms},{}",
            model.activation_temperature,
            model.prefactor * 1e3,
            model.activation_temperature,
        );
    }
    if let Some(what) = summaries.last().and_then(autoignition_before_burn) {
        eprintln!("vengine {command}: warning: {what}");
    }
    if let Some(what) = summaries
        .last()
        .and_then(|c| loose_energy_balance(c, settings.tolerance))
    {
        eprintln!("vengine {command}: warning: {what}");
    }
    if let Some(c) = summaries.last().filter(|c| c.inducted_mass < 0.0) {
        eprintln!(
            "vengine {command}: warning: the cylinder pushes more back out through the intake than it draws ({:.3e} kg a cycle net, volumetric efficiency {:.3}): the exhaust side feeds it{}",
            c.inducted_mass,
            c.volumetric_efficiency,
            if settings.combustion.is_some() {
                ", and with no fresh charge taken in nothing burns"
            } else {
                ""
            }
        );
    }
    if let Some(c) = summaries.last() {
        eprintln!(
            "vengine {command}: {}: cycle {} of {}: volumetric efficiency {:.4}, IMEP net {:.0} Pa, gross {:.0} Pa, PMEP {:.0} Pa, peak {:.0} Pa at {:.1}°; cycle-to-cycle inducted-mass change {:.2e}",
            file.name,
            c.cycle + 1,
            args.cycles,
            c.volumetric_efficiency,
            c.imep_net,
            c.imep_gross,
            c.pmep,
            c.peak_pressure,
            c.peak_pressure_angle.to_degrees(),
            if summaries.len() > 1 {
                let before = summaries[summaries.len() - 2].inducted_mass;
                ((c.inducted_mass - before) / c.inducted_mass).abs()
            } else {
                f64::NAN
            }
        );
    }
    let friction: Option<[f64; 4]> = args.chen_flynn.as_ref().map(|c| [c[0], c[1], c[2], c[3]]);
    let mean_piston_speed = mechanism.stroke() * omega / std::f64::consts::PI;
    let displacement = mechanism.swept_volume() * file.cylinder_count() as f64;
    let title_word = if combustion.is_some() {
        "Fired"
    } else {
        "Motored"
    };
    let spec = || {
        if args.summary {
            PlotSpec {
                title: format!("{} {}: cycle to cycle", title_word, file.name),
                x_column: "cycle".into(),
                x_label: "cycle".into(),
                panels: vec![
                    Panel::new("volumetric efficiency", &["volumetric_efficiency"]),
                    Panel::new("mean effective pressure (bar)", &["imep_*", "pmep_pa"])
                        .scaled(1e-5),
                ],
            }
        } else {
            PlotSpec {
                title: format!(
                    "{} {} at {} rpm, MAP {:.2} bar",
                    title_word,
                    file.name,
                    args.rpm,
                    args.map * 1e-5
                ),
                x_column: "cycle_deg".into(),
                x_label: "cycle angle (°, 0 = firing TDC)".into(),
                panels: vec![
                    Panel::new("cylinder pressure (bar)", &["pressure_pa"]).scaled(1e-5),
                    Panel::new("gas temperature (K)", &["temperature_k"]),
                    Panel::new("flow in (g/s)", &["intake_flow_kg_s", "exhaust_flow_kg_s"])
                        .scaled(1e3),
                ],
            }
        }
    };
    let scaled = combustion.is_some_and(|c| c.flame_speed.is_some());
    let knock = combustion.is_some_and(|c| c.knock.is_some());
    with_output_plotted(&args.common, &args.plot, spec, |out| {
        if args.summary {
            write!(out, "cycle,inducted_mass_kg,exhausted_mass_kg,trapped_mass_kg,volumetric_efficiency,imep_net_pa,imep_gross_pa,pmep_pa,peak_pressure_pa,peak_pressure_deg,mass_balance,energy_balance,fuel_mass_kg,heat_released_j,wall_heat_j,residual_fraction")?;
            if friction.is_some() {
                write!(out, ",fmep_pa,bmep_pa,brake_torque_nm")?;
            }
            write!(out, ",ignition_delay_deg,burn_deg,exhaust_temperature_k")?;
            if knock {
                write!(out, ",knock_integral,knock_onset_deg")?;
            }
            writeln!(out)?;
            for c in &summaries {
                let mut row = vec![
                    (c.cycle + 1) as f64,
                    c.inducted_mass,
                    c.exhausted_mass,
                    c.trapped_mass,
                    c.volumetric_efficiency,
                    c.imep_net,
                    c.imep_gross,
                    c.pmep,
                    c.peak_pressure,
                    c.peak_pressure_angle.to_degrees(),
                    c.mass_balance,
                    c.energy_balance,
                    c.fuel_mass,
                    c.heat_released,
                    c.wall_heat,
                    c.residual_fraction,
                ];
                if let Some(coefficients) = friction {
                    let fmep = vengine::analytic::chen_flynn_fmep(
                        coefficients,
                        c.peak_pressure,
                        mean_piston_speed,
                    );
                    let bmep = c.imep_net - fmep;
                    row.extend([
                        fmep,
                        bmep,
                        bmep * displacement / (4.0 * std::f64::consts::PI),
                    ]);
                }
                row.extend(reported_burn(c, scaled, delay));
                row.push(c.exhaust_temperature);
                if knock {
                    row.extend([c.knock_integral, c.knock_onset_angle.to_degrees()]);
                }
                tables::write_row(out, &row)?;
            }
        } else {
            writeln!(out, "cycle_deg,volume_m3,pressure_pa,temperature_k,mass_kg,intake_flow_kg_s,exhaust_flow_kg_s,gas_torque_nm,burned_fraction")?;
            let per_step = 720.0 / args.steps_per_cycle as f64;
            let piston_area = mechanism.piston_area();
            for (k, s) in steps.iter().enumerate() {
                // the step's end, 720° for the last rather than its reduced 0°
                let angle = (k + 1) as f64 * per_step;
                // the gas force on the piston (against the crankcase pressure, Eq. 4.35) times
                // the piston's travel per radian of crank: the cylinder's gas torque
                let ratio = mechanism
                    .evaluate(angle.to_radians(), 1.0, 0.0)
                    .piston_velocity;
                let torque = (s.pressure - args.crankcase) * piston_area * ratio;
                tables::write_row(
                    out,
                    &[
                        angle,
                        s.volume,
                        s.pressure,
                        s.temperature,
                        s.mass,
                        s.intake_flow,
                        s.exhaust_flow,
                        torque,
                        s.burned_fraction,
                    ],
                )?;
            }
        }
        Ok(())
    })
}

fn otto(args: OttoArgs) -> anyhow::Result<ExitCode> {
    use vengine::analytic::{otto_cycle, GasModel};
    for (flag, v, ok, range) in [
        (
            "--compression-ratio",
            args.compression_ratio,
            args.compression_ratio > 1.0 && args.compression_ratio <= 1000.0,
            "a compression ratio in (1, 1000]",
        ),
        (
            "--t1-k",
            args.t1,
            args.t1 > 0.0 && args.t1 <= 6000.0,
            "a temperature in (0, 6000] K",
        ),
        (
            "--p1-pa",
            args.p1,
            args.p1 > 0.0 && args.p1 <= 1e9,
            "a pressure in (0, 1e9] Pa",
        ),
        (
            "--heat-kj-kg",
            args.heat,
            args.heat > 0.0 && args.heat <= 1e5,
            "a heat addition in (0, 1e5] kJ/kg",
        ),
    ] {
        if !(v.is_finite() && ok) {
            bail!("{flag} {v}: must be {range}");
        }
    }
    let gas = match args.properties {
        Properties::Constant => GasModel::constant_air(),
        Properties::Thesis => GasModel::Thesis,
        Properties::Nasa => GasModel::nasa_air(),
    };
    let heat = args.heat * 1e3;
    let cycle = otto_cycle(&gas, args.compression_ratio, args.t1, args.p1, heat);
    let hottest = cycle.states[2].temperature;
    let (lo, hi) = gas.valid_range();
    if !gas.in_range(args.t1) || !gas.in_range(hottest) {
        eprintln!(
            "vengine otto: warning: the cycle spans {:.0}–{:.0} K, outside the {:?} properties' valid range {:.0}–{:.0} K",
            args.t1, hottest, args.properties, lo, hi
        );
    }
    let common = output_of(&args.output);
    if args.plot.plot.is_some() && !(args.sweep || args.pv) {
        bail!("--plot needs --sweep (efficiency against r) or --pv (the P–v diagram)");
    }
    let spec = || {
        if args.sweep {
            PlotSpec {
                title: format!(
                    "Ideal Otto cycle, {} specific heats",
                    args.properties.title()
                ),
                x_column: "compression_ratio".into(),
                x_label: "compression ratio r".into(),
                panels: vec![Panel::new("thermal efficiency (%)", &["efficiency"]).scaled(100.0)],
            }
        } else {
            PlotSpec {
                title: format!(
                    "Ideal Otto cycle, r = {}, {} specific heats",
                    args.compression_ratio,
                    args.properties.title()
                ),
                x_column: "v_m3_kg".into(),
                x_label: "specific volume v (m³/kg)".into(),
                panels: vec![Panel::new("pressure (bar)", &["p_pa"]).scaled(1e-5)],
            }
        }
    };
    with_output_plotted(&common, &args.plot, spec, |out| {
        if args.sweep {
            writeln!(out, "compression_ratio,efficiency")?;
            for i in 0..=36 {
                let r = 2.0 + 0.5 * i as f64;
                tables::write_row(
                    out,
                    &[r, otto_cycle(&gas, r, args.t1, args.p1, heat).efficiency],
                )?;
            }
        } else if args.pv {
            writeln!(out, "v_m3_kg,p_pa")?;
            let s = &cycle.states;
            let rgas = gas.gas_constant();
            let isentrope = |out: &mut dyn Write,
                             from: &vengine::analytic::State,
                             to_v: f64|
             -> io::Result<()> {
                for i in 0..100 {
                    let v =
                        from.specific_volume * (to_v / from.specific_volume).powf(i as f64 / 99.0);
                    let t = gas.isentropic_temperature(from.temperature, from.specific_volume / v);
                    tables::write_row(out, &[v, rgas * t / v])?;
                }
                Ok(())
            };
            isentrope(out, &s[0], s[1].specific_volume)?;
            for i in 1..99 {
                let f = i as f64 / 99.0;
                tables::write_row(
                    out,
                    &[
                        s[1].specific_volume,
                        s[1].pressure + f * (s[2].pressure - s[1].pressure),
                    ],
                )?;
            }
            isentrope(out, &s[2], s[3].specific_volume)?;
            for i in 1..=99 {
                let f = i as f64 / 99.0;
                tables::write_row(
                    out,
                    &[
                        s[3].specific_volume,
                        s[3].pressure + f * (s[0].pressure - s[3].pressure),
                    ],
                )?;
            }
        } else if args.json {
            let mut v = serde_json::Map::new();
            for (i, s) in cycle.states.iter().enumerate() {
                v.insert(format!("t{}_k", i + 1), serde_json::json!(s.temperature));
                v.insert(format!("p{}_pa", i + 1), serde_json::json!(s.pressure));
                v.insert(
                    format!("v{}_m3_kg", i + 1),
                    serde_json::json!(s.specific_volume),
                );
            }
            v.insert("efficiency".into(), serde_json::json!(cycle.efficiency));
            v.insert("work_j_kg".into(), serde_json::json!(cycle.work));
            writeln!(out, "{}", serde_json::Value::Object(v))?;
        } else {
            writeln!(
                out,
                "t1_k,p1_pa,t2_k,p2_pa,t3_k,p3_pa,t4_k,p4_pa,efficiency"
            )?;
            let s = &cycle.states;
            tables::write_row(
                out,
                &[
                    s[0].temperature,
                    s[0].pressure,
                    s[1].temperature,
                    s[1].pressure,
                    s[2].temperature,
                    s[2].pressure,
                    s[3].temperature,
                    s[3].pressure,
                    cycle.efficiency,
                ],
            )?;
        }
        Ok(())
    })
}

fn simulate(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    use std::f64::consts::PI;
    use vengine::analytic::sies::*;
    let scenario = match &args.scenario {
        Some(p) => vengine::scenario::Scenario::load(p).map_err(|e| anyhow!(e))?,
        None => vengine::scenario::Scenario::default(),
    };
    let shown = args
        .scenario
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the command line".into());
    let engine_path = args.common.engine.clone().or(scenario.engine.clone());
    let file = match &engine_path {
        Some(p) => EngineFile::load(p)?,
        None => EngineFile::builtin(),
    };
    let train = file.cranktrain("simulate")?;
    let rpm = |n: f64| n * PI / 30.0;
    let sim_section = &scenario.simulation;
    let step = args.step_s.or(sim_section.step_s).unwrap_or(1e-4);
    let duration = args.duration_s.or(sim_section.duration_s).ok_or_else(|| {
        anyhow!("{shown}: give the simulated time (--duration-s or [simulation] duration_s)")
    })?;
    // where each setting came from, for its errors: the flag, or the scenario's key
    let label = |flag: &str, from_flag: bool, from_file: bool, key: &str| {
        if from_flag || !from_file {
            flag.to_string()
        } else {
            format!("{shown}: [simulation] {key} =")
        }
    };
    let step_label = label(
        "--step-s",
        args.step_s.is_some(),
        sim_section.step_s.is_some(),
        "step_s",
    );
    let duration_label = label(
        "--duration-s",
        args.duration_s.is_some(),
        sim_section.duration_s.is_some(),
        "duration_s",
    );
    let every = args.every.or(sim_section.record_every).unwrap_or(1);
    if every == 0 {
        bail!(
            "{} 0: must be at least 1",
            label(
                "--every",
                args.every.is_some(),
                sim_section.record_every.is_some(),
                "record_every"
            )
        );
    }
    let integrator = match args.integrator {
        Some(IntegratorChoice::Euler) => Integrator::SemiImplicitEuler,
        Some(IntegratorChoice::Rk4) => Integrator::RungeKutta4,
        None => match sim_section.integrator.as_deref() {
            None | Some("euler") => Integrator::SemiImplicitEuler,
            Some("rk4") => Integrator::RungeKutta4,
            Some(other) => {
                bail!("{shown}: simulation.integrator: {other:?} is neither \"euler\" nor \"rk4\"")
            }
        },
    };
    let section = scenario.crankshaft.clone();
    let mode = match args.mode {
        Some(m) => m,
        None => match section.as_ref().map(|s| s.mode.as_str()) {
            Some("torque") => Mode::Torque,
            Some("speed") => Mode::Speed,
            Some(other) => {
                bail!("{shown}: crankshaft.mode: {other:?} is neither \"torque\" nor \"speed\"")
            }
            None => bail!(
                "{shown}: give the crankshaft structure (--mode torque|speed or [crankshaft] mode)"
            ),
        },
    };
    let finite = |flag: &str, v: f64| -> anyhow::Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            bail!("{flag} {v}: must be a finite number")
        }
    };
    // a flag of the other structure would be silently unused: refused, naming the right one
    let (unused, structure, instead) = match mode {
        Mode::Torque => (
            [
                ("--rpm", args.rpm.is_some()),
                ("--alpha", args.alpha.is_some()),
            ],
            "the virtual engine (torque mode)",
            "its start is --initial-rpm, its drive --torque-nm",
        ),
        Mode::Speed => (
            [
                ("--initial-rpm", args.initial_rpm.is_some()),
                ("--torque-nm", args.torque_nm.is_some()),
            ],
            "the engine sub-model (speed mode)",
            "its speed is --rpm, its ramp --alpha",
        ),
    };
    if let Some((flag, _)) = unused.iter().find(|(_, given)| *given) {
        bail!("{flag}: not a setting of {structure}: {instead}");
    }
    let crankshaft = match mode {
        Mode::Torque => {
            let torque = args
                .torque_nm
                .or(section.as_ref().and_then(|s| s.torque_nm))
                .unwrap_or(0.0);
            let initial = args
                .initial_rpm
                .or(section.as_ref().and_then(|s| s.initial_rpm))
                .unwrap_or(500.0);
            Crankshaft::VirtualEngine {
                torque: finite("--torque-nm", torque)?,
                initial_speed: rpm(finite("--initial-rpm", initial)?),
            }
        }
        Mode::Speed => {
            let table = section
                .as_ref()
                .and_then(|s| s.table_time_s.clone().zip(s.table_rpm.clone()));
            let table = table.filter(|_| args.rpm.is_none());
            let profile = if let Some((times, speeds)) = table {
                if times.len() != speeds.len() {
                    bail!("{shown}: crankshaft.table_time_s and table_rpm differ in length");
                }
                let points: Vec<(f64, f64)> =
                    times.into_iter().zip(speeds.into_iter().map(rpm)).collect();
                SpeedProfile::Table(
                    SpeedTable::new(&points).map_err(|e| anyhow!("{shown}: crankshaft: {e}"))?,
                )
            } else {
                let n = args
                    .rpm
                    .or(section.as_ref().and_then(|s| s.rpm))
                    .ok_or_else(|| {
                        anyhow!("{shown}: speed mode needs --rpm (or [crankshaft] rpm or a table)")
                    })?;
                match args.alpha.or(section.as_ref().and_then(|s| s.alpha_rad_s2)) {
                    Some(a) => SpeedProfile::Ramp {
                        initial: rpm(finite("--rpm", n)?),
                        acceleration: finite("--alpha", a)?,
                    },
                    None => SpeedProfile::Constant(rpm(finite("--rpm", n)?)),
                }
            };
            Crankshaft::SubModel(profile)
        }
    };
    let throttle = match &scenario.throttle {
        None => None,
        Some(t) => {
            let throttle = file.throttle_model("the scenario's throttle input")?;
            let need = |v: Option<f64>, key: &str| {
                v.ok_or_else(|| {
                    anyhow!("{shown}: throttle.{key} is missing for input {:?}", t.input)
                })
            };
            let input = match t.input.as_str() {
                "constant" => ThrottleInput::Constant(need(t.angle_deg, "angle_deg")?.to_radians()),
                "ramp" => ThrottleInput::Ramp {
                    from: need(t.from_deg, "from_deg")?.to_radians(),
                    to: need(t.to_deg, "to_deg")?.to_radians(),
                    start: t.start_s.unwrap_or(0.0),
                    duration: need(t.ramp_s, "ramp_s")?,
                },
                "step" => ThrottleInput::Step {
                    before: need(t.before_deg, "before_deg")?.to_radians(),
                    after: need(t.after_deg, "after_deg")?.to_radians(),
                    at: need(t.at_s, "at_s")?,
                },
                "table" => {
                    let (times, angles) = t
                        .table_time_s
                        .clone()
                        .zip(t.table_deg.clone())
                        .ok_or_else(|| {
                            anyhow!("{shown}: throttle table needs table_time_s and table_deg")
                        })?;
                    if times.len() != angles.len()
                        || times.is_empty()
                        || times.windows(2).any(|w| w[1] <= w[0])
                    {
                        bail!("{shown}: throttle table: times must increase and match the angles one to one");
                    }
                    ThrottleInput::Table(
                        times
                            .into_iter()
                            .zip(angles.into_iter().map(f64::to_radians))
                            .collect(),
                    )
                }
                other => {
                    bail!("{shown}: throttle.input: {other:?} is not constant, ramp, step or table")
                }
            };
            Some((throttle, input))
        }
    };
    let connection: Option<Box<dyn EngineConnection>> = match &scenario.dynamometer {
        None => None,
        Some(d) => {
            for (key, v) in [
                ("inertia_kg_m2", d.inertia_kg_m2),
                ("setpoint_rpm", d.setpoint_rpm),
                ("kp_nm_s_rad", d.kp_nm_s_rad),
                ("ki_nm_rad", d.ki_nm_rad),
                ("max_torque_nm", d.max_torque_nm),
            ] {
                if !v.is_finite() || v < 0.0 {
                    bail!("{shown}: dynamometer.{key}: {v} must be a finite number ≥ 0");
                }
            }
            Some(Box::new(Dynamometer {
                inertia: d.inertia_kg_m2,
                setpoint: rpm(d.setpoint_rpm),
                proportional: d.kp_nm_s_rad,
                integral: d.ki_nm_rad,
                max_torque: d.max_torque_nm,
                error_integral: 0.0,
            }))
        }
    };
    let has = |c: Channel| args.channels.contains(&c);
    let valvetrain: Option<Box<dyn Valvetrain>> = if has(Channel::Valves) {
        Some(Box::new(
            vengine::valvetrain::valvetrain(&file, "--channels valves").map_err(|e| anyhow!(e))?,
        ))
    } else {
        None
    };
    if has(Channel::Throttle) && throttle.is_none() {
        bail!("--channels throttle: the scenario has no [throttle] input");
    }
    if has(Channel::Crankcase) && file.crank.crankcase_volume_tdc.is_none() {
        bail!(
            "--channels crankcase: {} has no crank.crankcase_volume_tdc_m3",
            file.source
        );
    }
    let n = train.engine().cylinder_count();
    let gas_trace = args
        .gas_trace
        .clone()
        .or(scenario.gas.as_ref().map(|g| g.trace.clone()));
    let gas = match gas_trace {
        None => None,
        Some(path) => {
            let crankcase = args
                .crankcase
                .or(scenario.gas.as_ref().and_then(|g| g.crankcase_pa))
                .unwrap_or(1e5);
            if !(crankcase.is_finite() && (0.0..=1e7).contains(&crankcase)) {
                bail!("--crankcase-pa {crankcase}: must be in [0, 1e7] Pa");
            }
            let cycle_deg = train.engine().strokes().cycle_angle().to_degrees();
            let pressures =
                vengine::scenario::read_pressure_trace(&path, cycle_deg).map_err(|e| anyhow!(e))?;
            Some(GasTorque::new(pressures, crankcase)?)
        }
    };
    let has_gas = gas.is_some();
    let mut sim = Simulation {
        cranktrain: train,
        crankcase_volume_tdc: file.crank.crankcase_volume_tdc,
        crankshaft,
        step,
        integrator,
        throttle,
        connection,
        valvetrain,
        gas,
    };
    if !(step.is_finite() && step > 0.0 && step <= 0.1) {
        bail!("{step_label} {step}: must be in (0, 0.1] s");
    }
    if !(duration.is_finite() && duration >= 0.0 && duration / step <= 1e9) {
        bail!("{duration_label} {duration}: must be finite, ≥ 0 and at most 1e9 steps");
    }
    let sink = args.rrd.as_deref().map(rrd_sink).transpose()?;
    let scene = match sink {
        Some(_) => {
            Some(vengine::review::scene(&file, None, "simulate --rrd").map_err(|e| anyhow!(e))?)
        }
        None => None,
    };
    let mut frames: Vec<vengine::review::SimulatedStep> = Vec::new();
    let total_steps = duration / step;
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr()) && total_steps >= 2e6;
    let mut result = Ok(());
    let code = with_output(&args.common, |out| {
        let mut header = vec![
            "time_s",
            "theta_deg",
            "cycle_deg",
            "omega_rad_s",
            "alpha_rad_s2",
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        if has(Channel::Volumes) {
            for i in 1..=n {
                header.push(format!("cyl{i}_volume_m3"));
                header.push(format!("cyl{i}_crr"));
            }
        }
        if has(Channel::Crankcase) {
            header.push("crankcase_volume_m3".into());
        }
        if has(Channel::Throttle) {
            header.push("throttle_deg".into());
            header.push("throttle_area_m2".into());
        }
        if has(Channel::Torque) {
            header.push("inertia_torque_nm".into());
            header.push("connection_torque_nm".into());
            if has_gas {
                header.push("gas_torque_nm".into());
            }
        }
        if has(Channel::Energy) {
            header.push("kinetic_energy_j".into());
        }
        if has(Channel::Valves) {
            for i in 1..=n {
                header.push(format!("cyl{i}_intake_area_m2"));
                header.push(format!("cyl{i}_exhaust_area_m2"));
            }
        }
        writeln!(out, "{}", header.join(","))?;
        let mut row = Vec::with_capacity(header.len());
        let mut io_error = None;
        let mut last_percent = 0;
        result = sim.run(duration, every, |r| {
            if io_error.is_some() {
                return;
            }
            row.clear();
            row.extend([
                r.time,
                r.engine_angle.to_degrees(),
                r.cycle_angle.to_degrees(),
                r.speed,
                r.acceleration,
            ]);
            if has(Channel::Volumes) {
                for (s, c) in r.cylinders.iter().zip(&r.compression_ratio_equivalence) {
                    row.push(s.volume);
                    row.push(*c);
                }
            }
            if has(Channel::Crankcase) {
                row.push(r.crankcase_volume.unwrap_or(f64::NAN));
            }
            if has(Channel::Throttle) {
                let (a, area) = r.throttle.unwrap_or((f64::NAN, f64::NAN));
                row.push(a.to_degrees());
                row.push(area);
            }
            if has(Channel::Torque) {
                row.push(r.inertia_torque);
                row.push(r.connection_torque);
                if has_gas {
                    row.push(r.gas_torque);
                }
            }
            if has(Channel::Energy) {
                row.push(r.kinetic_energy);
            }
            for (intake, exhaust) in &r.valves {
                row.push(*intake);
                row.push(*exhaust);
            }
            if let Err(e) = tables::write_row(out, &row) {
                io_error = Some(e);
            }
            // about one frame a degree for the recording
            if scene.is_some()
                && frames.last().is_none_or(|f| {
                    (r.engine_angle - f.engine_angle).abs() >= 1f64.to_radians()
                        || r.time >= duration
                })
            {
                frames.push(vengine::review::SimulatedStep {
                    time: r.time,
                    engine_angle: r.engine_angle,
                    omega: r.speed,
                    alpha: r.acceleration,
                });
            }
            if progress {
                let percent = (100.0 * r.time / duration) as u32;
                if percent > last_percent {
                    last_percent = percent;
                    eprint!("\rsimulating: {percent:3}%");
                }
            }
        });
        if progress {
            eprintln!();
        }
        match io_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    })?;
    result.map_err(|e| match e {
        vengine::analytic::AnalyticError::OutOfRange {
            parameter,
            value,
            reason,
        } => {
            match parameter {
                "step" => anyhow!("{step_label} {value}: {reason}"),
                "duration" => anyhow!("{duration_label} {value}: {reason}"),
                // the run's own state (a runaway crankshaft): the reason says it all
                _ => anyhow!("{reason}"),
            }
        }
        other => anyhow!("{other}"),
    })?;
    if let (Some(sink), Some(scene)) = (&sink, &scene) {
        let rec = open_recording(
            &format!("{} simulate", file.name),
            sink,
            scene,
            &vengine::review::SIMULATION_VIEWS,
        )?;
        vengine::review::log_simulation(&rec, scene, &frames)?;
    }
    Ok(code)
}

fn valve_area(args: ValveAreaArgs) -> anyhow::Result<ExitCode> {
    use vengine::analytic::{Valve, ValveAreaModel, ValveGeometry};
    let file = load_engine(&args.common)?;
    let (section, name) = match args.valve {
        ValveKind::Intake => (file.intake_valves.clone(), "valves.intake"),
        ValveKind::Exhaust => (file.exhaust_valves.clone(), "valves.exhaust"),
    };
    let s = section.ok_or_else(|| {
        anyhow!(
            "{}: valve-area needs the [{name}] section, which the file does not have",
            file.source
        )
    })?;
    let valve = Valve::new(ValveGeometry {
        head_diameter: s.head_diameter,
        inner_seat_diameter: s.inner_seat_diameter,
        stem_diameter: s.stem_diameter,
        seat_angle: s.seat_angle,
    })
    .map_err(|e| anyhow!("{}: {name}: {e}", file.source))?;
    let model = match args.model {
        ValveModelChoice::Curtain => ValveAreaModel::Curtain,
        ValveModelChoice::Gap => ValveAreaModel::Gap,
        ValveModelChoice::Restriction => ValveAreaModel::Restriction,
    };
    let max = args
        .max_lift_m
        .unwrap_or(1.5 * valve.max_effective_lift(model));
    if !(max.is_finite() && max > 0.0 && max <= 1.0) {
        bail!("--max-lift-m {max}: must be in (0, 1] m");
    }
    if !(2..=10_000_000).contains(&args.points) {
        bail!("--points {}: must be between 2 and 10 000 000", args.points);
    }
    let count = if args.per_cylinder {
        s.count_per_cylinder as f64
    } else {
        1.0
    };
    let spec = || PlotSpec {
        title: format!("{name}: valve flow area ({:?} model)", args.model),
        x_column: "lift_m".into(),
        x_label: "valve lift (mm)".into(),
        panels: vec![Panel::new("flow area (mm²)", &["area_m2"]).scaled(1e6)],
    };
    with_output_plotted(&args.common, &args.plot, spec, |out| {
        writeln!(out, "lift_m,area_m2")?;
        for i in 0..args.points {
            let lift = max * i as f64 / (args.points - 1) as f64;
            tables::write_row(out, &[lift, count * valve.area(model, lift)])?;
        }
        Ok(())
    })?;
    eprintln!(
        "vengine valve-area: {name}, {:?} model: maximum effective lift {:.4} mm, port area {:.4e} m²{}",
        args.model,
        valve.max_effective_lift(model) * 1e3,
        valve.port_area(model),
        if model == ValveAreaModel::Restriction {
            format!(", low/high-lift switch at {:.4} mm", valve.regime_switch_lift() * 1e3)
        } else {
            String::new()
        }
    );
    Ok(ExitCode::SUCCESS)
}

fn cam_build(args: CamBuildArgs) -> anyhow::Result<ExitCode> {
    let lobe = vengine::analytic::CamLobe {
        base_diameter: args.base_diameter_m,
        max_lift: args.max_lift_m,
        opening_duration: args.opening_deg.to_radians(),
        closing_duration: args.closing_deg.to_radians(),
        nose_dwell: args.dwell_deg.to_radians(),
        smoothing: args.smoothing,
    }
    .validated()
    .map_err(|e| match e {
        vengine::analytic::AnalyticError::OutOfRange {
            parameter, reason, ..
        } => {
            // the flag, and its value as given (degrees where the lobe holds radians)
            let (flag, value) = match parameter {
                "base_diameter" => ("--base-diameter-m", args.base_diameter_m),
                "max_lift" => ("--max-lift-m", args.max_lift_m),
                "opening_duration" => ("--opening-deg", args.opening_deg),
                "closing_duration" => ("--closing-deg", args.closing_deg),
                "smoothing" => ("--smoothing", args.smoothing),
                _ => ("--dwell-deg", args.dwell_deg),
            };
            anyhow!("{flag} {value}: {reason}")
        }
        other => anyhow!("{other}"),
    })?;
    if !(8..=1_000_000).contains(&args.points) {
        bail!("--points {}: must be between 8 and 1 000 000", args.points);
    }
    with_output(&output_of(&args.output), |out| {
        if args.format == ProfileFormat::Csv {
            writeln!(out, "cam_deg,radius_mm")?;
        }
        for (a, r) in lobe.profile(args.points) {
            match args.format {
                ProfileFormat::Csv => tables::write_row(out, &[a.to_degrees(), r * 1e3])?,
                ProfileFormat::Thesis => writeln!(out, "{:.6}\t{:.6}", a.to_degrees(), r * 1e3)?,
            }
        }
        Ok(())
    })
}

fn cam_solve(args: CamSolveArgs) -> anyhow::Result<ExitCode> {
    use vengine::valvetrain::{
        condition_profile, nose_lift, ConditioningStep, ProfileConditioning,
    };
    let mut profile = vengine::logs::read_cam_profile(&args.profile).map_err(|e| anyhow!(e))?;
    let raw_nose = nose_lift(&profile);
    let conditioning = ProfileConditioning {
        resample: args.resample,
        smooth_half_span: args.smooth_half_span,
        smooth_degree: args.smooth_degree,
        smooth_passes: args.smooth_passes,
    };
    condition_profile(&mut profile, &conditioning).map_err(|(step, reason)| match step {
        ConditioningStep::Resample => {
            anyhow!("--resample {}: {reason}", args.resample.unwrap_or(0))
        }
        ConditioningStep::SmoothHalfSpan => anyhow!("--smooth-half-span {reason}"),
        ConditioningStep::SmoothDegree => anyhow!("--smooth-degree {reason}"),
        ConditioningStep::SmoothPasses => anyhow!("--smooth-passes {reason}"),
    })?;
    if args.smooth_half_span > 0 {
        let after = nose_lift(&profile);
        eprintln!(
            "vengine cam solve: smoothing moved the nose lift from {:.4} mm to {:.4} mm ({:+.2}%)",
            raw_nose * 1e3,
            after * 1e3,
            100.0 * (after / raw_nose - 1.0)
        );
    }
    if !(args.clearance_m.is_finite() && args.clearance_m >= 0.0) {
        bail!(
            "--clearance-m {}: must be a finite clearance ≥ 0",
            args.clearance_m
        );
    }
    let rows = tables::row_count(720.0, args.step_deg).map_err(|r| anyhow!(r))?;
    let largest = profile.iter().map(|p| p.1).fold(0.0, f64::max);
    let base = match args.base_diameter_m {
        None => profile.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
        Some(d) if d.is_finite() && d > 0.0 && 0.5 * d < largest => 0.5 * d,
        Some(d) => bail!(
            "--base-diameter-m {d}: must be a positive diameter below the profile's largest, {} mm",
            2e3 * largest
        ),
    };
    let ccw = args.direction == Direction::Ccw;
    let shown = args.profile.display();
    // cam angle = crank angle / 2 (Eq. 5.8)
    let step = args.step_deg.to_radians();
    let cam_angles = (0..rows).map(|i| 0.5 * i as f64 * step);
    let contacts: Vec<_> = match (args.follower, args.roller_radius_m) {
        (Follower::Flat, None) => {
            let solver = vengine::multibody::cam::FlatFollowerSolver::new(&profile, base, ccw)
                .map_err(|e| anyhow!("{shown}: {e}"))?;
            cam_angles.map(|a| solver.contact(a)).collect()
        }
        (Follower::Flat, Some(_)) => bail!("--roller-radius-m needs --follower roller"),
        (Follower::Roller, None) => bail!("--follower roller needs --roller-radius-m"),
        (Follower::Roller, Some(r)) => {
            if !(r.is_finite() && r > 0.0) {
                bail!("--roller-radius-m {r}: must be a positive radius");
            }
            let solver = vengine::multibody::cam::RollerFollowerSolver::new(&profile, r, base, ccw)
                .map_err(|e| anyhow!("{shown}: {e}"))?;
            cam_angles.map(|a| solver.contact(a)).collect()
        }
    };
    if contacts
        .iter()
        .any(|c| !(c.lift.is_finite() && c.effective_radius.is_finite()))
    {
        bail!("{shown}: the follower found no contact at some cam angle (the profile must surround the cam centre)");
    }
    let lift = |i: usize| (contacts[i % rows].lift - args.clearance_m).max(0.0);
    let spring = match (args.spring_preload_n, args.spring_rate_n_m) {
        (None, None) => None,
        (p, k) => {
            let (p, k) = (p.unwrap_or(0.0), k.unwrap_or(0.0));
            if !(p.is_finite() && p >= 0.0) {
                bail!("--spring-preload-n {p}: must be a finite force ≥ 0");
            }
            if !(k.is_finite() && k >= 0.0) {
                bail!("--spring-rate-n-m {k}: must be a finite rate ≥ 0");
            }
            Some((p, k))
        }
    };
    if spring.is_some() && args.format == ProfileFormat::Thesis {
        bail!("the spring torque columns need --format csv");
    }
    // the follower's torque on the camshaft in its sense of rotation: s_r·(−R_eff·F)
    // (Eq. 5.9), F = preload + rate·lift while the valve is off its seat, 0 on it
    let sense = if ccw { 1.0 } else { -1.0 };
    if args.plot.plot.is_some() && args.format != ProfileFormat::Csv {
        bail!("--plot needs --format csv");
    }
    let spec = || {
        let mut panels = vec![
            Panel::new("follower lift (mm)", &["lift_m"]).scaled(1e3),
            Panel::new("effective radius (mm)", &["effective_radius_m"]).scaled(1e3),
            Panel::new("lift acceleration (mm/rad²)", &["acceleration_m_rad2"]).scaled(1e3),
        ];
        if spring.is_some() {
            panels.push(Panel::new("cam torque (N·m)", &["cam_torque_nm"]));
        }
        PlotSpec {
            title: format!(
                "Cam {}: {:?} follower",
                args.profile.display(),
                args.follower
            ),
            x_column: "crank_deg".into(),
            x_label: "crank angle (°)".into(),
            panels,
        }
    };
    with_output_plotted(&output_of(&args.output), &args.plot, spec, |out| {
        if args.format == ProfileFormat::Csv {
            write!(
                out,
                "crank_deg,lift_m,velocity_m_rad,effective_radius_m,acceleration_m_rad2"
            )?;
            if spring.is_some() {
                write!(out, ",spring_force_n,cam_torque_nm")?;
            }
            writeln!(out)?;
        }
        for (i, c) in contacts.iter().enumerate() {
            let crank = i as f64 * args.step_deg;
            match args.format {
                ProfileFormat::Csv => {
                    // d(lift)/d(crank angle), central difference over the periodic cycle
                    let velocity = (lift(i + 1) - lift(i + rows - 1)) / (2.0 * step);
                    // d²(lift)/d(crank angle)², the central second difference
                    let acceleration =
                        (lift(i + 1) - 2.0 * lift(i) + lift(i + rows - 1)) / (step * step);
                    let row = [crank, lift(i), velocity, c.effective_radius, acceleration];
                    match spring {
                        None => tables::write_row(out, &row)?,
                        Some((preload, rate)) => {
                            let force = if lift(i) > 0.0 {
                                preload + rate * lift(i)
                            } else {
                                0.0
                            };
                            let torque = -sense * c.effective_radius * force;
                            let mut with_spring = row.to_vec();
                            with_spring.extend([force, torque]);
                            tables::write_row(out, &with_spring)?
                        }
                    }
                }
                ProfileFormat::Thesis => writeln!(
                    out,
                    "{crank}\t{:.6}\t{:.6}",
                    lift(i) * 1e3,
                    c.effective_radius * 1e3
                )?,
            }
        }
        Ok(())
    })
}

/// The columns `valvetrain` and `valve-signal` share: `theta_deg`, then each cylinder's intake
/// and exhaust lift and flow area.
fn valve_columns(cylinders: usize) -> Vec<String> {
    let mut header = vec!["theta_deg".to_string()];
    for i in 1..=cylinders {
        for c in [
            "intake_lift_m",
            "intake_area_m2",
            "exhaust_lift_m",
            "exhaust_area_m2",
        ] {
            header.push(format!("cyl{i}_{c}"));
        }
    }
    header
}

fn valvetrain(args: ValvetrainArgs) -> anyhow::Result<ExitCode> {
    let omega = check_rpm(args.rpm)?;
    let file = load_engine(&args.common)?;
    let engine = file.engine("valvetrain")?;
    let train = vengine::valvetrain::valvetrain(&file, "valvetrain").map_err(|e| anyhow!(e))?;
    let cycle_deg = engine.strokes().cycle_angle().to_degrees();
    let rows = tables::row_count(cycle_deg.round(), args.step_deg).map_err(|r| anyhow!(r))?;
    let n = engine.cylinder_count();
    let mechanism = *engine.mechanism();
    with_output(&args.common, |out| {
        let mut header = valve_columns(n);
        if args.flow_inputs {
            header.push("total_intake_area_m2".into());
            header.push("total_exhaust_area_m2".into());
            for i in 1..=n {
                for c in [
                    "volume_rate_m3_s",
                    "intake_volume_rate_m3_s",
                    "exhaust_volume_rate_m3_s",
                ] {
                    header.push(format!("cyl{i}_{c}"));
                }
            }
        }
        writeln!(out, "{}", header.join(","))?;
        let mut row = Vec::with_capacity(header.len());
        for k in 0..rows {
            let deg = k as f64 * args.step_deg;
            let theta = deg.to_radians();
            row.clear();
            row.push(deg);
            for i in 0..n {
                let c = engine.cylinder_cycle_angle(i, theta);
                row.extend([
                    train.intake.lift(c, omega),
                    train.intake.area(c, omega),
                    train.exhaust.lift(c, omega),
                    train.exhaust.area(c, omega),
                ]);
            }
            if args.flow_inputs {
                let areas: Vec<(f64, f64)> =
                    (0..n).map(|i| (row[2 + 4 * i], row[4 + 4 * i])).collect();
                row.push(areas.iter().map(|a| a.0).sum());
                row.push(areas.iter().map(|a| a.1).sum());
                for (i, &(intake, exhaust)) in areas.iter().enumerate() {
                    let psi = mechanism.crank_angle(engine.cylinder_engine_angle(i, theta));
                    let rate = mechanism.cylinder_volume_rate(psi, omega);
                    let (int, exh) =
                        vengine::analytic::effective_volume_rates(rate, intake, exhaust);
                    row.extend([rate, int, exh]);
                }
            }
            tables::write_row(out, &row)?;
        }
        Ok(())
    })?;
    let cycle = engine.strokes().cycle_angle();
    for (name, cam) in [("intake", &file.intake_cam), ("exhaust", &file.exhaust_cam)] {
        if let Some(cam) = cam {
            match &cam.shape {
                vengine::engine_file::LobeShape::Profile { path, points, .. } => eprintln!(
                    "vengine valvetrain: {name} lobe from {path}: {} points, {:.3} mm of lift above a {:.3} mm base circle, its centreline at {:.1}°",
                    points.len(),
                    cam.shape.max_lift() * 1e3,
                    2e3 * cam.shape.base_radius(),
                    cam.peak_angle.to_degrees()
                ),
                vengine::engine_file::LobeShape::Lift { path, curve, .. } => eprintln!(
                    "vengine valvetrain: {name} follower lift from {path}: {} points, {:.3} mm of lift, its centreline at {:.1}°",
                    curve.samples().len(),
                    cam.shape.max_lift() * 1e3,
                    cam.peak_angle.to_degrees()
                ),
                vengine::engine_file::LobeShape::Designed(_) => {}
            }
        }
    }
    let fmt = |t: Option<(f64, f64)>| match t {
        Some((o, c)) => format!("{:.1}°–{:.1}°", o.to_degrees(), c.to_degrees()),
        None => "never".into(),
    };
    for (check, label) in [(0.0, "zero lift"), (0.001, "1 mm")] {
        let i = train.intake.timing(check, omega, 7200);
        let e = train.exhaust.timing(check, omega, 7200);
        let lap = match (i, e) {
            (Some(i), Some(e)) => vengine::analytic::overlap(i, e, cycle).to_degrees(),
            _ => 0.0,
        };
        eprintln!(
            "vengine valvetrain: cylinder 1 at {label}: intake open {}, exhaust open {}, overlap {lap:.1}°",
            fmt(i),
            fmt(e)
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn balance(args: BalanceArgs) -> anyhow::Result<ExitCode> {
    use std::f64::consts::PI;
    let omega = check_rpm(args.rpm)?;
    if !(args.counterweight.is_finite() && (0.0..=2.0).contains(&args.counterweight)) {
        bail!(
            "--counterweight {}: must be a fraction in [0, 2]",
            args.counterweight
        );
    }
    // 1440 samples a revolution resolve orders up to 720; the table lists from the first
    let n = 1440;
    if !(args.max_order.is_finite() && args.max_order >= 1.0 && args.max_order <= (n / 2) as f64) {
        bail!(
            "--max-order {}: must be an order from 1 to {}, the highest the {n} samples a revolution resolve",
            args.max_order,
            n / 2
        );
    }
    let file = load_engine(&args.common)?;
    let train = file
        .cranktrain_with_pitch("balance", args.pitch_m)
        .map_err(|e| anyhow!(e))?;
    let series: Vec<vengine::analytic::ShakingForces> = (0..n)
        .map(|k| {
            train.shaking(
                2.0 * PI * k as f64 / n as f64,
                omega,
                0.0,
                args.counterweight,
            )
        })
        .collect();
    with_output(&args.common, |out| {
        if args.time_series {
            writeln!(out, "theta_deg,force_x_n,force_y_n,moment_x_nm,moment_y_nm")?;
            for (k, s) in series.iter().enumerate().step_by(4) {
                tables::write_row(
                    out,
                    &[
                        k as f64 * 360.0 / n as f64,
                        s.force_x,
                        s.force_y,
                        s.moment_x,
                        s.moment_y,
                    ],
                )?;
            }
            return Ok(());
        }
        let take = |f: fn(&vengine::analytic::ShakingForces) -> f64| {
            vengine::analytic::harmonic_orders(
                &series.iter().map(f).collect::<Vec<_>>(),
                1,
                args.max_order,
            )
        };
        let (fx, fy, mx, my) = (
            take(|s| s.force_x),
            take(|s| s.force_y),
            take(|s| s.moment_x),
            take(|s| s.moment_y),
        );
        writeln!(out, "order,force_x_n,force_y_n,moment_x_nm,moment_y_nm")?;
        for i in 1..fx.len() {
            tables::write_row(
                out,
                &[
                    fx[i].order,
                    fx[i].amplitude,
                    fy[i].amplitude,
                    mx[i].amplitude,
                    my[i].amplitude,
                ],
            )?;
        }
        Ok(())
    })
}

/// (opening, closing) crank angles (deg) where `lift` rises above / falls to `check` (periodic).
/// Lifts within 1 nm of zero count as closed: a solved profile carries round-off (~1e-18 m) on
/// the base circle.
fn events(lift: &[f64], step: f64, check: f64) -> Option<(f64, f64)> {
    vengine::analytic::lift_events(lift, check.max(1e-9))
        .map(|(open, close)| (open as f64 * step, close as f64 * step))
}

/// Why a lift curve has no opening and closing at `check` (m): it never rises above it, or it
/// never falls back to it (the valve never seats).
fn no_event(lift: &[f64], check: f64) -> String {
    let (lowest, highest) = lift
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if highest <= check.max(1e-9) {
        format!("the lift never exceeds the check lift {check} m (its peak is {highest} m)")
    } else {
        format!(
            "the lift never falls back to the check lift {check} m (it is never below {lowest} m): the valve never seats"
        )
    }
}

fn cam_time(args: CamTimeArgs) -> anyhow::Result<ExitCode> {
    let intake = vengine::logs::read_lift_file(&args.intake).map_err(|e| anyhow!(e))?;
    let exhaust = vengine::logs::read_lift_file(&args.exhaust).map_err(|e| anyhow!(e))?;
    if intake.crank_deg.len() != exhaust.crank_deg.len() {
        bail!("the intake and exhaust files must have the same crank-angle steps");
    }
    if !(args.check_lift_m.is_finite() && args.check_lift_m >= 0.0) {
        bail!(
            "--check-lift-m {}: must be a finite lift ≥ 0",
            args.check_lift_m
        );
    }
    let n = intake.crank_deg.len();
    let step = intake.crank_deg[1];
    // periodic shift by linear interpolation, the lift curves' own
    let shifted = |v: &[f64], shift: f64| -> anyhow::Result<Vec<f64>> {
        let curve = vengine::analytic::LiftCurve::new(v.to_vec(), 720.0)?;
        Ok((0..n).map(|k| curve.at(k as f64 * step - shift)).collect())
    };
    // the shift (deg) from a plain shift, or from a requested opening or closing angle
    let shift_for = |file: &vengine::logs::LiftFile,
                     requests: [(Option<f64>, &str); 3]|
     -> anyhow::Result<f64> {
        let Some((index, value, flag)) = requests
            .iter()
            .enumerate()
            .find_map(|(i, (v, flag))| v.map(|v| (i, v, *flag)))
        else {
            return Ok(0.0);
        };
        if !value.is_finite() {
            bail!("{flag} {value}: must be finite");
        }
        if index == 0 {
            return Ok(value);
        }
        let (open, close) = events(&file.lift, step, args.check_lift_m)
            .ok_or_else(|| anyhow!("{flag}: {}", no_event(&file.lift, args.check_lift_m)))?;
        Ok(value - if index == 1 { open } else { close })
    };
    let si = shift_for(
        &intake,
        [
            (args.intake_shift_deg, "--intake-shift-deg"),
            (args.ivo_deg, "--ivo-deg"),
            (args.ivc_deg, "--ivc-deg"),
        ],
    )?;
    let se = shift_for(
        &exhaust,
        [
            (args.exhaust_shift_deg, "--exhaust-shift-deg"),
            (args.evo_deg, "--evo-deg"),
            (args.evc_deg, "--evc-deg"),
        ],
    )?;
    let (il, ir) = (shifted(&intake.lift, si)?, shifted(&intake.radius, si)?);
    let (el, er) = (shifted(&exhaust.lift, se)?, shifted(&exhaust.radius, se)?);
    with_output(&output_of(&args.output), |out| {
        if args.format == ProfileFormat::Csv {
            writeln!(
                out,
                "crank_deg,intake_lift_m,exhaust_lift_m,intake_radius_m,exhaust_radius_m"
            )?;
        }
        for k in 0..n {
            let deg = k as f64 * step;
            match args.format {
                ProfileFormat::Csv => tables::write_row(out, &[deg, il[k], el[k], ir[k], er[k]])?,
                ProfileFormat::Thesis => writeln!(
                    out,
                    "{deg}\t{:.6}\t{:.6}\t{:.6}\t{:.6}",
                    il[k] * 1e3,
                    el[k] * 1e3,
                    ir[k] * 1e3,
                    er[k] * 1e3
                )?,
            }
        }
        Ok(())
    })?;
    let (i, e) = (
        events(&il, step, args.check_lift_m),
        events(&el, step, args.check_lift_m),
    );
    let fmt = |t: Option<(f64, f64)>, lift: &[f64], a: &str, b: &str| match t {
        Some((o, c)) => format!("{a} {o:.1}°, {b} {c:.1}°"),
        None => format!("{a}/{b}: {}", no_event(lift, args.check_lift_m)),
    };
    let lap = match (i, e) {
        (Some(i), Some(e)) => vengine::analytic::overlap(
            (i.0.to_radians(), i.1.to_radians()),
            (e.0.to_radians(), e.1.to_radians()),
            4.0 * std::f64::consts::PI,
        )
        .to_degrees(),
        _ => 0.0,
    };
    eprintln!(
        "vengine cam time: at {} m: {}; {}; overlap {lap:.1}° (intake shifted {si:.2}°, exhaust {se:.2}°)",
        args.check_lift_m,
        fmt(i, &il, "IVO", "IVC"),
        fmt(e, &el, "EVO", "EVC")
    );
    Ok(ExitCode::SUCCESS)
}

fn valve_signal(args: ValveSignalArgs) -> anyhow::Result<ExitCode> {
    let file = load_engine(&args.common)?;
    let engine = file.engine("valve-signal")?;
    let n = engine.cylinder_count();
    if !(args.gain_m_per_v.is_finite() && args.gain_m_per_v != 0.0) {
        bail!(
            "--gain-m-per-v {}: must be a finite, non-zero gain",
            args.gain_m_per_v
        );
    }
    if !args.offset_v.is_finite() {
        bail!("--offset-v {}: must be finite", args.offset_v);
    }
    for (flag, k) in [
        ("--intake-cylinder", args.intake_cylinder),
        ("--exhaust-cylinder", args.exhaust_cylinder),
    ] {
        if k == 0 || k > n {
            bail!("{flag} {k}: the engine has cylinders 1 to {n}");
        }
    }
    let section = |s: &Option<vengine::engine_file::ValveSection>, name: &str| {
        s.clone().ok_or_else(|| {
            anyhow!(
                "{}: valve-signal needs the [valves.{name}] section, which the file does not have",
                file.source
            )
        })
    };
    let (intake_valves, exhaust_valves) = (
        section(&file.intake_valves, "intake")?,
        section(&file.exhaust_valves, "exhaust")?,
    );
    let cycle = engine.strokes().cycle_angle();
    let signal = |path: &PathBuf,
                  cylinder: usize,
                  valves: &vengine::engine_file::ValveSection|
     -> anyhow::Result<vengine::analytic::LiftSignal> {
        let (columns, lines) =
            vengine::logs::read_csv_columns_with_lines(path, &["theta_deg", "volts"])
                .map_err(|e| anyhow!(e))?;
        let mut s = vengine::analytic::LiftSignal::new(7200, cycle).expect("a valid resolution");
        for (k, w) in columns[0].windows(2).enumerate() {
            if w[1] <= w[0] {
                bail!(
                    "{}: line {}: theta_deg must increase ({} after {})",
                    path.display(),
                    lines[k + 1],
                    w[1],
                    w[0]
                );
            }
        }
        // the sensor cylinder's own (unbounded) engine angle indexes the signal
        let phase = engine.phases()[cylinder - 1];
        for ((&deg, &volts), line) in columns[0].iter().zip(&columns[1]).zip(&lines) {
            let lift = (args.gain_m_per_v * (volts - args.offset_v)).max(0.0);
            // no valve lifts by more than its head's diameter (L/D of 0.25–0.35 is usual):
            // beyond it the gain, the offset or the sample is wrong, not the valve
            if lift > valves.head_diameter {
                bail!(
                    "{}: line {line}: at theta_deg {deg:?}, {volts:?} V is a lift of {lift:?} m (--gain-m-per-v {}, --offset-v {}), beyond the valve head's {} mm diameter",
                    path.display(),
                    args.gain_m_per_v,
                    args.offset_v,
                    valves.head_diameter * 1e3
                );
            }
            s.record(deg.to_radians() - phase, lift);
        }
        if s.coverage() < 1.0 {
            bail!(
                "{}: the log covers {:.1}% of the {}° cycle; it needs a whole cycle without gaps",
                path.display(),
                100.0 * s.coverage(),
                cycle.to_degrees().round()
            );
        }
        Ok(s)
    };
    let intake = signal(&args.intake, args.intake_cylinder, &intake_valves)?;
    let exhaust = signal(&args.exhaust, args.exhaust_cylinder, &exhaust_valves)?;
    let valve_i = vengine::valvetrain::valve(&intake_valves, "intake").map_err(|e| anyhow!(e))?;
    let valve_e = vengine::valvetrain::valve(&exhaust_valves, "exhaust").map_err(|e| anyhow!(e))?;
    let model = vengine::analytic::ValveAreaModel::Restriction;
    let rows =
        tables::row_count(cycle.to_degrees().round(), args.step_deg).map_err(|r| anyhow!(r))?;
    with_output(&args.common, |out| {
        let header = valve_columns(n);
        writeln!(out, "{}", header.join(","))?;
        let mut row = Vec::with_capacity(header.len());
        for k in 0..rows {
            let deg = k as f64 * args.step_deg;
            row.clear();
            row.push(deg);
            for i in 0..n {
                let c = engine.cylinder_cycle_angle(i, deg.to_radians());
                let li = intake.lift(c).expect("covered");
                let le = exhaust.lift(c).expect("covered");
                row.extend([
                    li,
                    intake_valves.count_per_cylinder as f64 * valve_i.area(model, li),
                    le,
                    exhaust_valves.count_per_cylinder as f64 * valve_e.area(model, le),
                ]);
            }
            tables::write_row(out, &row)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cycle run's grid and tolerance errors are named by their flags; any other error is
    /// the library's own.
    #[test]
    fn cycle_errors_name_the_flags() {
        let bad = |parameter, value| vengine::analytic::AnalyticError::OutOfRange {
            parameter,
            value,
            reason: "too few".into(),
        };
        assert_eq!(
            cycle_error(bad("steps_per_cycle", 720.0)).to_string(),
            "--steps-per-cycle 720: too few"
        );
        assert_eq!(
            cycle_error(bad("tolerance", 1e-30)).to_string(),
            "--tolerance 1e-30: too few"
        );
        assert_eq!(
            cycle_error(bad("speed", 3.0)).to_string(),
            "speed = 3: too few"
        );
    }

    /// A map row (every column NaN) at `rpm`, `throttle` with `map_pa` and `torque_nm`.
    fn row(rpm: f64, throttle: f64, map_pa: f64, torque: f64) -> Vec<f64> {
        let mut r = vec![f64::NAN; MAP_HEADER.split(',').count()];
        r[map_column("rpm")] = rpm;
        r[map_column("throttle_deg")] = throttle;
        r[map_column("map_pa")] = map_pa;
        r[map_column("torque_nm")] = torque;
        r
    }

    /// Over MAP: the torque linear between the points along each speed, beyond them along the
    /// end segments (counted), the throttle the map's axis inverted; where MAP falls as the
    /// throttle opens at one speed, the throttle over MAP is left out naming that speed, and
    /// the torque is still written (a function of MAP over the points as they are).
    #[test]
    fn tables_over_another_axis_interpolate_and_refuse_an_inverse_that_is_not_one() {
        let at = [40e3, 50e3, 70e3];
        let axis = DcmAxis {
            flag: "--dcm-map-axis-pa",
            suffix: "over_map",
            label: "MAP",
            unit: "Pa",
            at: &at,
            of_row: Box::new(|r| r[map_column("map_pa")]),
        };
        let quantities = || {
            vec![
                DcmQuantity::column("torque_nm"),
                DcmQuantity::column("throttle_deg"),
            ]
        };
        let rows = vec![
            row(1000.0, 10.0, 40e3, 20.0),
            row(1000.0, 30.0, 60e3, 60.0),
            row(2000.0, 10.0, 30e3, 10.0),
            row(2000.0, 30.0, 50e3, 50.0),
        ];
        let (maps, left, outside) = map_dcm_over(&axis, &quantities(), &rows);
        assert!(left.is_empty(), "{left:?}");
        // 70 kPa beyond both speeds' points, 40 and 50 kPa within both
        assert_eq!(outside, (2, 6));
        let torque = &maps[0];
        assert_eq!(torque.name, "torque_nm_over_map");
        assert_eq!(torque.units[1], "Pa");
        // 1000 rpm: 2 N·m/kPa through (40, 20); 2000 rpm: 2 N·m/kPa through (30, 10)
        assert_eq!(torque.values[0], vec![20.0, 30.0]);
        assert_eq!(torque.values[1], vec![40.0, 50.0]);
        assert_eq!(torque.values[2], vec![80.0, 90.0]);
        // 1000 rpm: 1°/kPa through (40, 10); 2000 rpm: through (30, 10); at 70 kPa 40° and
        // 50° by the end segments, held at the mapped 30°
        let throttle = &maps[1];
        assert_eq!(throttle.name, "throttle_deg_over_map");
        assert_eq!(throttle.values[0], vec![10.0, 20.0]);
        assert_eq!(throttle.values[1], vec![20.0, 30.0]);
        assert_eq!(throttle.values[2], vec![30.0, 30.0]);

        let mut falling = rows.clone();
        falling[3][map_column("map_pa")] = 20e3;
        let (maps, left, _) = map_dcm_over(&axis, &quantities(), &falling);
        assert_eq!(maps.len(), 1);
        assert_eq!(maps[0].name, "torque_nm_over_map");
        assert_eq!(left.len(), 1);
        let (name, why) = &left[0];
        assert_eq!(name, "throttle_deg_over_map");
        assert!(
            why.as_deref()
                .unwrap()
                .contains("does not rise with the throttle at 2000 rev/min"),
            "{why:?}"
        );
    }

    /// The relative load: 100% where a cylinder of V_s holds V_s·ρ_0 of air, ρ_0 at 101325 Pa
    /// and 273.15 K by the ideal gas (1.2923 kg/m³ for R = 287.05 J/(kg·K)).
    #[test]
    fn the_relative_load_is_the_charge_against_the_standard_density() {
        let (swept, r_air): (f64, f64) = (5e-4, 287.05);
        let density = 101_325.0 / (r_air * 273.15);
        assert!((density - 1.2923).abs() < 1e-4);
        let mut r = row(1000.0, 10.0, 50e3, 10.0);
        r[map_column("air_mass_kg_per_cycle")] = 0.5 * swept * density;
        let load = relative_load(swept, r_air)(&r);
        assert!((load - 50.0).abs() < 1e-12, "{load}");
    }
}
