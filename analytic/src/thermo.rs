//! Working-gas properties with variable specific heats and the isentropic step (thesis Ch. 8).
//!
//! Per unit mass, SI: cp, cv, R in J/(kg·K); h, u in J/kg; the entropy function
//! s°(T) = ∫ cp/T dT in J/(kg·K). Enthalpy and entropy references are those of each data set;
//! only differences are meaningful across models.

/// Universal gas constant (J/(mol·K)), CODATA 2018 exact.
pub const UNIVERSAL_GAS_CONSTANT: f64 = 8.314_462_618;

/// NASA 7-coefficient polynomials of one species over two temperature ranges:
/// cp/R = a1 + a2·T + a3·T² + a4·T³ + a5·T⁴, h/(R·T) = a1 + a2·T/2 + … + a5·T⁴/5 + a6/T,
/// s°/R = a1·ln T + a2·T + a3·T²/2 + a4·T³/3 + a5·T⁴/4 + a7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NasaSpecies {
    /// Name.
    pub name: &'static str,
    /// Molar mass (kg/mol).
    pub molar_mass: f64,
    /// Coefficients below `common` temperature.
    pub low: [f64; 7],
    /// Coefficients above it.
    pub high: [f64; 7],
    /// The temperature joining the two ranges (K).
    pub common: f64,
    /// Lowest temperature of the data (K).
    pub min: f64,
    /// Highest temperature of the data (K).
    pub max: f64,
}

/// GRI-Mech 3.0 thermodynamic data (Smith, Golden, Frenklach et al., University of California,
/// Berkeley, http://combustion.berkeley.edu/gri-mech/), the NASA 7-coefficient form.
pub const NITROGEN: NasaSpecies = NasaSpecies {
    name: "N2",
    molar_mass: 28.0134e-3,
    low: [
        3.298677,
        1.4082404e-3,
        -3.963222e-6,
        5.641515e-9,
        -2.444854e-12,
        -1020.8999,
        3.950372,
    ],
    high: [
        2.92664,
        1.4879768e-3,
        -5.68476e-7,
        1.0097038e-10,
        -6.753351e-15,
        -922.7977,
        5.980528,
    ],
    common: 1000.0,
    min: 300.0,
    max: 5000.0,
};

/// O₂, GRI-Mech 3.0 (see [`NITROGEN`]).
pub const OXYGEN: NasaSpecies = NasaSpecies {
    name: "O2",
    molar_mass: 31.9988e-3,
    low: [
        3.78245636,
        -2.99673416e-3,
        9.84730201e-6,
        -9.68129509e-9,
        3.24372837e-12,
        -1063.94356,
        3.65767573,
    ],
    high: [
        3.28253784,
        1.48308754e-3,
        -7.57966669e-7,
        2.09470555e-10,
        -2.16717794e-14,
        -1088.45772,
        5.45323129,
    ],
    common: 1000.0,
    min: 200.0,
    max: 3500.0,
};

/// Ar: a monatomic gas, cp/R = 5/2 exactly; enthalpy and entropy constants of NASA CEA
/// (McBride, Zehe, Gordon 2002, NASA/TP-2002-211556).
pub const ARGON: NasaSpecies = NasaSpecies {
    name: "Ar",
    molar_mass: 39.948e-3,
    low: [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.37967491],
    high: [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.37967491],
    common: 1000.0,
    min: 200.0,
    max: 6000.0,
};

/// CO₂, GRI-Mech 3.0 (see [`NITROGEN`]).
pub const CARBON_DIOXIDE: NasaSpecies = NasaSpecies {
    name: "CO2",
    molar_mass: 44.0095e-3,
    low: [
        2.35677352,
        8.98459677e-3,
        -7.12356269e-6,
        2.45919022e-9,
        -1.43699548e-13,
        -48371.9697,
        9.90105222,
    ],
    high: [
        3.85746029,
        4.41437026e-3,
        -2.21481404e-6,
        5.23490188e-10,
        -4.72084164e-14,
        -48759.166,
        2.27163806,
    ],
    common: 1000.0,
    min: 200.0,
    max: 3500.0,
};

impl NasaSpecies {
    fn coefficients(&self, t: f64) -> &[f64; 7] {
        if t < self.common {
            &self.low
        } else {
            &self.high
        }
    }

    /// cp/R (dimensionless) at T (K).
    pub fn cp_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * a[4])))
    }

    /// h/R (K) at T (K).
    pub fn h_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        t * (a[0] + t * (a[1] / 2.0 + t * (a[2] / 3.0 + t * (a[3] / 4.0 + t * a[4] / 5.0)))) + a[5]
    }

    /// s°/R (dimensionless) at T (K).
    pub fn s_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] * t.ln() + t * (a[1] + t * (a[2] / 2.0 + t * (a[3] / 3.0 + t * a[4] / 4.0))) + a[6]
    }
}

/// A gas of fixed composition from NASA polynomials, by mole fractions.
#[derive(Debug, Clone, PartialEq)]
pub struct NasaMixture {
    species: Vec<(NasaSpecies, f64)>,
    molar_mass: f64,
}

impl NasaMixture {
    /// Dry air: N₂ 0.78084, O₂ 0.20946, Ar 0.00934, CO₂ 0.00042 by volume (normalised).
    pub fn dry_air() -> Self {
        Self::new(&[
            (NITROGEN, 0.78084),
            (OXYGEN, 0.20946),
            (ARGON, 0.00934),
            (CARBON_DIOXIDE, 0.00042),
        ])
    }

    /// A mixture of `species` with mole fractions (normalised to sum 1; each ≥ 0).
    pub fn new(species: &[(NasaSpecies, f64)]) -> Self {
        let total: f64 = species.iter().map(|(_, x)| x.max(0.0)).sum();
        let species: Vec<(NasaSpecies, f64)> = species
            .iter()
            .map(|(s, x)| (*s, x.max(0.0) / total))
            .collect();
        let molar_mass = species.iter().map(|(s, x)| x * s.molar_mass).sum();
        Self {
            species,
            molar_mass,
        }
    }

    /// Molar mass (kg/mol).
    pub fn molar_mass(&self) -> f64 {
        self.molar_mass
    }

    fn sum(&self, f: impl Fn(&NasaSpecies) -> f64) -> f64 {
        self.species.iter().map(|(s, x)| x * f(s)).sum()
    }

    fn range(&self) -> (f64, f64) {
        let min = self
            .species
            .iter()
            .map(|(s, _)| s.min)
            .fold(f64::NEG_INFINITY, f64::max);
        let max = self
            .species
            .iter()
            .map(|(s, _)| s.max)
            .fold(f64::INFINITY, f64::min);
        (min, max)
    }
}

/// How the working gas's properties vary with temperature.
#[derive(Debug, Clone, PartialEq)]
pub enum GasModel {
    /// Constant cp and R (J/(kg·K)).
    Constant {
        /// cp (J/(kg·K)).
        cp: f64,
        /// R (J/(kg·K)).
        gas_constant: f64,
    },
    /// The thesis' polynomial for air, cp = Σ A_N·T^N kJ/(kg·K), R = 0.28704 kJ/(kg·K)
    /// (Eq. 8.8–8.9). Within 0.4% of real air from 300 to 1000 K (its valid range); above it
    /// drifts high: 2% at 1500 K, 7% at 2000 K, 29% at 2500 K.
    Thesis,
    /// NASA 7-coefficient polynomials of a mixture (dry air by default): the accurate model.
    Nasa(NasaMixture),
}

/// The thesis' Eq. 8.8 coefficients A(0)…A(4) (kJ/(kg·K·K^N)).
pub const THESIS_CP_COEFFICIENTS: [f64; 5] = [
    1.03409,
    -0.284887e-3,
    0.7816818e-6,
    -0.4970786e-9,
    0.1077024e-12,
];

impl GasModel {
    /// Cold-air standard: k = 1.4 exactly, R = 287.05 J/(kg·K).
    pub fn constant_air() -> Self {
        Self::Constant {
            cp: 3.5 * 287.05,
            gas_constant: 287.05,
        }
    }

    /// NASA dry air.
    pub fn nasa_air() -> Self {
        Self::Nasa(NasaMixture::dry_air())
    }

    /// Temperature range (K) where the model's data are valid; outside it the functions
    /// extrapolate and [`GasModel::in_range`] says so.
    pub fn valid_range(&self) -> (f64, f64) {
        match self {
            Self::Constant { .. } => (0.0, f64::INFINITY),
            Self::Thesis => (300.0, 1000.0),
            Self::Nasa(m) => m.range(),
        }
    }

    /// Whether T (K) is within [`GasModel::valid_range`].
    pub fn in_range(&self, t: f64) -> bool {
        let (lo, hi) = self.valid_range();
        (lo..=hi).contains(&t)
    }

    /// Specific gas constant R (J/(kg·K)) (Eq. 8.9 for the thesis model).
    pub fn gas_constant(&self) -> f64 {
        match self {
            Self::Constant { gas_constant, .. } => *gas_constant,
            Self::Thesis => 287.04,
            Self::Nasa(m) => UNIVERSAL_GAS_CONSTANT / m.molar_mass,
        }
    }

    /// cp (J/(kg·K)) at T (K) (Eq. 8.8 for the thesis model).
    ///
    /// ```
    /// use vengine_analytic::GasModel;
    /// // thesis polynomial at 300 K: 1.03409 − 0.08547 + 0.07035 − 0.01342 + 0.00087 = 1.00642 kJ/(kg K)
    /// assert!((GasModel::Thesis.cp(300.0) - 1006.42).abs() < 0.01);
    /// ```
    pub fn cp(&self, t: f64) -> f64 {
        match self {
            Self::Constant { cp, .. } => *cp,
            Self::Thesis => {
                let a = &THESIS_CP_COEFFICIENTS;
                1000.0 * (a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * a[4]))))
            }
            Self::Nasa(m) => UNIVERSAL_GAS_CONSTANT * m.sum(|s| s.cp_over_r(t)) / m.molar_mass,
        }
    }

    /// cv = cp − R (J/(kg·K)) (Eq. 8.6).
    pub fn cv(&self, t: f64) -> f64 {
        self.cp(t) - self.gas_constant()
    }

    /// k = cp/cv (Eq. 8.7).
    pub fn gamma(&self, t: f64) -> f64 {
        self.cp(t) / self.cv(t)
    }

    /// Specific enthalpy h(T) = ∫cp dT (J/kg), the data set's reference.
    pub fn enthalpy(&self, t: f64) -> f64 {
        match self {
            Self::Constant { cp, .. } => cp * t,
            Self::Thesis => {
                let a = &THESIS_CP_COEFFICIENTS;
                1000.0
                    * t
                    * (a[0]
                        + t * (a[1] / 2.0 + t * (a[2] / 3.0 + t * (a[3] / 4.0 + t * a[4] / 5.0))))
            }
            Self::Nasa(m) => UNIVERSAL_GAS_CONSTANT * m.sum(|s| s.h_over_r(t)) / m.molar_mass,
        }
    }

    /// Specific internal energy u = h − R·T (J/kg).
    pub fn internal_energy(&self, t: f64) -> f64 {
        self.enthalpy(t) - self.gas_constant() * t
    }

    /// The entropy function s°(T) = ∫cp/T dT (J/(kg·K)), the data set's reference.
    pub fn entropy_function(&self, t: f64) -> f64 {
        match self {
            Self::Constant { cp, .. } => cp * t.ln(),
            Self::Thesis => {
                let a = &THESIS_CP_COEFFICIENTS;
                1000.0
                    * (a[0] * t.ln()
                        + t * (a[1] + t * (a[2] / 2.0 + t * (a[3] / 3.0 + t * a[4] / 4.0))))
            }
            Self::Nasa(m) => UNIVERSAL_GAS_CONSTANT * m.sum(|s| s.s_over_r(t)) / m.molar_mass,
        }
    }

    /// The temperature after an isentropic volume change by the ratio r = V₀/V_new, exactly
    /// for this gas: ∫ cv/T dT from T₀ to T = R·ln r, i.e. s°(T) − R·ln T = s°(T₀) − R·ln T₀ + R·ln r,
    /// solved by Newton's method (K).
    ///
    /// ```
    /// use vengine_analytic::GasModel;
    /// // constant k = 1.4: T = T₀·r^0.4 = 300·10^0.4 = 753.58 K
    /// let t = GasModel::constant_air().isentropic_temperature(300.0, 10.0);
    /// assert!((t - 300.0 * 10f64.powf(0.4)).abs() < 1e-9);
    /// ```
    pub fn isentropic_temperature(&self, t0: f64, volume_ratio: f64) -> f64 {
        let r = self.gas_constant();
        let phi = |t: f64| self.entropy_function(t) - r * t.ln();
        let target = phi(t0) + r * volume_ratio.ln();
        self.solve(
            t0 * volume_ratio.powf(self.gamma(t0) - 1.0),
            |t| phi(t) - target,
            |t| self.cv(t) / t,
        )
    }

    /// The temperature with internal energy `u` (J/kg), by Newton's method (K).
    pub fn temperature_from_internal_energy(&self, u: f64, guess: f64) -> f64 {
        self.solve(guess, |t| self.internal_energy(t) - u, |t| self.cv(t))
    }

    fn solve(&self, guess: f64, f: impl Fn(f64) -> f64, df: impl Fn(f64) -> f64) -> f64 {
        let mut t = guess.max(1.0);
        for _ in 0..100 {
            let step = f(t) / df(t);
            let next = (t - step).max(0.5 * t);
            if (next - t).abs() <= 1e-13 * t {
                return next;
            }
            t = next;
        }
        t
    }
}

/// The isentropic step of the thesis (Eq. 8.1–8.2): P_new = P₀·r^k, T_new = T₀·r^(k−1), with
/// k taken at T₀ and r = V₀/V_new the compression-ratio equivalence (Eq. 8.3–8.5). Returns
/// (P_new (Pa), T_new (K)).
///
/// ```
/// use vengine_analytic::{isentropic_step, GasModel};
/// let (p, t) = isentropic_step(&GasModel::constant_air(), 1e5, 300.0, 2.0);
/// assert!((p - 1e5 * 2f64.powf(1.4)).abs() < 1e-6 && (t - 300.0 * 2f64.powf(0.4)).abs() < 1e-9);
/// ```
pub fn isentropic_step(
    gas: &GasModel,
    pressure: f64,
    temperature: f64,
    volume_ratio: f64,
) -> (f64, f64) {
    let k = gas.gamma(temperature);
    (
        pressure * volume_ratio.powf(k),
        temperature * volume_ratio.powf(k - 1.0),
    )
}

/// One state of a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Temperature (K).
    pub temperature: f64,
    /// Pressure (Pa).
    pub pressure: f64,
    /// Specific volume (m³/kg).
    pub specific_volume: f64,
}

/// The ideal Otto cycle (thesis Ch. 8.3): isentropic compression 1→2, heat added at constant
/// volume 2→3, isentropic expansion 3→4, heat rejected at constant volume 4→1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OttoCycle {
    /// The four states.
    pub states: [State; 4],
    /// Net work over heat added, 1 − (u₄ − u₁)/q.
    pub efficiency: f64,
    /// Net specific work (J/kg).
    pub work: f64,
}

/// Solves the ideal Otto cycle for a gas model exactly (the isentropes through the entropy
/// function, the heat addition through u(T)).
///
/// `compression_ratio` r > 1, `t1` (K), `p1` (Pa), `heat` added per unit mass (J/kg, > 0).
///
/// ```
/// use vengine_analytic::{otto_cycle, GasModel};
/// // constant k = 1.4 at r = 10: η = 1 − 10^−0.4 = 0.601893
/// let c = otto_cycle(&GasModel::constant_air(), 10.0, 300.0, 1e5, 1.8e6);
/// assert!((c.efficiency - (1.0 - 10f64.powf(-0.4))).abs() < 1e-12);
/// ```
pub fn otto_cycle(
    gas: &GasModel,
    compression_ratio: f64,
    t1: f64,
    p1: f64,
    heat: f64,
) -> OttoCycle {
    let r = gas.gas_constant();
    let v1 = r * t1 / p1;
    let v2 = v1 / compression_ratio;
    let t2 = gas.isentropic_temperature(t1, compression_ratio);
    let u3 = gas.internal_energy(t2) + heat;
    let t3 = gas.temperature_from_internal_energy(u3, t2 + heat / gas.cv(t2));
    let t4 = gas.isentropic_temperature(t3, 1.0 / compression_ratio);
    let state = |t: f64, v: f64| State {
        temperature: t,
        pressure: r * t / v,
        specific_volume: v,
    };
    let rejected = gas.internal_energy(t4) - gas.internal_energy(t1);
    OttoCycle {
        states: [state(t1, v1), state(t2, v2), state(t3, v2), state(t4, v1)],
        efficiency: 1.0 - rejected / heat,
        work: heat - rejected,
    }
}
