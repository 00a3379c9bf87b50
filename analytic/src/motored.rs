//! A motored cylinder breathing through its valves: the control volume of
//! [`gas_exchange_rates`](crate::gas_exchange_rates) in one cylinder of the crank mechanism,
//! between an intake manifold and an exhaust held at fixed states, cycle after cycle, with the
//! per-cycle quantities a calibration engineer reads (inducted and trapped mass, volumetric
//! efficiency, IMEP gross and net, pumping loss, peak pressure) and the cycle's mass and energy
//! balances. Motored by default; with a [`Combustion`] the charge burns by a Wiebe heat
//! release (Eq. 2.9, corrected), turning fresh charge into burned gas of its own properties
//! (a two-component [`crate::Charge`]), whose share at intake closing is the residual
//! fraction.
//! Wall heat by Woschni's correlation, optional.

use crate::engine_cycle::{run_engine, EngineSettings, Intake};
use crate::error::AnalyticError;
use crate::flame::FlameSpeedScaling;
use crate::gas_exchange::{port_flow, Port, Reservoir};
use crate::knock::KnockModel;
use crate::mechanism::Mechanism;
use crate::search::Point;
use crate::sies::Valvetrain;
use crate::thermo::GasModel;
use std::f64::consts::PI;

/// The fraction of the charge burned a crank angle φ (rad) after the start of combustion, by
/// the Wiebe function x_b = 1 − exp(−a·(φ/Δθ)^(m+1)) for 0 ≤ φ ≤ Δθ (thesis Eq. 2.9,
/// corrected: it prints f_b = e^(α(…)^n), without the "1 −", the minus sign and the m + 1);
/// 0 before, and its value at Δθ after (the burn ends there).
///
/// ```
/// use vengine_analytic::wiebe_fraction;
/// let d = 50f64.to_radians();
/// assert_eq!(wiebe_fraction(0.0, d, 5.0, 2.0), 0.0);
/// // at the end: 1 − e^−5 = 0.993262
/// assert!((wiebe_fraction(d, d, 5.0, 2.0) - 0.993262).abs() < 1e-6);
/// // halfway with m = 2: 1 − exp(−5/8) = 0.464739
/// assert!((wiebe_fraction(0.5 * d, d, 5.0, 2.0) - 0.464739).abs() < 1e-6);
/// ```
pub fn wiebe_fraction(angle: f64, duration: f64, a: f64, m: f64) -> f64 {
    let x = (angle / duration).clamp(0.0, 1.0);
    1.0 - (-a * x.powf(m + 1.0)).exp()
}

/// dx_b/dφ of [`wiebe_fraction`] (1/rad): a·(m+1)/Δθ·(φ/Δθ)^m·exp(−a·(φ/Δθ)^(m+1)) while
/// burning, 0 outside [0, Δθ].
pub fn wiebe_rate(angle: f64, duration: f64, a: f64, m: f64) -> f64 {
    if !(0.0..=duration).contains(&angle) {
        return 0.0;
    }
    wiebe_hazard_and_rate(angle, duration, a, m).1
}

/// Inside the burn (0 ≤ φ ≤ Δθ): the Wiebe law's hazard ẋ_b/(1 − x_b) = a·(m+1)/Δθ·(φ/Δθ)^m
/// and its rate ẋ_b = hazard·(1 − x_b) (both 1/rad), from one power of φ/Δθ.
pub(crate) fn wiebe_hazard_and_rate(angle: f64, duration: f64, a: f64, m: f64) -> (f64, f64) {
    let x = angle / duration;
    let xm = x.powf(m);
    let hazard = a * (m + 1.0) / duration * xm;
    (hazard, hazard * (-a * xm * x).exp())
}

/// Woschni's heat-transfer coefficient h = 3.26·B^−0.2·p^0.8·T^−0.55·w^0.8 (W/(m²·K)), with
/// the bore B (m), the cylinder pressure p (here in Pa, converted to the correlation's kPa),
/// the gas temperature T (K) and the characteristic gas velocity w (m/s) (Woschni 1967, SAE
/// 670931; also in Heywood, Internal Combustion Engine Fundamentals, ch. 12).
///
/// ```
/// use vengine_analytic::woschni_coefficient;
/// // B = 72 mm, 20 bar, 700 K, 10 m/s: 3.26·0.072^−0.2·2000^0.8·700^−0.55·10^0.8 = 414.735
/// let h = woschni_coefficient(0.072, 20e5, 700.0, 10.0);
/// assert!((h - 414.735).abs() < 1e-3);
/// ```
pub fn woschni_coefficient(bore: f64, pressure: f64, temperature: f64, velocity: f64) -> f64 {
    woschni_with_bore_factor(3.26 * bore.powf(-0.2), pressure, temperature, velocity)
}

/// [`woschni_coefficient`] with its bore factor 3.26·B^−0.2 given (the time loop computes it
/// once): factor·exp(0.8·ln(p·w) − 0.55·ln T), p in kPa, two logarithms and one exponential
/// instead of three powers.
pub(crate) fn woschni_with_bore_factor(
    factor: f64,
    pressure: f64,
    temperature: f64,
    velocity: f64,
) -> f64 {
    factor * (0.8 * (pressure * 1e-3 * velocity).ln() - 0.55 * temperature.ln()).exp()
}

/// Heat transfer between the gas and the cylinder walls by Woschni's correlation
/// ([`woschni_coefficient`]) over the cylinder's exposed area (Ch. 4.6: head, piston crown and
/// the liner the piston uncovers): Q̇ = h·A·(T_wall − T). The characteristic velocity is
/// w = C₁·S̄_p + C₂·(V_s·T_r/(p_r·V_r))·max(p − p_mot, 0), with S̄_p the mean piston speed,
/// C₁ = 6.18 while a valve is open and 2.28 while both are shut, C₂ = 3.24e-3 m/(s·K) while
/// both are shut, (p_r, V_r, T_r) the state at intake closing and p_mot = p_r·(V_r/V)^γ(T_r)
/// the motored pressure from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallHeat {
    /// The walls' temperature (K), one for head, piston and liner, > 0.
    pub wall_temperature: f64,
}

/// What each combustion event releases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fuel {
    /// A fixed heat released per event (J), > 0: the Wiebe release scaled so that its
    /// fraction burned at Δθ releases exactly this, whatever gas leaves during the burn (the
    /// Otto comparisons' prescribed heat; a fuel's heat goes with the charge instead).
    Heat(f64),
    /// Fuel for the air inducted since the previous event at an air–fuel mass ratio, releasing
    /// its lower heating value (J/kg) times the fraction burned by Δθ (the combustion
    /// efficiency, 1 − e^−a). The heat goes with the fresh charge as it burns: gas that leaves
    /// the cylinder during the burn takes its fuel's heat with it.
    AirFuelRatio {
        /// Air–fuel mass ratio (14.7 stoichiometric for gasoline), > 0.
        ratio: f64,
        /// Lower heating value (J/kg; 43.4e6 for gasoline), > 0.
        lower_heating_value: f64,
    },
    /// Port injection through a wall film ([`WallWetting`]): each cylinder burns the fuel it
    /// inducted (what reached its port as vapour since its previous intake closing), as much
    /// of it as the air can burn (fresh mass / stoichiometric ratio), releasing the lower
    /// heating value times the fraction burned by Δθ, with the fresh charge as it burns (as
    /// [`Fuel::AirFuelRatio`]). The fuel injected is what the
    /// run's [`crate::Fueling`] decides (the ECU). Only [`crate::run_engine_fueled`] runs it.
    PortInjection {
        /// Lower heating value (J/kg), > 0.
        lower_heating_value: f64,
        /// Stoichiometric air–fuel ratio of the fuel, > 0.
        stoichiometric_ratio: f64,
        /// The port's wall film and when the injector fires.
        wall_wetting: WallWetting,
    },
}

/// The x–τ wall-wetting model of port fuel injection (thesis Eq. 2.6–2.8, corrected as
/// dm_ff/dt = X·ṁ_fi − m_ff/τ_f, ṁ_f = (1 − X)·ṁ_fi + m_ff/τ_f; Aquino, SAE 810494): a
/// fraction X of each injection lands in the port's film, which evaporates with the time
/// constant τ; the rest, and what evaporates, is vapour the cylinder inducts at its next
/// intake.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallWetting {
    /// X, the fraction of the injected fuel that wets the wall, in [0, 1).
    pub fraction: f64,
    /// τ_f, the film's evaporation time constant (s), > 0.
    pub time_constant: f64,
    /// The cylinder's cycle angle at which the injector fires (rad, [0, 4π)); 180° injects on
    /// a closed intake valve during the exhaust stroke.
    pub injection_angle: f64,
}

/// The charge's combustion: a Wiebe heat release once per cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combustion {
    /// Cycle angle at which burning starts (rad, [0, 4π)): 700° is 20° before firing TDC.
    pub start: f64,
    /// Burn duration Δθ (rad), in (0, 2π].
    pub duration: f64,
    /// Wiebe efficiency parameter a, > 0 (5: 99.3% burned at Δθ).
    pub wiebe_a: f64,
    /// Wiebe form factor m, ≥ 0 (2 is typical).
    pub wiebe_m: f64,
    /// What burns.
    pub fuel: Fuel,
    /// The burned gas's properties, of the working gas's kind: [`GasModel::burned_gas`] for a
    /// hydrocarbon at the mixture's λ, or the working gas itself (the burned gas then keeps
    /// the fresh charge's properties, as in the ideal Otto cycle).
    pub products: GasModel,
    /// The delay's and duration's scaling with the mixture each cycle burns; `None`: the start
    /// and duration as given. With it, `start` is still the burn's start at the reference
    /// mixture, the spark [`FlameSpeedScaling::ignition_delay`] before it, and each event's
    /// delay and duration are the reference's times [`FlameSpeedScaling::factor`] of the
    /// cylinder's mixture (its charge at the spark compressed to TDC, see
    /// [`FlameSpeedScaling::factor`]); a mixture without a flame, or whose burn would not end
    /// by the expansion's BDC, misfires (nothing burns; the fuel leaves unburned).
    pub flame_speed: Option<FlameSpeedScaling>,
    /// The end gas's autoignition, for each cycle's knock integral
    /// ([`CycleSummary::knock_integral`]); `None`: no knock prediction. Bookkeeping only: it
    /// changes no other figure.
    pub knock: Option<KnockModel>,
}

impl Combustion {
    /// The same burn started `before_tdc` (rad) before firing TDC: its start, a cycle angle in
    /// [0, 4π), is (4π − before_tdc) mod 4π (as [`mbt_spark`] returns the best one).
    ///
    /// ```
    /// use std::f64::consts::PI;
    /// use vengine_analytic::{Combustion, Fuel, GasModel};
    /// let burn = Combustion {
    ///     start: 0.0,
    ///     duration: 50f64.to_radians(),
    ///     wiebe_a: 5.0,
    ///     wiebe_m: 2.0,
    ///     fuel: Fuel::Heat(500.0),
    ///     products: GasModel::nasa_air(),
    ///     flame_speed: None,
    ///     knock: None,
    /// };
    /// // 20° before TDC is the cycle's 700°; 10° after it, 10°
    /// assert!((burn.started_before_tdc(20f64.to_radians()).start - 700f64.to_radians()).abs() < 1e-12);
    /// assert!((burn.started_before_tdc(-10f64.to_radians()).start - 10f64.to_radians()).abs() < 1e-12);
    /// ```
    pub fn started_before_tdc(self, before_tdc: f64) -> Self {
        Self {
            start: (4.0 * PI - before_tdc).rem_euclid(4.0 * PI),
            ..self
        }
    }
}

/// How the motored cylinder runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotoredSettings {
    /// Crank speed ω (rad/s), > 0.
    pub speed: f64,
    /// The intake manifold's state (its pressure is the MAP).
    pub manifold: Reservoir,
    /// The exhaust's state (back pressure and temperature).
    pub exhaust: Reservoir,
    /// Discharge coefficient C_D of both valve sets, (0, 1]: effective area C_D·A.
    pub discharge_coefficient: f64,
    /// Steps per 720° cycle, a multiple of 4 and at least 72 (as
    /// [`EngineSettings::steps_per_cycle`]).
    pub steps_per_cycle: usize,
    /// The integration's error control, > 0 (as [`EngineSettings::tolerance`]).
    pub tolerance: f64,
    /// Combustion, if the engine is fired; `None`: motored.
    pub combustion: Option<Combustion>,
    /// Heat transfer to the walls; `None`: adiabatic.
    pub wall_heat: Option<WallHeat>,
}

/// The cylinder after one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotoredStep {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Cycle angle at the step's end (rad, [0, 4π); 0 is firing TDC).
    pub cycle_angle: f64,
    /// Cylinder volume (m³).
    pub volume: f64,
    /// Cylinder pressure (Pa).
    pub pressure: f64,
    /// Gas temperature (K).
    pub temperature: f64,
    /// Gas mass (kg).
    pub mass: f64,
    /// Flow in through the intake valves (kg/s; negative: back into the manifold); where a
    /// valve opens or closes at the step's end, as it flows just after it (the next step's
    /// first stage).
    pub intake_flow: f64,
    /// Flow in through the exhaust valves (kg/s; negative: out to the exhaust, as usual), as
    /// the intake's is taken.
    pub exhaust_flow: f64,
    /// Net mass in through the intake valves since the cycle began, ∫ṁ_in·dt (kg).
    pub inducted_mass: f64,
    /// Work done by the gas on the piston since the cycle began, ∫p·dV (J).
    pub work: f64,
    /// Heat released into the gas since the cycle began (J): combustion plus the walls'
    /// (negative when the walls take more).
    pub heat: f64,
    /// Burned-gas mass fraction of the cylinder's gas.
    pub burned_fraction: f64,
}

/// One cycle's results.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CycleSummary {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Net mass in through the intake valves over the cycle (kg).
    pub inducted_mass: f64,
    /// Net mass out through the exhaust valves over the cycle (kg).
    pub exhausted_mass: f64,
    /// Mass in the cylinder when the intake valves close (kg); NaN if they never close.
    pub trapped_mass: f64,
    /// Inducted mass over the manifold density times the swept volume.
    pub volumetric_efficiency: f64,
    /// Net indicated mean effective pressure, ∮p·dV / V_s over 720° (Pa).
    pub imep_net: f64,
    /// Gross IMEP, over compression and expansion only (cycle angles 540°–720°–180°) (Pa).
    pub imep_gross: f64,
    /// Pumping mean effective pressure, gross − net (Pa; positive is a loss).
    pub pmep: f64,
    /// Peak cylinder pressure (Pa).
    pub peak_pressure: f64,
    /// Cycle angle of the peak (rad).
    pub peak_pressure_angle: f64,
    /// Cylinder mass change minus the net inflow, over the largest mass (a check; rounding).
    pub mass_balance: f64,
    /// Internal-energy change minus (enthalpy in + heat − work), over the largest m·c_v·T (a
    /// check; the integrator's error).
    pub energy_balance: f64,
    /// Heat released by combustion in this cycle's steps (J).
    pub heat_released: f64,
    /// Heat from the walls into the gas in this cycle's steps (J; negative: lost to them).
    pub wall_heat: f64,
    /// Fuel of the combustion event that started in this cycle (kg; 0 for a fixed heat or
    /// motored).
    pub fuel_mass: f64,
    /// Excess-air ratio λ of the event that started in this cycle: its fresh charge over
    /// its fuel times the stoichiometric ratio (port injection only; NaN otherwise).
    pub lambda: f64,
    /// Mass that blew by the rings into the crankcase over the cycle (kg; 0 without a
    /// crankcase).
    pub blow_by_mass: f64,
    /// Burned-gas mass fraction of the trapped charge when the intake valves close: the
    /// residual gas fraction (what the exhaust stroke left and what flowed back; 0 motored,
    /// NaN if the valves never close).
    pub residual_fraction: f64,
    /// Ignition delay of the event that sparked in this cycle, spark to burn start (rad;
    /// NaN if none sparked or it misfired): with [`Combustion::flame_speed`] the scaled one,
    /// else 0 (the combustion's start is then the burn's, any delay folded into it).
    pub ignition_delay: f64,
    /// Burn duration Δθ of the event that sparked in this cycle (rad; NaN if none sparked, if
    /// it had no fuel to burn, or if with [`Combustion::flame_speed`] the cycle's mixture
    /// misfired: no flame, or a burn that would not end by the expansion's BDC; then nothing
    /// burned).
    pub burn_duration: f64,
    /// Temperature of the gas the exhaust valves passed over the cycle, net of what flowed
    /// back (K; NaN if none left): the temperature at which that gas, of its mean burned
    /// fraction, holds its mean specific enthalpy ∫ṁ·h dt/∫ṁ dt, what it mixes to
    /// adiabatically downstream (the enthalpy-averaged, or cup-mixing, exhaust temperature).
    pub exhaust_temperature: f64,
    /// The knock integral ∫dt/τ(p, T_u) of the end gas (with [`Combustion::knock`]) over the
    /// window that ended in this cycle: from the intake valves' closing to the burn's end (to
    /// the next closing if nothing burned), τ the knock model's autoignition delay at the
    /// cylinder's pressure and the end gas's temperature T_u (the charge's until the burn
    /// starts, then its isentropic compression from there; a burn begun before the intake
    /// closes counts from the closing, its end gas compressed from the burn's start). At 1 or
    /// more the end gas autoignites before the flame consumes it: knock (Livengood and Wu).
    /// NaN without a knock model or a window ending in this cycle.
    pub knock_integral: f64,
    /// Cycle angle at which that window's knock integral reached 1 (rad): the knock's onset;
    /// NaN if it did not.
    pub knock_onset_angle: f64,
    /// Whether that onset came before the burn started, while the end gas was the whole
    /// charge: not the end gas knocking ahead of a flame but the charge autoigniting in
    /// compression (or in the ignition delay), which retarding the spark does not prevent.
    /// False where there was no onset.
    pub knock_before_burn: bool,
}

/// Runs `cycles` motored cycles of one cylinder of `mechanism` (its volume, rate and stroke)
/// breathing through `valves` (geometric flow areas against cycle angle and speed) under
/// `settings`, with `gas` as the working fluid throughout, calling `record` after every step.
///
/// The cylinder starts at firing TDC full of exhaust-state gas (burned when fired). Per step:
/// the first law of a two-component charge ([`charge_rates`](crate::charge_rates): dm/dt = ṁ_in + ṁ_ex,
/// dm_b/dt from the flows and the burn, m·c_v·dT/dt = Σ ṁ·(h − u) − p·V̇ + Q̇ − m·(u_b −
/// u_f)·dx_b/dt), by classical Runge–Kutta in time at constant speed, together with the
/// cumulative flows, enthalpy and work. The intake gives fresh charge, except that gas the
/// cylinder pushed back into the intake port returns first with its own burned fraction (plug
/// flow; it comes back at the manifold's temperature); the exhaust gives burned gas. A step is
/// split where a burn starts or ends and where the port's pushed-back gas runs out, the two
/// jumps in what the equations are fed.
pub fn motored_cycles(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    mut record: impl FnMut(&MotoredStep),
) -> Result<Vec<CycleSummary>, AnalyticError> {
    let s = settings;
    let engine = EngineSettings {
        speed: s.speed,
        intake: Intake::Fixed(s.manifold),
        exhaust: s.exhaust,
        discharge_coefficient: s.discharge_coefficient,
        steps_per_cycle: s.steps_per_cycle,
        tolerance: s.tolerance,
        combustion: s.combustion,
        wall_heat: s.wall_heat,
        crankcase: None,
        crankshaft: None,
        ramp: None,
        exhaust_volume: None,
    };
    let run = run_engine(
        gas,
        mechanism,
        &[0.0],
        valves,
        &engine,
        &|_| 0.0,
        cycles,
        |step| record(&step.cylinders[0]),
    )?;
    Ok(run.into_iter().map(|c| c.cylinders[0]).collect())
}

/// The spark timing of maximum brake torque (MBT): the start of combustion, in crank angle
/// before firing TDC (rad), within `range` (rad before TDC, low to high), that maximises the
/// net IMEP of the last of `cycles` cycles run with `settings` (which must have a
/// [`Combustion`]; its start is replaced), found to within 0.05° (IMEP against spark is
/// unimodal for a Wiebe burn) by Brent's minimiser: golden section's guarantee, with
/// parabolic steps where IMEP is smooth (7.7 runs of the cycles on average over the built-in
/// engine's default map, 6–14, against golden section's 17). Returns (spark before TDC (rad),
/// that IMEP (Pa)), the IMEP of a run at that spark.
pub fn mbt_spark(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    range: (f64, f64),
) -> Result<(f64, f64), AnalyticError> {
    let (best, last) = mbt_run(gas, mechanism, valves, settings, cycles, range)?;
    Ok((best, last.imep_net))
}

/// [`mbt_spark`]'s search, returning the spark and the last cycle of its run.
fn mbt_run(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    (lo, hi): (f64, f64),
) -> Result<(f64, CycleSummary), AnalyticError> {
    if settings.combustion.is_none() {
        return Err(AnalyticError::OutOfRange {
            parameter: "combustion",
            value: f64::NAN,
            reason: "MBT needs a fired engine".into(),
        });
    }
    if !(lo.is_finite() && hi.is_finite() && lo < hi && hi - lo <= 2.0 * PI) {
        return Err(AnalyticError::OutOfRange {
            parameter: "spark_range",
            value: hi - lo,
            reason: "needs finite bounds, low below high, at most 360° apart".into(),
        });
    }
    let mut runs = Vec::new();
    // the largest IMEP, the smallest −IMEP
    let (best, _) = crate::search::minimum(
        |before_tdc| {
            let last = last_cycle_at(gas, mechanism, valves, settings, cycles, before_tdc)?;
            runs.push((before_tdc, last));
            Ok::<_, AnalyticError>(-last.imep_net)
        },
        (lo, hi),
        MBT_TOLERANCE,
    )?;
    let i = runs.iter().rposition(|r| r.0 == best).expect("evaluated");
    Ok(runs.swap_remove(i))
}

/// The last of `cycles` (at least 1) cycles run with `settings`' combustion (which it must
/// have) sparked `before_tdc` (rad) before firing TDC.
fn last_cycle_at(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    before_tdc: f64,
) -> Result<CycleSummary, AnalyticError> {
    let mut s = *settings;
    s.combustion = s.combustion.map(|c| c.started_before_tdc(before_tdc));
    Ok(
        *motored_cycles(gas, mechanism, valves, &s, cycles.max(1), |_| {})?
            .last()
            .expect("at least one cycle"),
    )
}

/// The knock-limited spark: the later of MBT and the borderline spark, where the knock
/// integral ([`CycleSummary::knock_integral`]) of the last of `cycles` cycles reaches 1.
/// `settings` must have a [`Combustion`] with a [`Combustion::knock`] model; `range` (rad
/// before TDC, low to high) is where the spark may go, as for [`mbt_spark`]. MBT is found
/// first ([`mbt_spark`]); if its cycle knocks (an integral of 1 or more), the borderline is
/// bracketed between the range's latest spark and MBT to within 0.05° by the ITP method (the
/// knock integral grows with the spark's advance), and the bracket's later end taken: a spark
/// that does not knock, within 0.05° of one that does. With a knock margin
/// ([`KnockModel::spark_margin`]) each spark's knock is judged by its cycle sparked the margin
/// earlier: the spark returned is MBT where MBT plus the margin does not knock, else the
/// borderline less the margin (0.05° short of it), no later than the range's latest. Needs
/// `cycles` of at least 2: a cycle's knock integral is the window from the intake's closing in
/// the cycle before.
///
/// Returns the spark chosen and MBT (rad before TDC), and the last cycles at each. If the
/// engine knocks even at the range's latest spark (plus the margin), that spark is returned;
/// without a margin its cycle's knock integral of 1 or more says so.
pub fn knock_limited_spark(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    range: (f64, f64),
) -> Result<KnockLimitedSpark, AnalyticError> {
    if settings.combustion.and_then(|c| c.knock).is_none() {
        return Err(AnalyticError::OutOfRange {
            parameter: "knock",
            value: f64::NAN,
            reason: "the knock-limited spark needs a combustion with a knock model".into(),
        });
    }
    if cycles < 2 {
        return Err(AnalyticError::OutOfRange {
            parameter: "cycles",
            value: cycles as f64,
            reason: "the knock integral needs at least 2 cycles (its window opens in the one \
                     before)"
                .into(),
        });
    }
    let (mbt, at_mbt) = mbt_run(gas, mechanism, valves, settings, cycles, range)?;
    let (knock, margin) = knock_with_margin(gas, mechanism, valves, settings, cycles);
    // the spark's own last cycle, from its run `margin` earlier
    let limited = |spark: f64, earlier: CycleSummary| -> Result<_, AnalyticError> {
        Ok(KnockLimitedSpark {
            spark_before_tdc: spark,
            mbt_before_tdc: mbt,
            cycle: if margin == 0.0 {
                earlier
            } else {
                last_cycle_at(gas, mechanism, valves, settings, cycles, spark)?
            },
            mbt_cycle: at_mbt,
        })
    };
    let excess_at_mbt = if margin == 0.0 {
        knock_excess(&at_mbt)?
    } else {
        knock(mbt)?.0
    };
    if excess_at_mbt < 0.0 {
        return Ok(KnockLimitedSpark {
            spark_before_tdc: mbt,
            mbt_before_tdc: mbt,
            cycle: at_mbt,
            mbt_cycle: at_mbt,
        });
    }
    let latest = range.0;
    let (excess_late, at_latest) = knock(latest)?;
    if excess_late >= 0.0 {
        return limited(latest, at_latest);
    }
    let (spark, cycle) = knock_borderline(
        knock,
        (latest, excess_late, at_latest),
        (mbt, excess_at_mbt),
    )?;
    limited(spark, cycle)
}

/// A spark's knock (rad before TDC, to its excess I − 1 and last cycle) as the knock-limited
/// spark's search sees it: the cycle sparked the combustion's knock margin
/// ([`KnockModel::spark_margin`]) earlier, so that a spark whose excess is below zero keeps
/// that margin from the borderline. With the margin (0 without a knock model).
fn knock_with_margin<'a>(
    gas: &'a GasModel,
    mechanism: &'a Mechanism,
    valves: &'a dyn Valvetrain,
    settings: &'a MotoredSettings,
    cycles: usize,
) -> (
    impl Fn(f64) -> Result<(f64, CycleSummary), AnalyticError> + Copy + 'a,
    f64,
) {
    let margin = settings
        .combustion
        .and_then(|c| c.knock)
        .map_or(0.0, |k| k.spark_margin);
    let knock = move |before_tdc: f64| -> Result<(f64, CycleSummary), AnalyticError> {
        let last = last_cycle_at(
            gas,
            mechanism,
            valves,
            settings,
            cycles,
            before_tdc + margin,
        )?;
        Ok((knock_excess(&last)?, last))
    };
    (knock, margin)
}

/// The knock integral's excess over 1 of a cycle, which must have one.
fn knock_excess(last: &CycleSummary) -> Result<f64, AnalyticError> {
    if last.knock_integral.is_finite() {
        Ok(last.knock_integral - 1.0)
    } else {
        Err(AnalyticError::NotFinite {
            parameter: "knock_integral",
            value: last.knock_integral,
        })
    }
}

/// The knock borderline between a spark `late` (rad before TDC, with its excess I − 1 below
/// zero and its last cycle) that does not knock and an earlier `early` (with its excess, zero
/// or above) that does, `knock` giving a spark's excess and last cycle: the later end of an
/// ITP bracket no wider than 0.05°, a spark that does not knock, with its last cycle.
fn knock_borderline(
    mut knock: impl FnMut(f64) -> Result<(f64, CycleSummary), AnalyticError>,
    (late, excess_late, at_late): (f64, f64, CycleSummary),
    early: Point,
) -> Result<(f64, CycleSummary), AnalyticError> {
    let mut runs = Vec::new();
    // the bracket's later end is the side that does not knock
    let ((spark, _), _) = crate::search::bracket(
        |before_tdc| {
            let (excess, last) = knock(before_tdc)?;
            runs.push((before_tdc, last));
            Ok::<_, AnalyticError>(excess)
        },
        (late, excess_late),
        early,
        MBT_TOLERANCE,
    )?;
    let cycle = match runs.iter().rposition(|r| r.0 == spark) {
        Some(i) => runs.swap_remove(i).1,
        None => at_late,
    };
    Ok((spark, cycle))
}

/// The knock borderline near a spark again after the manifold pressure moved: `(spark, at)`
/// is the spark (rad before TDC) and its last cycle at `settings`' pressure, and
/// `(latest, mbt)` the sparks it may go between; knock is as the search sees it, with the
/// margin ([`knock_with_margin`]). Where the spark now knocks it is retarded, 0.2° and then
/// doubling, until it does not (or to `latest`, kept where even that knocks); where it does
/// not knock and a spark 0.05° earlier does not either, it is advanced, 0.05° and then
/// doubling, until one knocks (or to MBT, kept where MBT does not); the borderline is then
/// bracketed between the last two ([`knock_borderline`]). The new spark, or None where
/// `spark` still is the knock-limited one: not knocking with a spark 0.05° earlier that does,
/// or MBT not knocking, or `latest` knocking.
#[allow(clippy::too_many_arguments)]
fn knock_borderline_near(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    (latest, mbt): (f64, f64),
    (spark, at): (f64, CycleSummary),
) -> Result<Option<f64>, AnalyticError> {
    let (knock, margin) = knock_with_margin(gas, mechanism, valves, settings, cycles);
    let (excess, cycle) = if margin == 0.0 {
        (knock_excess(&at)?, at)
    } else {
        knock(spark)?
    };
    if excess >= 0.0 {
        if spark <= latest {
            return Ok(None);
        }
        let (mut early, mut step) = ((spark, excess), 4.0 * MBT_TOLERANCE);
        loop {
            let late = (early.0 - step).max(latest);
            let (excess, cycle) = knock(late)?;
            if excess < 0.0 {
                return Ok(Some(
                    knock_borderline(knock, (late, excess, cycle), early)?.0,
                ));
            }
            if late == latest {
                return Ok(Some(latest));
            }
            (early, step) = ((late, excess), 2.0 * step);
        }
    }
    if spark >= mbt {
        return Ok(None);
    }
    let (mut late, mut step) = ((spark, excess, cycle), MBT_TOLERANCE);
    loop {
        let early = (late.0 + step).min(mbt);
        let (excess, cycle) = knock(early)?;
        if excess >= 0.0 {
            if late.0 == spark && step == MBT_TOLERANCE {
                return Ok(None);
            }
            return Ok(Some(knock_borderline(knock, late, (early, excess))?.0));
        }
        if early == mbt {
            return Ok(Some(mbt));
        }
        (late, step) = ((early, excess, cycle), 2.0 * step);
    }
}

/// What [`knock_limited_spark`] finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnockLimitedSpark {
    /// The spark chosen (rad before TDC): MBT, or the borderline where MBT knocks.
    pub spark_before_tdc: f64,
    /// MBT (rad before TDC).
    pub mbt_before_tdc: f64,
    /// The last cycle at the spark chosen.
    pub cycle: CycleSummary,
    /// The last cycle at MBT (the same as `cycle` where MBT does not knock): what the knock
    /// costs.
    pub mbt_cycle: CycleSummary,
}

/// What [`steady_operating_point`] solves the manifold pressure to (Pa): the pressure it
/// returns lies within 0.5 Pa of where the throttle's flow equals the cylinders' draw.
const PRESSURE_TOLERANCE: f64 = 0.5;

/// How many times [`steady_operating_point`] finds the knock borderline again after the
/// manifold pressure moved, at most.
const KNOCK_PASSES: usize = 4;

/// What [`mbt_spark`] finds MBT to (rad): the spark it returns lies within 0.05° of the
/// maximum of a unimodal IMEP.
const MBT_TOLERANCE: f64 = 0.05 * PI / 180.0;

/// Chen–Flynn friction mean effective pressure, FMEP = A + B·p_max + C·S̄_p + D·S̄_p² (Pa), from
/// the cycle's peak pressure p_max (Pa) and the mean piston speed S̄_p (m/s) (Chen and Flynn,
/// SAE 650733). The coefficients are the engine's, fitted to its motoring or strip tests:
/// A (Pa), B (–), C (Pa·s/m), D (Pa·s²/m²).
///
/// ```
/// use vengine_analytic::chen_flynn_fmep;
/// // A = 0.4 bar, B = 0.005, C = 0.09 bar·s/m, D = 0.0009 bar·s²/m², 60 bar peak, 10 m/s:
/// // 0.4 + 0.3 + 0.9 + 0.09 = 1.69 bar
/// let f = chen_flynn_fmep([0.4e5, 0.005, 0.09e5, 0.0009e5], 60e5, 10.0);
/// assert!((f - 1.69e5).abs() < 1e-6);
/// ```
pub fn chen_flynn_fmep(coefficients: [f64; 4], peak_pressure: f64, mean_piston_speed: f64) -> f64 {
    let [a, b, c, d] = coefficients;
    a + b * peak_pressure + c * mean_piston_speed + d * mean_piston_speed * mean_piston_speed
}

/// Specific fuel consumption (kg/J): the fuel a cylinder takes a cycle, `fuel` (kg), over the
/// work it gives for it, `mean_effective_pressure` (Pa) × `swept_volume` (m³) — brake for a
/// brake MEP (BSFC), indicated for an indicated one (ISFC): sfc = m_f/(MEP·V_s); NaN where
/// the work is not positive (no power to charge the fuel to). 1 kg/J is 3.6e9 g/kWh.
///
/// ```
/// use vengine_analytic::specific_fuel_consumption;
/// // 30 mg for 10 bar over 0.5 L: 3e-5/500 J = 6e-8 kg/J, 216 g/kWh
/// let sfc = specific_fuel_consumption(30e-6, 10e5, 0.5e-3);
/// assert!((sfc * 3.6e9 - 216.0).abs() < 1e-9);
/// assert!(specific_fuel_consumption(30e-6, -1e5, 0.5e-3).is_nan());
/// ```
pub fn specific_fuel_consumption(
    fuel: f64,
    mean_effective_pressure: f64,
    swept_volume: f64,
) -> f64 {
    let work = mean_effective_pressure * swept_volume;
    if work > 0.0 {
        fuel / work
    } else {
        f64::NAN
    }
}

/// One steady operating point of an engine of identical cylinders behind a throttle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// The manifold pressure at which the throttle passes what the cylinders draw (Pa).
    pub manifold_pressure: f64,
    /// The spark used, before TDC (rad): MBT when searched, or with a knock model the
    /// knock-limited spark ([`knock_limited_spark`]).
    pub spark_before_tdc: f64,
    /// MBT, before TDC (rad; NaN when not searched).
    pub mbt_before_tdc: f64,
    /// Relative change of the inducted mass from the second-last cycle to the last at the
    /// solved point: the cycle-to-cycle convergence.
    pub convergence: f64,
    /// The last cycle at the solved point (one cylinder).
    pub cycle: CycleSummary,
}

/// The steady state of `cylinders` identical cylinders breathing through a throttle of
/// effective area `throttle_area` (C_D·A_th, m²) from `ambient`, at the speed and with the
/// combustion of `settings` (its manifold is replaced by the solved one at the ambient
/// temperature): the manifold pressure p_m where the steady orifice flow through the throttle
/// equals the cylinders' mean draw, cylinders × inducted mass per cycle / cycle time, to within
/// 0.5 Pa (the throttle's flow falls and the cylinders' draw rises with p_m, so the root is
/// unique). The search starts where the throttle's flow meets a draw proportional to p_m from
/// its value at ambient, widens a bracket from there, and closes it by the ITP method
/// (bisection's guarantee in at most one evaluation more; over the built-in engine's default
/// map both solves of a point at MBT took 10.6 runs of the cycles on average, 7–15, against
/// bisection's 37). Each evaluation runs `cycles` cycles of the one-cylinder model
/// from its start, so the point does not depend on the search's path. With `mbt_range` the
/// spark is then set to MBT at the solved pressure ([`mbt_spark`]), or where the combustion
/// has a knock model to the knock-limited spark ([`knock_limited_spark`]: MBT, or where MBT
/// knocks the borderline), and the pressure solved again at that spark (one pass of each;
/// with a knock model, more where the pressure's move leaves the point knocking or not
/// knocking 0.05° earlier either: the borderline found again near the spark at the new
/// pressure and the pressure solved again, at most four times, until the spark is its own
/// pressure's knock-limited one — an error if it is not by then).
///
/// An error too where the cylinders push more back out through the intake than they draw
/// even at ambient manifold pressure (a long intake closing at a crawl: the built-in engine's
/// cams at 100 rev/min): the throttle would have to flow backwards, which is not modelled.
///
/// A quasi-steady map point: the manifold is taken as steady over the cycle (its pulsation is
/// what [`crate::breathe`] models).
#[allow(clippy::too_many_arguments)]
pub fn steady_operating_point(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    throttle_area: f64,
    ambient: Reservoir,
    cylinders: usize,
    cycles: usize,
    mbt_range: Option<(f64, f64)>,
) -> Result<OperatingPoint, AnalyticError> {
    if !(throttle_area.is_finite() && throttle_area > 0.0) {
        return Err(AnalyticError::OutOfRange {
            parameter: "throttle_area",
            value: throttle_area,
            reason: "must be positive".into(),
        });
    }
    let cycles = cycles.max(2);
    let cycle_time = 4.0 * PI / settings.speed;
    let at = |pressure: f64, s: &MotoredSettings| -> Result<Vec<CycleSummary>, AnalyticError> {
        let mut s = *s;
        s.manifold = Reservoir {
            pressure,
            temperature: ambient.temperature,
        };
        motored_cycles(gas, mechanism, valves, &s, cycles, |_| {})
    };
    let throttle = Port {
        effective_area: throttle_area,
        reservoir: ambient,
    };
    let (lowest, highest) = (1e-3 * ambient.pressure, ambient.pressure);
    // p_m and its run, from a first estimate `start` (Pa) and the excess' slope there
    // (kg/(s·Pa)): excess(p) = throttle flow − cylinders' draw falls in p, so its sign says
    // which way the root lies
    let solve = |s: &MotoredSettings,
                 start: f64,
                 slope: f64|
     -> Result<(f64, Vec<CycleSummary>), AnalyticError> {
        let mut runs: Vec<(f64, Vec<CycleSummary>)> = Vec::new();
        let mut excess = |p: f64| -> Result<f64, AnalyticError> {
            let flow = port_flow(gas, ambient.temperature, p, &throttle)?;
            let run = at(p, s)?;
            let drawn = cylinders as f64 * run.last().expect("cycles").inducted_mass / cycle_time;
            if !drawn.is_finite() {
                // the search's comparisons must not meet a NaN
                return Err(AnalyticError::NotFinite {
                    parameter: "inducted_mass",
                    value: drawn,
                });
            }
            runs.push((p, run));
            Ok(flow - drawn)
        };
        // a bracket widened from the estimate until the sign changes: the first step a third
        // past where the slope puts the root, then doubling
        let (mut near, mut f_near) = (start, excess(start)?);
        let mut step = (1.3 * f_near / slope).abs().max(2.0 * PRESSURE_TOLERANCE);
        let pressure = loop {
            if f_near == 0.0 {
                break near;
            }
            let towards = if f_near > 0.0 { 1.0 } else { -1.0 };
            let far = (near + towards * step).clamp(lowest, highest);
            if far == near && near == highest {
                // the throttle passes nothing at ambient, so the cylinders push gas back out
                // through the intake on balance (a late intake closing at a crawl): no steady
                // pressure at or below ambient, and the throttle's reverse flow is not modelled
                return Err(AnalyticError::OutOfRange {
                    parameter: "inducted_mass",
                    value: -f_near * cycle_time / cylinders as f64,
                    reason: "the cylinders push more back out through the intake than they draw, even at ambient manifold pressure: no steady point (reverse flow through the throttle is not modelled)".into(),
                });
            }
            if far == near {
                return Err(AnalyticError::OutOfRange {
                    parameter: "manifold_pressure",
                    value: near,
                    reason: format!(
                        "the cylinders draw more than the throttle passes even at {lowest:.0} Pa"
                    ),
                });
            }
            let f_far = excess(far)?;
            if f_far == 0.0 || (f_far > 0.0) != (f_near > 0.0) {
                let (low, high) = if near < far {
                    ((near, f_near), (far, f_far))
                } else {
                    ((far, f_far), (near, f_near))
                };
                break crate::search::root(&mut excess, low, high, PRESSURE_TOLERANCE)?;
            }
            (near, f_near) = (far, f_far);
            step *= 2.0;
        };
        // the run at the pressure found: the root finder returns a point it evaluated
        let i = runs
            .iter()
            .rposition(|r| r.0 == pressure)
            .expect("evaluated");
        Ok((pressure, runs.swap_remove(i).1))
    };
    // the first estimate: the draw taken as proportional to p_m from its value at ambient
    // (a volumetric efficiency independent of load), where it meets the throttle's flow
    let mut s = *settings;
    let drawn =
        cylinders as f64 * at(highest, &s)?.last().expect("cycles").inducted_mass / cycle_time;
    let model = |p: f64| -> Result<f64, AnalyticError> {
        Ok(port_flow(gas, ambient.temperature, p, &throttle)? - drawn * p / highest)
    };
    // the model's slope, for the first step from its root
    let model_slope = |p: f64| -> Result<f64, AnalyticError> {
        let h = 1e-4 * highest;
        let (a, b) = ((p - h).max(lowest), (p + h).min(highest));
        Ok((model(b)? - model(a)?) / (b - a))
    };
    // with the valves shut (nothing drawn) the search ends at ambient at once; a throttle
    // that passes less than the model draws even at the lowest pressure starts there
    let estimate = if drawn > 0.0 {
        let (low, high) = ((lowest, model(lowest)?), (highest, model(highest)?));
        if low.1 > 0.0 {
            crate::search::root(&model, low, high, PRESSURE_TOLERANCE)?
        } else {
            lowest
        }
    } else {
        highest
    };
    let (mut pressure, mut run) = solve(&s, estimate, model_slope(estimate)?)?;
    let (mut mbt, mut searched) = (f64::NAN, None);
    if let (Some(range), Some(c)) = (mbt_range, s.combustion) {
        let mut at_map = s;
        at_map.manifold = Reservoir {
            pressure,
            temperature: ambient.temperature,
        };
        let mut spark = if c.knock.is_some() {
            let limited = knock_limited_spark(gas, mechanism, valves, &at_map, cycles, range)?;
            mbt = limited.mbt_before_tdc;
            limited.spark_before_tdc
        } else {
            mbt = mbt_spark(gas, mechanism, valves, &at_map, cycles, range)?.0;
            mbt
        };
        s.combustion = Some(c.started_before_tdc(spark));
        // the spark moves the draw a little: from the pressure at the spark before
        (pressure, run) = solve(&s, pressure, model_slope(pressure)?)?;
        // the knock-limited spark was found at the pressure before, and the pressure's move
        // shifts its borderline: where the point now knocks, or does not knock 0.05° earlier
        // either, the borderline is found again at the new pressure near the spark, and the
        // pressure solved at that spark, until the point's spark is its own pressure's
        // knock-limited one (the pressure moves by a few pascals a pass)
        let mut passes = 0;
        while c.knock.is_some() {
            at_map.manifold.pressure = pressure;
            let last = *run.last().expect("cycles");
            let Some(moved) = knock_borderline_near(
                gas,
                mechanism,
                valves,
                &at_map,
                cycles,
                (range.0, mbt),
                (spark, last),
            )?
            else {
                break;
            };
            passes += 1;
            if passes > KNOCK_PASSES {
                return Err(AnalyticError::OutOfRange {
                    parameter: "knock_limited_spark",
                    value: spark,
                    reason: format!(
                        "the spark and the manifold pressure did not settle on the knock \
                         borderline in {KNOCK_PASSES} passes"
                    ),
                });
            }
            spark = moved;
            s.combustion = Some(c.started_before_tdc(spark));
            (pressure, run) = solve(&s, pressure, model_slope(pressure)?)?;
        }
        searched = Some(spark);
    }
    let (last, before) = (run[run.len() - 1], run[run.len() - 2]);
    // the spark searched as found (not through its cycle angle and back, which rounds)
    let spark_before_tdc = searched.unwrap_or_else(|| {
        s.combustion
            .map_or(f64::NAN, |c| (4.0 * PI - c.start).rem_euclid(4.0 * PI))
    });
    Ok(OperatingPoint {
        manifold_pressure: pressure,
        spark_before_tdc,
        mbt_before_tdc: mbt,
        convergence: ((last.inducted_mass - before.inducted_mass) / last.inducted_mass).abs(),
        cycle: last,
    })
}
