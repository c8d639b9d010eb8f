//! A quantity written as text (`"8.5 in"`) read into the SI value a reader expects.

use std::fmt;

use crate::{unit, Unit};

/// Why a quantity could not be read; the message names the text and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub enum ParseError {
    /// No number at the start.
    NoNumber { text: String },
    /// A unit this table does not know.
    UnknownUnit { text: String, unit: String },
    /// A unit of another dimension than the reader's.
    WrongDimension {
        text: String,
        unit: &'static Unit,
        expected: &'static Unit,
    },
    /// The reader's own unit is not in the table (a programming error, reported not hidden).
    UnknownExpected { expected: String },
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseError::NoNumber { text } => {
                write!(
                    f,
                    "\"{text}\" is no quantity: a number, then a unit (\"8.5 in\")"
                )
            }
            ParseError::UnknownUnit { text, unit } => write!(
                f,
                "\"{text}\": unknown unit \"{unit}\" (the units read are listed in docs/UNITS.md)"
            ),
            ParseError::WrongDimension {
                text,
                unit,
                expected,
            } => write!(
                f,
                "\"{text}\" is {} ({}), but {} ({}) is expected here",
                unit.dimension.noun(),
                unit.name,
                expected.dimension.noun(),
                expected.name
            ),
            ParseError::UnknownExpected { expected } => {
                write!(f, "the expected unit \"{expected}\" is not defined")
            }
        }
    }
}

impl std::error::Error for ParseError {}

/// `text` (`"8.5 in"`, `"25 klbf"`, `"12½ in"`, `8.5"`, `"100e3 N"`) as a value of the SI
/// unit `expected` (`"m"`, `"N"`, …): the number times its unit's factor over `expected`'s.
/// A bare number is already in `expected`.
pub fn parse(text: &str, expected: &str) -> Result<f64, ParseError> {
    let want = unit(expected).ok_or_else(|| ParseError::UnknownExpected {
        expected: expected.to_string(),
    })?;
    let trimmed = text.trim();
    let split = number_end(trimmed);
    let number = fractions(&trimmed[..split]);
    let value: f64 = number.parse().map_err(|_| ParseError::NoNumber {
        text: text.to_string(),
    })?;
    if !value.is_finite() {
        return Err(ParseError::NoNumber {
            text: text.to_string(),
        });
    }
    let rest = trimmed[split..].trim();
    if rest.is_empty() {
        return Ok(value);
    }
    let given = unit(rest).ok_or_else(|| ParseError::UnknownUnit {
        text: text.to_string(),
        unit: rest.to_string(),
    })?;
    if given.dimension != want.dimension {
        return Err(ParseError::WrongDimension {
            text: text.to_string(),
            unit: given,
            expected: want,
        });
    }
    Ok(want.from_si(given.to_si(value)))
}

/// Where the number at the start of `text` ends: digits, sign, point, exponent and the
/// vulgar fractions of pipe and hole sizes (`12¼`).
fn number_end(text: &str) -> usize {
    let mut end = 0;
    let mut previous = None;
    for (i, c) in text.char_indices() {
        let part = c.is_ascii_digit()
            || c == '.'
            || matches!(c, '¼' | '½' | '¾')
            || ((c == '+' || c == '-') && matches!(previous, None | Some('e') | Some('E')))
            || ((c == 'e' || c == 'E')
                && previous.is_some_and(|p: char| p.is_ascii_digit() || p == '.')
                && text[i + 1..].starts_with(|n: char| n.is_ascii_digit() || n == '-' || n == '+'));
        if !part {
            break;
        }
        end = i + c.len_utf8();
        previous = Some(c);
    }
    end
}

/// `12¼` as `12.25`.
fn fractions(number: &str) -> String {
    for (symbol, decimals) in [('¼', ".25"), ('½', ".5"), ('¾', ".75")] {
        if let Some(whole) = number.strip_suffix(symbol) {
            let whole = if whole.is_empty() { "0" } else { whole };
            return format!("{whole}{decimals}");
        }
    }
    number.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_quantities_read_into_si() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(parse("8.5 in", "m").unwrap(), 0.2159));
        assert!(close(parse("8½ in", "m").unwrap(), 0.2159));
        assert!(close(parse("12¼\"", "m").unwrap(), 0.31115));
        assert!(close(parse("25 klbf", "N").unwrap(), 111_205.540_381_512_5));
        assert!(close(
            parse("120 rpm", "rad/s").unwrap(),
            4.0 * std::f64::consts::PI
        ));
        assert!(close(parse("12500 ft", "m").unwrap(), 3810.0));
        assert!(close(
            parse("10.2 ppg", "kg/m3").unwrap(),
            1_222.229_558_632_345_6
        ));
        assert!(close(parse("600 gpm", "m3/s").unwrap(), 0.037_854_117_84));
        assert!(close(parse("-1.5e3 N", "N").unwrap(), -1500.0));
        assert!(close(parse("30 s", "s").unwrap(), 30.0));
        assert!(close(parse("15 kN", "N").unwrap(), 15e3));
        // A bare number is the expected unit's.
        assert_eq!(parse(" 100e3 ", "N").unwrap(), 100e3);
    }

    #[test]
    fn a_quantity_of_another_dimension_is_refused_with_both_named() {
        let e = parse("25 klbf", "m").unwrap_err().to_string();
        assert_eq!(
            e,
            "\"25 klbf\" is a force (klbf), but a length (m) is expected here"
        );
        assert!(
            parse("1 rpm", "Hz").is_err(),
            "FMI counts the radian: rpm is no frequency"
        );
    }

    #[test]
    fn malformed_text_is_refused_by_what_is_wrong() {
        assert!(matches!(parse("in", "m"), Err(ParseError::NoNumber { .. })));
        assert!(matches!(parse("", "m"), Err(ParseError::NoNumber { .. })));
        assert!(matches!(
            parse("1..2 m", "m"),
            Err(ParseError::NoNumber { .. })
        ));
        assert!(matches!(
            parse("1e400 N", "N"),
            Err(ParseError::NoNumber { .. })
        ));
        assert!(matches!(
            parse("NaN", "N"),
            Err(ParseError::NoNumber { .. })
        ));
        let e = parse("3 furlong", "m").unwrap_err().to_string();
        assert!(e.contains("unknown unit \"furlong\""), "{e}");
        assert!(matches!(
            parse("1 m", "m/fortnight"),
            Err(ParseError::UnknownExpected { .. })
        ));
    }
}
