//! Configuration of an [`Integrator`](super::Integrator): method and tolerances.

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) with FSAL (Hairer, Nørsett & Wanner,
    /// *Solving ODEs I*, Table 5.2), controlled by [`Tolerances`].
    #[default]
    DormandPrince45,
    /// Classical fourth-order Runge–Kutta with fixed step `h`; the span of
    /// each call is split into `ceil(span/h − 1e-9)` equal substeps.
    Rk4 {
        /// Nominal step size in seconds (finite, > 0).
        h: f64,
    },
}

impl Method {
    /// RK4 with `h = 0.01 s`, the integrator of Fu, Ai & Chen (2021), Sec. 5.
    pub const PAPER_RK4: Method = Method::Rk4 { h: 0.01 };

    pub(super) fn validate(self) -> Result<Self, ConfigError> {
        match self {
            Method::DormandPrince45 => Ok(self),
            Method::Rk4 { h } if h.is_finite() && h > 0.0 => Ok(self),
            Method::Rk4 { h } => Err(ConfigError::InvalidRk4Step(h)),
        }
    }
}

/// Relative and absolute error tolerances of the adaptive method.
///
/// Constructed only through [`Tolerances::new`] (or [`Default`]), so a value
/// of this type is always valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    rtol: f64,
    atol: f64,
}

impl Tolerances {
    /// Smallest accepted relative tolerance (about 45 ulps of 1.0; below it
    /// the error estimate is dominated by rounding).
    pub const MIN_RTOL: f64 = 1e-14;

    /// Validated tolerances: `rtol` finite and `≥` [`Self::MIN_RTOL`],
    /// `atol` finite and `> 0`.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, ConfigError> {
        if !(rtol.is_finite() && rtol >= Self::MIN_RTOL) {
            return Err(ConfigError::InvalidRtol(rtol));
        }
        if !(atol.is_finite() && atol > 0.0) {
            return Err(ConfigError::InvalidAtol(atol));
        }
        Ok(Self { rtol, atol })
    }

    /// Relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// Absolute tolerance.
    pub fn atol(&self) -> f64 {
        self.atol
    }
}

impl Default for Tolerances {
    /// `rtol = 1e-8`, `atol = 1e-10`.
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
        }
    }
}

/// An invalid integrator configuration.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The relative tolerance is not finite or below [`Tolerances::MIN_RTOL`].
    #[error(
        "relative tolerance {0:e} is invalid: it must be finite and at least {min:e}",
        min = Tolerances::MIN_RTOL
    )]
    InvalidRtol(f64),
    /// The absolute tolerance is not finite or not positive.
    #[error("absolute tolerance {0:e} is invalid: it must be finite and positive")]
    InvalidAtol(f64),
    /// The RK4 step size is not finite or not positive.
    #[error("RK4 step size {0:e} s is invalid: it must be finite and positive")]
    InvalidRk4Step(f64),
    /// The minimum step size is not finite or not positive.
    #[error("minimum step size {0:e} s is invalid: it must be finite and positive")]
    InvalidHMin(f64),
    /// The maximum number of steps is zero.
    #[error("the maximum number of steps must be at least 1")]
    ZeroMaxSteps,
    /// A carried step size is not finite or not positive.
    #[error("carried step size {0:e} s is invalid: it must be finite and positive")]
    InvalidCarriedStep(f64),
}
