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
