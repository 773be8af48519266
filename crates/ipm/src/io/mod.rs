//! Readers for the public test-problem formats: SDPA sparse (`.dat-s`) and free MPS.
//!
//! Both readers work on the whole text, never panic on malformed input, and report the first
//! problem as a [`ReadError`] naming the 1-based line. Each format's `to_conic` maps the
//! parsed problem onto [`crate::ConicProblem`]; the module docs of [`sdpa`] and [`mps`] give
//! the sign conventions.

/// `fail!(line, "text {x}")` returns `Err(ReadError::new(line, format!("text {x}")))` from
/// the enclosing function.
macro_rules! fail {
    ($line:expr, $($msg:tt)+) => {
        return Err($crate::io::ReadError::new($line, format!($($msg)+)))
    };
}

pub mod mps;
pub mod sdpa;

/// A malformed input file: the 1-based line where reading failed and what was wrong there.
///
/// For a file that ends too early, `line` is the last line of the file (or 1 when empty).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct ReadError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

impl ReadError {
    pub(crate) fn new(line: usize, message: impl Into<String>) -> Self {
        ReadError {
            line,
            message: message.into(),
        }
    }
}

/// Reads a file to a string, reporting an I/O failure as a `ReadError` on line 0.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, ReadError> {
    let bytes = std::fs::read(path)
        .map_err(|e| ReadError::new(0, format!("cannot read {}: {e}", path.display())))?;
    String::from_utf8(bytes)
        .map_err(|e| ReadError::new(0, format!("{} is not UTF-8 text: {e}", path.display())))
}

/// Parses a real number as written in the data files: Rust's float syntax (`+1.0`, `-.5`,
/// `1.`, `1.0E+00`), plus Fortran's `1.0D+00`. Rejects NaN and infinities, whether written as
/// such or overflowing (`1e999`).
pub(crate) fn parse_real(tok: &str) -> Result<f64, String> {
    // Reject spelled-out special values explicitly so "inf"/"nan" get the non-finite message.
    let v: f64 = match tok.parse::<f64>() {
        Ok(v) => v,
        Err(_) => {
            let fortran: String = tok
                .chars()
                .map(|c| if c == 'd' || c == 'D' { 'e' } else { c })
                .collect();
            if fortran
                .chars()
                .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            {
                return Err(format!("bad number '{tok}'"));
            }
            fortran
                .parse::<f64>()
                .map_err(|_| format!("bad number '{tok}'"))?
        }
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("non-finite number '{tok}'"))
    }
}

#[cfg(test)]
mod tests {
    use super::parse_real;

    #[test]
    fn reals() {
        assert_eq!(parse_real("+1.0"), Ok(1.0));
        assert_eq!(parse_real("-.5"), Ok(-0.5));
        assert_eq!(parse_real("1."), Ok(1.0));
        assert_eq!(parse_real("1.0E+00"), Ok(1.0));
        assert_eq!(parse_real("2.5D-1"), Ok(0.25));
        assert!(parse_real("nan").unwrap_err().contains("non-finite"));
        assert!(parse_real("inf").unwrap_err().contains("non-finite"));
        assert!(parse_real("1e999").unwrap_err().contains("non-finite"));
        assert!(parse_real("x1").unwrap_err().contains("bad number"));
        assert!(parse_real("1.0.0").unwrap_err().contains("bad number"));
        assert!(parse_real("").unwrap_err().contains("bad number"));
    }
}
