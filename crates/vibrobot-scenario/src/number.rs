//! Numbers as a reader sees them: printed to the digits that mean something, never `-0`.
//! Files keep full precision; these are for the terminal and Markdown.

/// `v` to `decimals` decimals, or `0` where it rounds to zero: a minimum that is round-off
/// (a speed of -4.7e-25 m/s) would otherwise print as "-0.0000".
pub fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-').trim_start_matches(['0', '.']).is_empty() {
        "0".into()
    } else {
        s
    }
}

/// `v` to `decimals` decimals with its sign (`+1.5`, `-0.3`), or unsigned zero (`0.0`) where
/// it rounds to zero.
pub fn signed(v: f64, decimals: usize) -> String {
    if fixed(v, decimals) == "0" {
        format!("{:.decimals$}", 0.0)
    } else {
        format!("{v:+.decimals$}")
    }
}

/// `v` with `digits` significant digits (at least 1): plain between 1e-4 and 1e6, else in
/// powers of ten (`3.59e-13`); `0` at zero.
pub fn significant(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let exponent = v.abs().log10().floor();
    if !(-4.0..6.0).contains(&exponent) {
        let s = format!("{v:.*e}", digits - 1);
        let (mantissa, power) = s.split_once('e').expect("an e-format number has an exponent");
        return format!("{mantissa}e{power}");
    }
    fixed(v, (digits as i64 - 1 - exponent as i64).max(0) as usize)
}

/// `v ± se` with the standard error to two significant digits and `v` to the same decimal
/// place (`0.02803 ± 0.00017`); `v` to `fallback` significant digits where `se` is zero or not
/// finite.
pub fn with_error(v: f64, se: f64, fallback: usize) -> (String, String) {
    if !(se.is_finite() && se > 0.0) {
        return (significant(v, fallback), significant(se, 2));
    }
    let decimals = 1 - se.log10().floor() as i64;
    if decimals > 12 {
        return (significant(v, fallback), significant(se, 2));
    }
    let decimals = decimals.max(0) as usize;
    (fixed(v, decimals), fixed(se, decimals))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_off_prints_as_zero() {
        // The defect: a round-off minimum printed with its sign.
        assert_eq!(format!("{:.4}", -4.7e-25), "-0.0000");
        assert_eq!(fixed(-4.7e-25, 4), "0");
        assert_eq!(fixed(-4e-5, 4), "0");
        assert_eq!(fixed(0.0, 3), "0");
        assert_eq!(fixed(-6e-5, 4), "-0.0001");
        assert_eq!(fixed(0.07512, 4), "0.0751");
        assert_eq!(fixed(-12.3456, 3), "-12.346");
        assert_eq!(fixed(100.0, 0), "100");
    }

    #[test]
    fn a_signed_zero_has_no_sign() {
        assert_eq!(format!("{:+.1}", -0.04), "-0.0");
        assert_eq!(signed(-0.04, 1), "0.0");
        assert_eq!(signed(0.04, 1), "0.0");
        assert_eq!(signed(-0.06, 1), "-0.1");
        assert_eq!(signed(2.25, 1), "+2.2");
    }

    #[test]
    fn significant_digits_only() {
        assert_eq!(significant(0.0000000000003587338759380998, 3), "3.59e-13");
        assert_eq!(significant(0.0751234, 4), "0.07512");
        assert_eq!(significant(6.793737901615674, 5), "6.7937");
        assert_eq!(significant(-4.7e-25, 3), "-4.70e-25");
        assert_eq!(significant(1234.5678, 6), "1234.57");
        assert_eq!(significant(0.0, 4), "0");
        assert_eq!(significant(2.0e7, 2), "2.0e7");
    }

    #[test]
    fn a_value_carries_the_digits_its_error_allows() {
        assert_eq!(with_error(0.0280312345, 0.000171234, 6), ("0.02803".into(), "0.00017".into()));
        assert_eq!(with_error(0.5, 16.86, 4), ("0".into(), "17".into()));
        assert_eq!(with_error(2.5e-14, 3.1e-15, 4), ("2.500e-14".into(), "3.1e-15".into()));
        assert_eq!(with_error(1.23456, 0.0, 4), ("1.235".into(), "0".into()));
    }
}
