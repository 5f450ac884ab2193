//! Plain-text tables for the `Display` implementations of the numeric types: numbers to a given
//! number of significant digits (the formatter's precision, 6 by default), columns aligned.

use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Significant digits when the formatter gives no precision (`{}`); `{:.3}` asks for 3.
pub(crate) const DEFAULT_DIGITS: usize = 6;

/// The number of significant digits asked for by `f`.
pub(crate) fn digits(f: &fmt::Formatter<'_>) -> usize {
    f.precision().unwrap_or(DEFAULT_DIGITS).clamp(1, 17)
}

/// `x` to `digits` significant digits, C's `%g` style: fixed notation for `1e-4 ≤ |x| < 10^digits`,
/// scientific otherwise, trailing zeros dropped; `0` for zero, `NaN`, `inf` and `-inf` as Rust
/// writes them.
pub(crate) fn number(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-4..digits as i32).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        let text = format!("{x:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        let text = format!("{x:.*e}", digits - 1);
        match text.split_once('e') {
            Some((mantissa, exp)) if mantissa.contains('.') => format!(
                "{}e{exp}",
                mantissa.trim_end_matches('0').trim_end_matches('.')
            ),
            _ => text,
        }
    }
}

/// `a ± bi` to `digits` significant digits per part.
pub(crate) fn complex(z: Complex<f64>, digits: usize) -> String {
    if z.im == 0.0 {
        return number(z.re, digits);
    }
    let sign = if z.im < 0.0 { '-' } else { '+' };
    format!(
        "{} {sign} {}i",
        number(z.re, digits),
        number(z.im.abs(), digits)
    )
}

/// Writes a table with a header row and labelled rows, each column right-aligned to its widest
/// cell, indented by two spaces, no trailing blanks.
pub(crate) fn table(
    f: &mut fmt::Formatter<'_>,
    header: &[String],
    rows: &[(String, Vec<String>)],
) -> fmt::Result {
    let label_width = rows
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0);
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for (_, cells) in rows {
        for (w, c) in widths.iter_mut().zip(cells) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut line = format!("  {:label_width$}", "");
    for (h, w) in header.iter().zip(&widths) {
        line += &format!("  {h:>w$}");
    }
    writeln!(f, "{}", line.trim_end())?;
    for (label, cells) in rows {
        let mut line = format!("  {label:<label_width$}");
        for (c, w) in cells.iter().zip(&widths) {
            line += &format!("  {c:>w$}");
        }
        writeln!(f, "{}", line.trim_end())?;
    }
    Ok(())
}

/// Writes `name =` and the matrix as a table labelled by `rows` and `columns`, or `name = 0` on
/// one line when every entry is zero.
pub(crate) fn matrix(
    f: &mut fmt::Formatter<'_>,
    name: &str,
    m: &DMatrix<f64>,
    rows: &[String],
    columns: &[String],
) -> fmt::Result {
    if m.iter().all(|x| *x == 0.0) {
        return writeln!(f, "{name} = 0");
    }
    let digits = digits(f);
    writeln!(f, "{name} =")?;
    let body: Vec<(String, Vec<String>)> = rows
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let cells = (0..m.ncols()).map(|j| number(m[(i, j)], digits)).collect();
            (label.clone(), cells)
        })
        .collect();
    table(f, columns, &body)
}

/// `count` followed by the singular or plural of `noun`.
pub(crate) fn count(count: usize, singular: &str, plural: &str) -> String {
    format!("{count} {}", if count == 1 { singular } else { plural })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_like_printf_g() {
        assert_eq!(number(0.0, 6), "0");
        assert_eq!(number(1.0, 6), "1");
        assert_eq!(number(-0.5, 6), "-0.5");
        assert_eq!(number(std::f64::consts::PI, 6), "3.14159");
        assert_eq!(number(1.0 / 3.0, 3), "0.333");
        assert_eq!(number(123456.0, 6), "123456");
        assert_eq!(number(1234567.0, 6), "1.23457e6");
        assert_eq!(number(1e10, 6), "1e10");
        assert_eq!(number(2.5e-5, 6), "2.5e-5");
        assert_eq!(number(0.0001, 6), "0.0001");
        assert_eq!(number(f64::NAN, 6), "NaN");
        assert_eq!(complex(Complex::new(-0.25, -2.0), 6), "-0.25 - 2i");
        assert_eq!(count(1, "input", "inputs"), "1 input");
        assert_eq!(count(0, "input", "inputs"), "0 inputs");
    }
}
