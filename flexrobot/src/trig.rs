//! sin and cos of one angle together, for the joint angles of D(x) and h(x, ẋ) (two pairs
//! at every evaluation of the model: the largest cost after the arithmetic itself).
//!
//! The algorithm of fdlibm (Sun Microsystems, 1993; as in FreeBSD's msun `k_sin.c`,
//! `k_cos.c`, `e_rem_pio2.c`): reduce x to r = x − n π/2, |r| ≤ π/4, with π/2 split into
//! three parts of 33 bits and a tail (Cody–Waite), then the kernels' minimax polynomials
//! of degree 13 (sin) and 14 (cos), which keep the reduction's tail. Below 1 ulp of the
//! exact values; checked against the standard library to 1 ulp. It takes a fraction of
//! the instructions of the C library's `sincos`, which it calls for |x| ≥ 2¹⁹·π/2 and for
//! non-finite x.

use std::f64::consts::FRAC_PI_4;

// π/2 = PIO2_1 + PIO2_1T = PIO2_1 + PIO2_2 + PIO2_2T = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T,
// PIO2_k of 33 bits each (so that n·PIO2_k is exact for |n| < 2²⁰); fdlibm's bit patterns.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// Beyond 2¹⁹·π/2 fdlibm reduces differently; the C library does it exactly.
const MEDIUM: f64 = 823_549.6;

// The kernels' minimax coefficients (fdlibm k_sin.c, k_cos.c).
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// sin(x + y) for |x| ≤ π/4 and a tail |y| ≪ ulp(x) (fdlibm's `__kernel_sin`).
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| ≤ π/4 and a tail |y| ≪ ulp(x) (fdlibm's `__kernel_cos`).
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Adding and subtracting 1.5·2⁵² rounds a |v| < 2⁵¹ to the nearest integer (ties to even)
/// in two instructions (fdlibm's `rnint`), where `f64::round` is a call.
const TO_INTEGER: f64 = 1.5 / f64::EPSILON;

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FRAC_PI_4 {
        return (kernel_sin(x, 0.0), kernel_cos(x, 0.0));
    }
    if !x.is_finite() || x.abs() >= MEDIUM {
        return x.sin_cos();
    }
    // x = n π/2 + (y0 + y1) (fdlibm's __ieee754_rem_pio2, medium case): one round with
    // 33 + 53 bits of π/2, two more only when x is so close to a multiple of π/2 that the
    // first cancels more than 16 (then 49) bits.
    let exponent = |v: f64| ((v.to_bits() >> 52) & 0x7ff) as i64;
    let n = (x * INV_PIO2 + TO_INTEGER) - TO_INTEGER;
    let mut r = x - n * PIO2_1;
    let mut w = n * PIO2_1T;
    let mut y0 = r - w;
    for (part, tail, bits) in [(PIO2_2, PIO2_2T, 16), (PIO2_3, PIO2_3T, 49)] {
        if exponent(x) - exponent(y0) <= bits {
            break;
        }
        let t = r;
        w = n * part;
        r = t - w;
        w = n * tail - ((t - r) - w);
        y0 = r - w;
    }
    let y1 = (r - y0) - w;
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match (n as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |v: f64| {
            let bits = v.to_bits() as i64;
            if bits < 0 { i64::MIN - bits } else { bits }
        };
        key(a).abs_diff(key(b))
    }

    #[test]
    fn agrees_with_the_standard_library_to_one_ulp() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0;
        for scale in [1.0, 4.0, 40.0, 4e3, 8e5] {
            for _ in 0..100_000 {
                let x = scale * (2.0 * uniform() - 1.0);
                let ((s, c), (s_ref, c_ref)) = (sin_cos(x), x.sin_cos());
                worst = worst.max(ulps(s, s_ref)).max(ulps(c, c_ref));
            }
        }
        assert!(worst <= 1, "{worst} ulp");
    }

    #[test]
    fn special_points() {
        for k in -8..=8 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            let ((s, c), (s_ref, c_ref)) = (sin_cos(x), x.sin_cos());
            assert!(
                (s - s_ref).abs() <= 1e-15 && (c - c_ref).abs() <= 1e-15,
                "{k}"
            );
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos(1e10), 1e10f64.sin_cos());
    }
}
