//! Number formatting shared by the validate table and the command line.

/// A number with six significant digits: fixed notation for magnitudes in [1e-3, 1e6),
/// scientific otherwise, trailing zeros trimmed.
#[must_use]
pub fn significant(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs();
    if (1e-3..1e6).contains(&magnitude) {
        let digits = 5 - magnitude.log10().floor() as i32;
        let s = format!("{:.*}", digits.max(0) as usize, x);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((mantissa, exponent)) => {
                let m = if mantissa.contains('.') {
                    mantissa.trim_end_matches('0').trim_end_matches('.')
                } else {
                    mantissa
                };
                format!("{m}e{exponent}")
            }
            None => s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_six_significant_digits() {
        assert_eq!(significant(62.5), "62.5");
        assert_eq!(significant(2.236_067_977_499_79), "2.23607");
        assert_eq!(significant(4.72e6), "4.72e6");
        assert_eq!(significant(0.123_002), "0.123002");
        assert_eq!(significant(1e-4), "1e-4");
        assert_eq!(significant(-0.5), "-0.5");
        assert_eq!(significant(183.936), "183.936");
    }
}
