//! Working-gas properties with variable specific heats and the isentropic step (thesis Ch. 8).
//!
//! Per unit mass, SI: cp, cv, R in J/(kg·K); h, u in J/kg; the entropy function
//! s°(T) = ∫ cp/T dT in J/(kg·K). Enthalpy and entropy references are those of each data set;
//! only differences are meaningful across models.

use crate::error::AnalyticError;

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
/// Berkeley, <http://combustion.berkeley.edu/gri-mech/>), the NASA 7-coefficient form.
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

/// H₂O, GRI-Mech 3.0 (see [`NITROGEN`]).
pub const WATER: NasaSpecies = NasaSpecies {
    name: "H2O",
    molar_mass: 18.01528e-3,
    low: [
        4.19864056,
        -2.0364341e-3,
        6.52040211e-6,
        -5.48797062e-9,
        1.77197817e-12,
        -30293.7267,
        -0.849032208,
    ],
    high: [
        3.03399249,
        2.17691804e-3,
        -1.64072518e-7,
        -9.7041987e-11,
        1.68200992e-14,
        -30004.2971,
        4.9667701,
    ],
    common: 1000.0,
    min: 200.0,
    max: 3500.0,
};

/// CO, GRI-Mech 3.0 (see [`NITROGEN`]).
pub const CARBON_MONOXIDE: NasaSpecies = NasaSpecies {
    name: "CO",
    molar_mass: 28.0101e-3,
    low: [
        3.57953347,
        -6.1035368e-4,
        1.01681433e-6,
        9.07005884e-10,
        -9.04424499e-13,
        -14344.086,
        3.50840928,
    ],
    high: [
        2.71518561,
        2.06252743e-3,
        -9.98825771e-7,
        2.30053008e-10,
        -2.03647716e-14,
        -14151.8724,
        7.81868772,
    ],
    common: 1000.0,
    min: 200.0,
    max: 3500.0,
};

/// H₂, GRI-Mech 3.0 (see [`NITROGEN`]).
pub const HYDROGEN: NasaSpecies = NasaSpecies {
    name: "H2",
    molar_mass: 2.01588e-3,
    low: [
        2.34433112,
        7.98052075e-3,
        -1.9478151e-5,
        2.01572094e-8,
        -7.37611761e-12,
        -917.935173,
        0.683010238,
    ],
    high: [
        3.3372792,
        -4.94024731e-5,
        4.99456778e-7,
        -1.79566394e-10,
        2.00255376e-14,
        -950.158922,
        -3.20502331,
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

/// A gas of fixed composition from NASA polynomials, by mole fractions, held as one
/// polynomial per unit mass: for mole fractions x_i the mixture's cp/R_mix = Σ x_i·(cp_i/R)
/// (the species' coefficients weighted by mole), so cp = R_mix·Σ_k A_k·T^k with
/// A_k = Σ_i x_i·a_ik, and likewise h and s° (ideal mixing; the mixing entropy, constant at
/// fixed composition, is left out). Stored already multiplied by R_mix (J/(kg·K)), so that
/// two mixtures blend by mass fraction as a linear combination of their coefficients
/// ([`Charge::at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NasaMixture {
    gas_constant: f64,
    low: [f64; 7],
    high: [f64; 7],
    common: f64,
    range: (f64, f64),
}

impl NasaMixture {
    /// Dry air: N₂ 0.78084, O₂ 0.20946, Ar 0.00934, CO₂ 0.00042 by volume (normalised).
    pub fn dry_air() -> Self {
        Self::new(&DRY_AIR)
    }

    /// A mixture of `species` with mole fractions (normalised to sum 1; each ≥ 0).
    ///
    /// # Panics
    /// If the species do not share one `common` temperature (the collapse into one polynomial
    /// per range needs it; every species of this crate has 1000 K), or if no fraction is
    /// positive.
    pub fn new(species: &[(NasaSpecies, f64)]) -> Self {
        let total: f64 = species.iter().map(|(_, x)| x.max(0.0)).sum();
        assert!(total > 0.0, "a mixture needs a positive mole fraction");
        let common = species[0].0.common;
        assert!(
            species.iter().all(|(s, _)| s.common == common),
            "the species must share one common temperature"
        );
        let molar_mass: f64 = species
            .iter()
            .map(|(s, x)| x.max(0.0) / total * s.molar_mass)
            .sum();
        let gas_constant = UNIVERSAL_GAS_CONSTANT / molar_mass;
        let (mut low, mut high) = ([0.0; 7], [0.0; 7]);
        for (s, x) in species {
            let x = x.max(0.0) / total;
            for k in 0..7 {
                low[k] += gas_constant * x * s.low[k];
                high[k] += gas_constant * x * s.high[k];
            }
        }
        let used = species.iter().filter(|(_, x)| *x > 0.0);
        let min = used
            .clone()
            .map(|(s, _)| s.min)
            .fold(f64::NEG_INFINITY, f64::max);
        let max = used.map(|(s, _)| s.max).fold(f64::INFINITY, f64::min);
        Self {
            gas_constant,
            low,
            high,
            common,
            range: (min, max),
        }
    }

    /// Molar mass (kg/mol).
    pub fn molar_mass(&self) -> f64 {
        UNIVERSAL_GAS_CONSTANT / self.gas_constant
    }

    fn coefficients(&self, t: f64) -> &[f64; 7] {
        if t < self.common {
            &self.low
        } else {
            &self.high
        }
    }

    /// The same gas with its enthalpy reference moved so that h(`datum`) = 0 (the sensible
    /// enthalpy above `datum` (K)): both ranges' constants shift by the same amount, so cp,
    /// differences of h and the continuity at the common temperature are unchanged.
    fn sensible_above(mut self, datum: f64) -> Self {
        let shift = self.enthalpy(datum);
        self.low[5] -= shift;
        self.high[5] -= shift;
        self
    }

    fn cp(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * a[4])))
    }

    fn enthalpy(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        t * (a[0] + t * (a[1] / 2.0 + t * (a[2] / 3.0 + t * (a[3] / 4.0 + t * a[4] / 5.0)))) + a[5]
    }

    fn entropy(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] * t.ln() + t * (a[1] + t * (a[2] / 2.0 + t * (a[3] / 3.0 + t * a[4] / 4.0))) + a[6]
    }

    fn blend(&self, other: &Self, fraction: f64) -> Self {
        let lerp = |a: f64, b: f64| a + fraction * (b - a);
        let mut out = *self;
        out.gas_constant = lerp(self.gas_constant, other.gas_constant);
        for k in 0..7 {
            out.low[k] = lerp(self.low[k], other.low[k]);
            out.high[k] = lerp(self.high[k], other.high[k]);
        }
        out.range = (
            self.range.0.max(other.range.0),
            self.range.1.min(other.range.1),
        );
        out
    }
}

/// Dry air's composition by mole (see [`NasaMixture::dry_air`]).
pub const DRY_AIR: [(NasaSpecies, f64); 4] = [
    (NITROGEN, 0.78084),
    (OXYGEN, 0.20946),
    (ARGON, 0.00934),
    (CARBON_DIOXIDE, 0.00042),
];

/// The reference temperature of sensible enthalpies, 298.15 K.
pub const STANDARD_TEMPERATURE: f64 = 298.15;

/// The products of burning a hydrocarbon fuel CH_y in dry air at an excess-air ratio λ:
/// mole fractions of (CO₂, H₂O, CO, H₂, O₂, N₂, Ar). Lean and stoichiometric (λ ≥ 1): complete
/// combustion, CH_y + λ·(1 + y/4)·(O₂ + air's N₂, Ar, CO₂ per O₂) → CO₂ + y/2 H₂O +
/// (λ − 1)(1 + y/4) O₂ + …; rich (λ < 1): no O₂, the carbon shared between CO₂ and CO and
/// the hydrogen between H₂O and H₂ by the water–gas shift equilibrium
/// K = (n_CO·n_H₂O)/(n_CO₂·n_H₂) = 3.5 (Heywood, Internal Combustion Engine Fundamentals,
/// sec. 4.3: the products' composition frozen near 1700 K). Dissociation is not modelled.
///
/// `hydrogen_carbon` y (1.87 for a typical gasoline, 4 for methane), > 0; `lambda` λ in
/// [0.5, 10].
///
/// ```
/// use vengine_analytic::combustion_products;
/// // methane, stoichiometric: CH4 + 2 (O2 + 3.7279 N2 + 0.04459 Ar + 0.002005 CO2)
/// // → 1.00401 CO2 + 2 H2O + 7.4558 N2 + 0.08918 Ar: x_H2O = 2/10.5490 = 0.189592
/// let x = combustion_products(4.0, 1.0).unwrap();
/// assert!((x[1] - 0.189592).abs() < 1e-6 && x[4] == 0.0);
/// ```
pub fn combustion_products(hydrogen_carbon: f64, lambda: f64) -> Result<[f64; 7], AnalyticError> {
    if !(hydrogen_carbon.is_finite() && hydrogen_carbon > 0.0) {
        return Err(AnalyticError::OutOfRange {
            parameter: "hydrogen_carbon",
            value: hydrogen_carbon,
            reason: "must be a positive H/C ratio".into(),
        });
    }
    if !(0.5..=10.0).contains(&lambda) {
        return Err(AnalyticError::OutOfRange {
            parameter: "lambda",
            value: lambda,
            reason: "the products are modelled for an excess-air ratio in [0.5, 10]".into(),
        });
    }
    let y = hydrogen_carbon;
    let oxygen = lambda * (1.0 + y / 4.0); // O2 supplied per C
    let per_o2 = |x: f64| x / DRY_AIR[1].1;
    let nitrogen = oxygen * per_o2(DRY_AIR[0].1);
    let argon = oxygen * per_o2(DRY_AIR[2].1);
    let air_co2 = oxygen * per_o2(DRY_AIR[3].1);
    let (co2, h2o, co, h2, o2) = if lambda >= 1.0 {
        (1.0, y / 2.0, 0.0, 0.0, oxygen - (1.0 + y / 4.0))
    } else {
        // carbon: a CO2 + (1 − a) CO; oxygen atoms: 2a + (1 − a) + c = 2·O2 supplied;
        // hydrogen: c H2O + (y/2 − c) H2; shift: K·a·(y/2 − c) = (1 − a)·c, solved for a
        let water = |a: f64| 2.0 * oxygen - 1.0 - a;
        let residual = |a: f64| {
            let c = water(a);
            3.5 * a * (y / 2.0 - c) - (1.0 - a) * c
        };
        // a between where H2 vanishes (c = y/2; there the residual is −(1 − a)·c ≤ 0) and
        // where H2O or CO vanishes (c = 0 or a = 1; there it is ≥ 0): one root between
        let (mut lo, mut hi) = (
            (2.0 * oxygen - 1.0 - y / 2.0).max(0.0),
            (2.0 * oxygen - 1.0).min(1.0),
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let a = 0.5 * (lo + hi);
        let c = water(a);
        (a, c, 1.0 - a, y / 2.0 - c, 0.0)
    };
    let moles = [co2 + air_co2, h2o, co, h2, o2, nitrogen, argon];
    let total: f64 = moles.iter().sum();
    Ok(moles.map(|n| n / total))
}

/// The species of [`combustion_products`], in its order.
pub const PRODUCT_SPECIES: [NasaSpecies; 7] = [
    CARBON_DIOXIDE,
    WATER,
    CARBON_MONOXIDE,
    HYDROGEN,
    OXYGEN,
    NITROGEN,
    ARGON,
];

/// The stoichiometric air–fuel mass ratio of a fuel CH_y in dry air:
/// (1 + y/4)·M_air/(x_O₂·(M_C + y·M_H)).
///
/// ```
/// use vengine_analytic::stoichiometric_air_fuel_ratio;
/// // gasoline, y = 1.87: 1.4675·(28.965/0.20946)/(12.011 + 1.87·1.008) = 14.60
/// assert!((stoichiometric_air_fuel_ratio(1.87) - 14.60).abs() < 0.01);
/// ```
pub fn stoichiometric_air_fuel_ratio(hydrogen_carbon: f64) -> f64 {
    let air = NasaMixture::dry_air().molar_mass();
    let total: f64 = DRY_AIR.iter().map(|(_, x)| x).sum();
    (1.0 + hydrogen_carbon / 4.0) * air
        / (DRY_AIR[1].1 / total)
        / (12.011e-3 + hydrogen_carbon * 1.008e-3)
}

/// How the working gas's properties vary with temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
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

    /// The burned gas of a hydrocarbon fuel CH_y at excess-air ratio λ: the NASA mixture of
    /// [`combustion_products`]' species.
    ///
    /// ```
    /// use vengine_analytic::GasModel;
    /// // the products are heavier in cp than air: at 1500 K about 1.35 against 1.21 kJ/(kg K)
    /// let b = GasModel::burned_gas(1.87, 1.0).unwrap();
    /// assert!(b.cp(1500.0) > 1.1 * GasModel::nasa_air().cp(1500.0));
    /// ```
    pub fn burned_gas(hydrogen_carbon: f64, lambda: f64) -> Result<Self, AnalyticError> {
        let x = combustion_products(hydrogen_carbon, lambda)?;
        let species: Vec<(NasaSpecies, f64)> = PRODUCT_SPECIES
            .iter()
            .zip(x)
            .filter(|(_, x)| *x > 0.0)
            .map(|(s, x)| (*s, x))
            .collect();
        Ok(Self::Nasa(NasaMixture::new(&species)))
    }

    /// Temperature range (K) where the model's data are valid; outside it the functions
    /// extrapolate and [`GasModel::in_range`] says so.
    pub fn valid_range(&self) -> (f64, f64) {
        match self {
            Self::Constant { .. } => (0.0, f64::INFINITY),
            Self::Thesis => (300.0, 1000.0),
            Self::Nasa(m) => m.range,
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
            Self::Nasa(m) => m.gas_constant,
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
            Self::Nasa(m) => m.cp(t),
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
            Self::Nasa(m) => m.enthalpy(t),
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
            Self::Nasa(m) => m.entropy(t),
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

    /// The temperature after an isentropic pressure change by the ratio p_new/p₀, exactly for
    /// this gas: ∫ cp/T dT from T₀ to T = R·ln(p_new/p₀), i.e. s°(T) = s°(T₀) + R·ln(p_new/p₀),
    /// solved by Newton's method from the constant-γ estimate (K). The end gas's temperature
    /// ahead of the flame ([`KnockModel`](crate::KnockModel)).
    ///
    /// ```
    /// use vengine_analytic::GasModel;
    /// // constant k = 1.4: T = T₀·(p/p₀)^(0.4/1.4) = 300·10^0.285 714 = 579.209 K
    /// let t = GasModel::constant_air().isentropic_temperature_at_pressure(300.0, 10.0);
    /// assert!((t - 579.209_32).abs() < 1e-5);
    /// ```
    pub fn isentropic_temperature_at_pressure(&self, t0: f64, pressure_ratio: f64) -> f64 {
        let gamma = self.gamma(t0);
        self.temperature_at_entropy(
            self.entropy_function(t0) + self.gas_constant() * pressure_ratio.ln(),
            t0 * pressure_ratio.powf((gamma - 1.0) / gamma),
        )
    }

    /// The temperature whose entropy function s°(T) is `entropy` (J/(kg·K)), by Newton's
    /// method from `guess` (K): for an isentrope's end whose s°(T₀) − R·ln p₀ is known once.
    pub(crate) fn temperature_at_entropy(&self, entropy: f64, guess: f64) -> f64 {
        self.solve(
            guess,
            |t| self.entropy_function(t) - entropy,
            |t| self.cp(t) / t,
        )
    }

    /// The temperature with internal energy `u` (J/kg), by Newton's method (K).
    pub fn temperature_from_internal_energy(&self, u: f64, guess: f64) -> f64 {
        self.solve(guess, |t| self.internal_energy(t) - u, |t| self.cv(t))
    }

    /// The temperature with specific enthalpy `h` (J/kg, the data set's reference), by
    /// Newton's method from `guess` (K): the inverse of [`GasModel::enthalpy`].
    ///
    /// ```
    /// use vengine_analytic::GasModel;
    /// // constant air, cp = 3.5·287.05 = 1004.675 J/(kg·K), h = cp·T: 1004.675 kJ/kg at 1000 K
    /// let t = GasModel::constant_air().temperature_from_enthalpy(1_004_675.0, 300.0);
    /// assert!((t - 1000.0).abs() < 1e-9);
    /// ```
    pub fn temperature_from_enthalpy(&self, h: f64, guess: f64) -> f64 {
        self.solve(guess, |t| self.enthalpy(t) - h, |t| self.cp(t))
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

/// The working gas of an engine's cylinder as two components, fresh charge and burned gas,
/// mixed by the burned mass fraction x_b: R, cp and h are the mass-weighted sums
/// (1 − x_b)·φ_fresh + x_b·φ_burned (ideal mixing). With different components the enthalpies
/// are sensible ones, zero at [`STANDARD_TEMPERATURE`], so that burning releases only the heat
/// the combustion model adds (the fuel's heating value); one component's own reference is kept
/// when both are the same gas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Charge {
    fresh: GasModel,
    burned: GasModel,
    uniform: bool,
}

impl Charge {
    /// One gas throughout (motored, or burned gas taken as the fresh charge).
    pub fn single(gas: &GasModel) -> Self {
        Self {
            fresh: *gas,
            burned: *gas,
            uniform: true,
        }
    }

    /// A fresh charge and its burned gas, of the same kind: both constant, both NASA mixtures
    /// (then with sensible enthalpies), or both the thesis' polynomial (then one gas).
    ///
    /// ```
    /// use vengine_analytic::{Charge, GasModel};
    /// let c = Charge::new(&GasModel::nasa_air(), &GasModel::burned_gas(1.87, 1.0).unwrap()).unwrap();
    /// // sensible enthalpies: zero at 298.15 K for either component
    /// assert!(c.at(0.0).enthalpy(298.15).abs() < 1e-9 && c.at(1.0).enthalpy(298.15).abs() < 1e-9);
    /// ```
    pub fn new(fresh: &GasModel, burned: &GasModel) -> Result<Self, AnalyticError> {
        if fresh == burned {
            return Ok(Self::single(fresh));
        }
        let (fresh, burned) = match (fresh, burned) {
            (GasModel::Constant { .. }, GasModel::Constant { .. }) => (*fresh, *burned),
            (GasModel::Nasa(f), GasModel::Nasa(b)) => (
                GasModel::Nasa(f.sensible_above(STANDARD_TEMPERATURE)),
                GasModel::Nasa(b.sensible_above(STANDARD_TEMPERATURE)),
            ),
            (GasModel::Thesis, GasModel::Thesis) => (*fresh, *burned),
            _ => {
                return Err(AnalyticError::OutOfRange {
                    parameter: "burned_gas",
                    value: f64::NAN,
                    reason: "must be of the fresh charge's kind (constant, thesis or NASA)".into(),
                })
            }
        };
        Ok(Self {
            fresh,
            burned,
            uniform: false,
        })
    }

    /// Whether fresh and burned gas are one gas.
    pub fn is_uniform(&self) -> bool {
        self.uniform
    }

    /// The fresh charge's model (with the reference [`Charge::new`] gave it).
    pub fn fresh(&self) -> &GasModel {
        &self.fresh
    }

    /// The burned gas's model.
    pub fn burned(&self) -> &GasModel {
        &self.burned
    }

    /// The gas at burned mass fraction `burned_fraction` (clamped to [0, 1]).
    pub fn at(&self, burned_fraction: f64) -> GasModel {
        if self.uniform || burned_fraction <= 0.0 {
            return self.fresh;
        }
        if burned_fraction >= 1.0 {
            return self.burned;
        }
        let x = burned_fraction;
        match (&self.fresh, &self.burned) {
            (
                GasModel::Constant {
                    cp: cf,
                    gas_constant: rf,
                },
                GasModel::Constant {
                    cp: cb,
                    gas_constant: rb,
                },
            ) => GasModel::Constant {
                cp: cf + x * (cb - cf),
                gas_constant: rf + x * (rb - rf),
            },
            (GasModel::Nasa(f), GasModel::Nasa(b)) => GasModel::Nasa(f.blend(b, x)),
            _ => self.fresh,
        }
    }

    /// u_burned(T) − u_fresh(T) (J/kg): the internal energy a unit mass gains at T by turning
    /// from fresh into burned gas (besides any heat released).
    pub fn conversion_energy(&self, t: f64) -> f64 {
        if self.uniform {
            0.0
        } else {
            self.burned.internal_energy(t) - self.fresh.internal_energy(t)
        }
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
