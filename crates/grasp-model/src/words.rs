//! Plain-words formatting of vectors for error messages and reports.

/// Formats a number with up to 4 significant digits, without a negative zero.
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let r = if v.abs() < 5e-13 { 0.0 } else { v };
    let mut s = format!("{:.4}", r);
    if r.abs() >= 1e-3 && r.abs() < 1e4 {
        let mag = r.abs().log10().floor() as i32;
        let decimals = (3 - mag).clamp(0, 6) as usize;
        s = format!("{:.*}", decimals, r);
    } else if r != 0.0 {
        s = format!("{:.3e}", r);
    }
    if s.contains('.') && !s.contains('e') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" {
        s = "0".to_string();
    }
    s
}

/// Formats a vector as `(x, y, z)`.
pub fn vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("({})", parts.join(", "))
}

/// Joins names as `a`, `a and b`, `a, b and c`.
pub fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [init @ .., last] => format!("{} and {}", init.join(", "), last),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_plainly() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-1e-17), "0");
        assert_eq!(num(0.123456), "0.1235");
        assert_eq!(num(12.3456), "12.35");
        assert_eq!(vec(&[0.0, 0.0, -1.0]), "(0, 0, -1)");
        assert_eq!(
            and_list(&["a".into(), "b".into(), "c".into()]),
            "a, b and c"
        );
    }
}
