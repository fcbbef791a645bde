//! Exact sums of doubles on a common binary grid, so that a coalition's running sums (resources,
//! credits, the relay terms of its SNR) can gain and lose members in O(1) and still give, bit for
//! bit, the value a from-scratch sum over the same set gives, whatever the order.
//!
//! A [`Grid`] is fitted to every value one kind of sum will ever add in a task context: its
//! quantum `2^e` is the coarsest power of two that divides all of them, so each value is an exact
//! integer multiple of it, and an `i128` holds any sum of them. Adding and subtracting those
//! integers is exact and order-free; [`Grid::float`] rounds a sum to the nearest double once.
//! Only when the values span more than 126 binary orders (one amount below 2⁻¹²⁶ of the total of
//! all of them) is the quantum coarsened to fit, and the smallest values round to it — the same
//! way for every set and every order, so incremental and from-scratch sums still agree.
//!
//! Pure arithmetic; depends on nothing.

/// A power-of-two quantum that every value of one kind of sum is an integer multiple of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// `e`: the quantum is `2^e`.
    exp: i32,
    /// `2^e` when that is a normal double (else 0: [`scale`] steps there).
    unit: f64,
}

/// `s` rounded to the nearest double, ties to even (as `s as f64`, without the library call).
#[inline]
fn to_f64(s: i128) -> f64 {
    if let Ok(small) = i64::try_from(s) {
        return small as f64;
    }
    // Keep the top 63 bits and fold every dropped bit into a sticky lowest bit: rounding those
    // 63 bits to 53 then decides exactly as rounding all of `s` would.
    let mag = s.unsigned_abs();
    let k = 65 - mag.leading_zeros();
    let sticky = u128::from(mag & ((1u128 << k) - 1) != 0);
    let top = ((mag >> k) | sticky) as u64 as i64;
    // k ≤ 65: 2^k is a normal double and the product exact.
    let x = top as f64 * f64::from_bits(u64::from(k + 1023) << 52);
    if s < 0 {
        -x
    } else {
        x
    }
}

/// Headroom of the integer sums: every sum of the fitted values stays below `2^126`.
const SUM_BITS: i32 = 126;

/// `x = m · 2^k` with `m` an integer (sign included), or `None` for 0 and non-finite `x`.
fn decompose(x: f64) -> Option<(i64, i32)> {
    if x == 0.0 || !x.is_finite() {
        return None;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = (bits & ((1u64 << 52) - 1)) as i64;
    let (mut m, mut k) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1i64 << 52), biased - 1075)
    };
    let tz = m.trailing_zeros() as i32;
    m >>= tz;
    k += tz;
    Some((if x < 0.0 { -m } else { m }, k))
}

/// `x · 2^e`, exact whenever the result is a normal double.
fn scale(mut x: f64, mut e: i32) -> f64 {
    // 2^±1000 are normal doubles; stepping by them keeps every factor representable.
    while e > 1000 {
        x *= f64::from_bits(((1000 + 1023) as u64) << 52);
        e -= 1000;
    }
    while e < -1000 {
        x *= f64::from_bits(((1023 - 1000) as u64) << 52);
        e += 1000;
    }
    x * f64::from_bits(((e + 1023) as u64) << 52)
}

impl Grid {
    /// The grid for sums of (any subset of) `values`: finite numbers of any sign. Non-finite
    /// values are ignored here; [`Grid::fix`] maps them to 0 (callers validate first).
    pub fn fitted(values: impl IntoIterator<Item = f64>) -> Grid {
        let mut finest = i32::MAX;
        let mut total = 0.0f64;
        for x in values {
            if let Some((_, k)) = decompose(x) {
                finest = finest.min(k);
                total += x.abs();
            }
        }
        if finest == i32::MAX {
            return Grid::with_exp(0);
        }
        // `total` is within a relative 2⁻⁴⁰ of the exact total; one binary order of margin
        // more than covers it.
        let (_, top_exp) = frexp(total);
        Grid::with_exp(finest.max(top_exp + 1 - SUM_BITS))
    }

    fn with_exp(exp: i32) -> Grid {
        let unit = if (-1022..=1023).contains(&exp) {
            f64::from_bits(((exp + 1023) as u64) << 52)
        } else {
            0.0
        };
        Grid { exp, unit }
    }

    /// `x` in units of the quantum: exact when `x` is a multiple of it (always, for the values
    /// the grid was fitted to, but in the coarsened case), else rounded to the nearest, ties to
    /// even.
    pub fn fix(&self, x: f64) -> i128 {
        let Some((m, k)) = decompose(x) else {
            return 0;
        };
        let shift = k - self.exp;
        if shift >= 0 {
            // Fitted values keep m · 2^shift below 2^126; saturate anything else.
            let bits = 64 - m.unsigned_abs().leading_zeros() as i32;
            if shift + bits > SUM_BITS {
                return if m < 0 {
                    -(1i128 << SUM_BITS)
                } else {
                    1i128 << SUM_BITS
                };
            }
            (m as i128) << shift
        } else {
            let drop = (-shift).min(64) as u32;
            let mag = m.unsigned_abs() as u128;
            let q = mag >> drop;
            let rem = mag - (q << drop);
            let half = 1u128 << (drop - 1);
            let q = if rem > half || (rem == half && q & 1 == 1) {
                q + 1
            } else {
                q
            };
            if m < 0 {
                -(q as i128)
            } else {
                q as i128
            }
        }
    }

    /// The sum `s` (in units of the quantum) rounded once to the nearest double.
    #[inline]
    pub fn float(&self, s: i128) -> f64 {
        // One rounding to the nearest double; scaling by 2^e is exact (in the normal range).
        if self.unit != 0.0 {
            to_f64(s) * self.unit
        } else {
            scale(to_f64(s), self.exp)
        }
    }
}

/// `(m, e)` with `x = m · 2^e`, `0.5 ≤ |m| < 1` (for finite, non-zero `x`).
fn frexp(x: f64) -> (f64, i32) {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: normalise first.
        let (m, e) = frexp(x * f64::from_bits(((64 + 1023) as u64) << 52));
        return (m, e - 64);
    }
    let e = biased - 1022;
    let m = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1022u64 << 52));
    (m, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_exact_multiples() {
        let values = [0.1, 0.2, 0.3, 1e-5, 7.0, 0.0];
        let g = Grid::fitted(values);
        for x in values {
            assert_eq!(g.float(g.fix(x)), x, "{x}");
        }
    }

    /// 0.1 + 0.2 is 0.30000000000000004 in doubles summed left to right; the exact sum of the two
    /// doubles is 0.3000000000000000166…, whose nearest double is 0.30000000000000004 too. Taking
    /// 0.2 back out gives 0.1 exactly (left-to-right doubles give 0.10000000000000003).
    #[test]
    fn adding_and_removing_is_exact() {
        let g = Grid::fitted([0.1, 0.2]);
        let s = g.fix(0.1) + g.fix(0.2);
        assert_eq!(g.float(s), 0.30000000000000004);
        assert_eq!(g.float(s - g.fix(0.2)), 0.1);
        assert_ne!((0.1f64 + 0.2) - 0.2, 0.1);
    }

    /// Order does not matter: every permutation of a list gives the same bits.
    #[test]
    fn sums_do_not_depend_on_order() {
        let values = [0.1, 1e-9, 3.3, 2.0 / 3.0, 1e3, 1e-12, 0.7];
        let g = Grid::fitted(values);
        let forward: i128 = values.iter().map(|&x| g.fix(x)).sum();
        let backward: i128 = values.iter().rev().map(|&x| g.fix(x)).sum();
        assert_eq!(forward, backward);
        let naive_fwd: f64 = values.iter().sum();
        let naive_bwd: f64 = values.iter().rev().sum();
        let exact = g.float(forward);
        assert!((exact - naive_fwd).abs() <= 4.0 * f64::EPSILON * naive_fwd);
        assert!((exact - naive_bwd).abs() <= 4.0 * f64::EPSILON * naive_bwd);
    }

    /// Values spanning more than 126 binary orders: the tiny one rounds to the coarsened
    /// quantum, and sums stay consistent.
    #[test]
    fn a_wide_span_coarsens_the_grid() {
        let g = Grid::fitted([1e30, 1e-30, 1.0]);
        assert_eq!(g.float(g.fix(1e30)), 1e30);
        assert_eq!(g.float(g.fix(1.0)), 1.0);
        let s = g.fix(1e30) + g.fix(1e-30) - g.fix(1e30);
        assert_eq!(s, g.fix(1e-30));
        assert!(g.float(g.fix(1e-30)) < 1e-25);
    }

    /// The fast conversion rounds as `as f64` does, around the 2^63 and ties boundaries.
    #[test]
    fn conversion_matches_as_f64() {
        let mut cases: Vec<i128> = vec![0, 1, -1, i64::MAX as i128, i64::MIN as i128 - 1];
        for k in 53..127 {
            let p = 1i128 << k;
            let half = 1i128 << (k - 53);
            for d in [-1, 0, 1] {
                cases.extend([p + half + d, p + 3 * half + d, p - 1 + d, -(p + half + d)]);
            }
        }
        cases.push(i128::MAX >> 1);
        for s in cases {
            assert_eq!(to_f64(s).to_bits(), (s as f64).to_bits(), "{s}");
        }
    }

    #[test]
    fn subnormals_and_signs() {
        let (tiny, small) = (f64::from_bits(3), f64::from_bits(1 << 40));
        let g = Grid::fitted([tiny, small]);
        assert_eq!(g.float(g.fix(tiny)), tiny);
        assert_eq!(g.float(g.fix(small) + g.fix(tiny)), small + tiny);
        let g = Grid::fitted([0.75, -2.5]);
        assert_eq!(g.float(g.fix(-2.5) + g.fix(0.75)), -1.75);
        assert_eq!(g.fix(f64::NAN), 0);
        assert_eq!(Grid::fitted([0.0]).fix(0.0), 0);
    }
}
