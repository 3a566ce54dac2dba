//! Physical parameters of the robot (paper Sec. 2 symbols, Sec. 5 values).
//!
//! [`SPECS`] is the one place where each parameter's name, unit, description and the
//! paper's default live; the FMU crates build their variable tables from it (the
//! controller prefixes the names with `nominal_`).

/// Number of physical parameters.
pub const N_PARAMS: usize = 14;

/// Name, unit, description and paper default (Sec. 5) of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Variable name (the interface contract's name).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The paper's value (Sec. 5).
    pub default: f64,
}

const fn spec(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    default: f64,
) -> ParamSpec {
    ParamSpec {
        name,
        unit,
        description,
        default,
    }
}

/// The parameters in [`Params::to_array`] order. `EI_k = 100 N/m²` in the paper is a
/// unit typo for 100 N·m² (bending stiffness).
pub const SPECS: [ParamSpec; N_PARAMS] = [
    spec(
        "l0",
        "m",
        "distance from the base centre of mass O_C0 to joint O1 at zero base deformation",
        1.5,
    ),
    spec("m0", "kg", "base mass", 40.0),
    spec(
        "J0",
        "kg.m2",
        "base moment of inertia about its centre of mass",
        30.0,
    ),
    spec(
        "k_b",
        "N/m",
        "stiffness of the base spring (along the base axis e0)",
        500.0,
    ),
    spec("rho1", "kg/m", "linear density of link B1", 3.5),
    spec("rho2", "kg/m", "linear density of link B2", 1.1),
    spec("l1", "m", "length of link B1", 1.5),
    spec("l2", "m", "length of link B2", 1.5),
    spec("EI1", "N.m2", "bending stiffness of link B1", 100.0),
    spec("EI2", "N.m2", "bending stiffness of link B2", 100.0),
    spec("Jm1", "kg.m2", "moment of inertia of motor rotor 1", 0.1),
    spec("Jm2", "kg.m2", "moment of inertia of motor rotor 2", 0.1),
    spec(
        "km1",
        "N.m/rad",
        "stiffness of flexible joint 1 (Spong torsion spring)",
        50.0,
    ),
    spec(
        "km2",
        "N.m/rad",
        "stiffness of flexible joint 2 (Spong torsion spring)",
        50.0,
    ),
];

/// Physical parameters (SI units). All must be finite and strictly positive.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)] // fields documented in `SPECS`
pub struct Params {
    pub l0: f64,
    pub m0: f64,
    pub j0: f64,
    pub k_b: f64,
    pub rho: [f64; 2],
    pub l: [f64; 2],
    pub ei: [f64; 2],
    pub jm: [f64; 2],
    pub km: [f64; 2],
}

/// A parameter that is not finite or not strictly positive.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} is invalid: it must be finite and > 0")]
pub struct ParamError {
    /// The parameter's name (as in [`SPECS`]).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
}

impl Default for Params {
    /// The paper's values (Sec. 5).
    fn default() -> Self {
        Self::from_array(SPECS.map(|s| s.default))
    }
}

impl Params {
    /// Values in [`SPECS`] order.
    pub fn to_array(&self) -> [f64; N_PARAMS] {
        [
            self.l0,
            self.m0,
            self.j0,
            self.k_b,
            self.rho[0],
            self.rho[1],
            self.l[0],
            self.l[1],
            self.ei[0],
            self.ei[1],
            self.jm[0],
            self.jm[1],
            self.km[0],
            self.km[1],
        ]
    }

    /// Parameters from values in [`SPECS`] order (not validated).
    pub fn from_array(v: [f64; N_PARAMS]) -> Self {
        Self {
            l0: v[0],
            m0: v[1],
            j0: v[2],
            k_b: v[3],
            rho: [v[4], v[5]],
            l: [v[6], v[7]],
            ei: [v[8], v[9]],
            jm: [v[10], v[11]],
            km: [v[12], v[13]],
        }
    }

    /// Checks every parameter is finite and strictly positive; names the first that is not.
    pub fn validate(&self) -> Result<(), ParamError> {
        match SPECS
            .iter()
            .zip(self.to_array())
            .find(|(_, v)| !(v.is_finite() && *v > 0.0))
        {
            Some((s, value)) => Err(ParamError {
                name: s.name,
                value,
            }),
            None => Ok(()),
        }
    }

    /// Total mass m = m0 + Σ ρ_k l_k, Eq. (2).
    pub fn total_mass(&self) -> f64 {
        self.m0 + self.rho[0] * self.l[0] + self.rho[1] * self.l[1]
    }

    /// Modal stiffness k_δkj = EI_k ∫ φ''_kj² dx = EI_k (jπ/l_k)⁴ l_k / 2 for
    /// φ_kj = sin(jπx/l_k), Eq. (7); `k` link index 0/1, `j` mode number 1/2.
    pub fn modal_stiffness(&self, k: usize, j: usize) -> f64 {
        let w = j as f64 * std::f64::consts::PI / self.l[k];
        self.ei[k] * w.powi(4) * self.l[k] / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_and_validate() {
        let p = Params::default();
        assert_eq!(Params::from_array(p.to_array()), p);
        assert_eq!(p.validate(), Ok(()));
        assert_eq!(p.total_mass(), 40.0 + 3.5 * 1.5 + 1.1 * 1.5);
    }

    #[test]
    fn modal_stiffness_matches_paper_notes() {
        let p = Params::default();
        assert!((p.modal_stiffness(0, 1) - 1443.10).abs() < 0.01);
        assert!((p.modal_stiffness(0, 2) - 23089.56).abs() < 0.01);
    }

    #[test]
    fn invalid_parameters_are_named() {
        for (i, bad) in [(3, 0.0), (7, -1.0), (12, f64::NAN), (0, f64::INFINITY)] {
            let mut v = Params::default().to_array();
            v[i] = bad;
            let err = Params::from_array(v).validate().unwrap_err();
            assert_eq!(err.name, SPECS[i].name);
            assert!(err.to_string().contains(SPECS[i].name));
        }
    }
}
