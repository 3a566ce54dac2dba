//! The finiteness test every evaluation of the model makes on its state and derivative.

use nalgebra::SVector;

/// Index of the first NaN or infinite component of `v`, if any. The common all-finite case
/// is one branch-free pass (an `&` of the components' `is_finite`, which the compiler
/// vectorises); the position is searched only when something is not finite. Always
/// inlined: it guards every right-hand-side evaluation, and as a call it costs more than
/// its work.
#[inline(always)]
pub fn first_non_finite<const N: usize>(v: &SVector<f64, N>) -> Option<usize> {
    if v.iter().fold(true, |all, x| all & x.is_finite()) {
        return None;
    }
    v.iter().position(|x| !x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    #[test]
    fn finds_the_first_nan_or_infinity() {
        assert_eq!(first_non_finite(&Vector4::new(1.0, -2.0, 0.0, 1e308)), None);
        assert_eq!(
            first_non_finite(&Vector4::new(1.0, f64::NAN, 0.0, f64::INFINITY)),
            Some(1)
        );
        assert_eq!(
            first_non_finite(&Vector4::new(1.0, 2.0, 3.0, f64::NEG_INFINITY)),
            Some(3)
        );
    }
}
