//! The range check every scene table uses: a [`ConfigError`] naming the field, its value
//! and the allowed range, the format `silodem` reports with the line of the field.

use silodem_core::ConfigError;
use std::fmt;

/// `Ok` when `ok`, else the error naming `field`, `value` and what is `allowed`.
pub fn check(
    ok: bool,
    field: &str,
    value: impl fmt::Display,
    allowed: &str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::new(field, value, allowed))
    }
}

/// A field of a table whose `shape` decides its fields: given when the shape `needs` it,
/// absent when it does not (`fill.region`, `[[discharge.outlets]]`).
pub fn shape_field(field: &str, given: bool, needs: bool, shape: &str) -> Result<(), ConfigError> {
    if needs {
        check(
            given,
            field,
            "missing",
            &format!("required for shape = \"{shape}\""),
        )
    } else {
        check(
            !given,
            field,
            "given",
            &format!("absent for shape = \"{shape}\""),
        )
    }
}
