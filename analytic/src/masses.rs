//! Mass properties of the moving parts.

use crate::error::{positive_at_most, AnalyticError};

/// Masses and inertias of one cylinder's moving parts and of the crankshaft.
///
/// The rod's centre-of-mass position L_c is geometry and lives in
/// [`CrankGeometry::rod_cg_from_big_end`](crate::CrankGeometry::rod_cg_from_big_end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Everything that slides with the piston: piston, pin, rings, clips (kg).
    pub piston_mass: f64,
    /// Connecting rod with its bearing shells and bolts (kg).
    pub rod_mass: f64,
    /// Rod moment of inertia about its centre of mass, axis parallel to the crankshaft (kg·m²).
    pub rod_inertia: f64,
    /// Crankshaft and flywheel about the crankshaft axis (kg·m²), excluding rods and pistons.
    pub crankshaft_inertia: f64,
}

impl MassProperties {
    /// Checks every value is finite, greater than zero, and at most 1e6 kg or 1e6 kg·m² (no
    /// engine part is heavier; the bound keeps forces and torques finite).
    ///
    /// ```
    /// use vengine_analytic::MassProperties;
    /// let m = MassProperties { piston_mass: 0.3, rod_mass: 0.4, rod_inertia: 1.5e-3,
    ///     crankshaft_inertia: 1.0 };
    /// assert!(m.validated().is_ok());
    /// assert!(MassProperties { rod_mass: -0.4, ..m }.validated().is_err());
    /// ```
    pub fn validated(self) -> Result<Self, AnalyticError> {
        positive_at_most("piston_mass", self.piston_mass, 1e6, "kg")?;
        positive_at_most("rod_mass", self.rod_mass, 1e6, "kg")?;
        positive_at_most("rod_inertia", self.rod_inertia, 1e6, "kg m²")?;
        positive_at_most("crankshaft_inertia", self.crankshaft_inertia, 1e6, "kg m²")?;
        Ok(self)
    }
}
