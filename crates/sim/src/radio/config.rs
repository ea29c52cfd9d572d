//! The radio channel's settings: latency, bandwidth, loss, corruption and range, their defaults
//! and their validation. Plain serde data, separate from the transport so that a mission
//! description can carry and check it without the radio's state.

use mdl_core::bounds::Bound;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The radio channel's properties. Times are seconds, sizes bytes.
///
/// Each robot's transmitter sends one message at a time: a message of `b` bytes occupies it for
/// `b / bandwidth` seconds (its airtime), starting when the sender's previous message is off the
/// air, and arrives `latency` seconds after its last byte left. A broadcast is sent once, whatever
/// the number of recipients. So a robot that broadcasts more bytes per second than the bandwidth
/// falls behind, and what its team hears of it lags more and more. Robots do not share the medium:
/// one robot's airtime does not delay another's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadioConfig {
    /// Seconds from a message's last byte leaving the sender to its delivery, in
    /// [0, 10⁶]. A message is never heard at the instant it is sent (see the module docs).
    pub latency: f64,
    /// Bytes per second a transmitter sends, in (0, 10¹²]; 125 000 (1 Mbit/s) by default.
    pub bandwidth: f64,
    /// Probability that a delivery to one recipient is lost, in `[0, 1]`. Each recipient of a
    /// broadcast is decided independently.
    pub loss: f64,
    /// Probability that a delivery that is not lost arrives corrupted, in `[0, 1]`.
    pub corruption: f64,
    /// How many bytes of a corrupted message are altered, ≥ 1 (all of them if the message is
    /// shorter). Each altered byte is XORed with a non-zero mask, so a corrupted non-empty message
    /// always differs from what was sent.
    pub corrupt_bytes: u32,
    /// The largest sender–recipient distance, world units, inclusive; `None` for no limit.
    pub range: Option<f64>,
}

/// The highest bandwidth a radio may have, bytes per second (10¹², a terabyte a second).
pub const MAX_BANDWIDTH: f64 = 1e12;

impl Default for RadioConfig {
    /// A perfect 1 Mbit/s radio with 10 ms of latency.
    fn default() -> Self {
        Self {
            latency: 0.01,
            bandwidth: 125_000.0,
            loss: 0.0,
            corruption: 0.0,
            corrupt_bytes: 4,
            range: None,
        }
    }
}

/// A [`RadioConfig`] field that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RadioError {
    /// A field's value is outside what it accepts.
    #[error("radio.{field} is {value}: {why}")]
    Invalid {
        /// The field's name within the radio configuration, e.g. `loss`.
        field: &'static str,
        /// The value it was given, as printed in the message.
        value: String,
        /// What the field accepts.
        why: &'static str,
    },
}

fn invalid(field: &'static str, value: impl ToString, why: &'static str) -> RadioError {
    RadioError::Invalid {
        field,
        value: value.to_string(),
        why,
    }
}

impl RadioConfig {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), RadioError> {
        if !Bound::SECONDS_OR_ZERO.contains(self.latency) {
            return Err(invalid(
                "latency",
                mdl_core::bounds::show(self.latency),
                "must be a finite number of seconds in [0, 1e6]",
            ));
        }
        if !Bound::above(0.0, MAX_BANDWIDTH).contains(self.bandwidth) {
            return Err(invalid(
                "bandwidth",
                mdl_core::bounds::show(self.bandwidth),
                "must be a finite number of bytes per second in (0, 1e12]",
            ));
        }
        for (field, p) in [("loss", self.loss), ("corruption", self.corruption)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(invalid(field, p, "must be a probability in [0, 1]"));
            }
        }
        if self.corrupt_bytes == 0 {
            return Err(invalid("corrupt_bytes", self.corrupt_bytes, "must be >= 1"));
        }
        if let Some(r) = self.range {
            if !Bound::LENGTH.contains(r) {
                return Err(invalid(
                    "range",
                    mdl_core::bounds::show(r),
                    "must be a finite number in (0, 1e6] (omit it for no limit)",
                ));
            }
        }
        Ok(())
    }

    /// Microseconds `bytes` bytes occupy a transmitter.
    pub fn airtime_micros(&self, bytes: usize) -> u64 {
        crate::clock::micros(bytes as f64 / self.bandwidth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_defaults_and_unknown_fields() {
        let c: RadioConfig = toml::from_str("").unwrap();
        assert_eq!(c, RadioConfig::default());
        let c: RadioConfig = toml::from_str("loss = 0.1\nrange = 30.0\n").unwrap();
        assert_eq!(c.loss, 0.1);
        assert_eq!(c.range, Some(30.0));
        assert_eq!((c.latency, c.bandwidth), (0.01, 125_000.0));
        let e = toml::from_str::<RadioConfig>("los = 0.1\n").unwrap_err();
        assert!(e.to_string().contains("los"), "{e}");
    }
}
