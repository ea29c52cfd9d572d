//! Typed fields of one recorded JSON message, each error naming the topic and the field, and the
//! robot number in a `/robot<i>/…` topic.
//!
//! It is separate from the decoding of messages into channels so that a field's rules (a time is
//! at least 0, an integer fits its type, an absent point is an older recording) are written once
//! and read alike on every topic.

use base64::Engine as _;
use mdl_core::GridSpec;
use serde_json::Value;

pub(super) fn field<'a>(v: &'a Value, topic: &str, key: &str) -> Result<&'a Value, String> {
    v.get(key)
        .ok_or_else(|| format!("{topic}: a message has no field `{key}`"))
}

pub(super) fn number(v: &Value, topic: &str, key: &str) -> Result<f64, String> {
    field(v, topic, key)?
        .as_f64()
        .ok_or_else(|| format!("{topic}: field `{key}` is not a number"))
}

/// Field `key`, an instant in seconds of mission clock: a number, at least 0.
pub(super) fn time(v: &Value, topic: &str, key: &str) -> Result<f64, String> {
    let t = number(v, topic, key)?;
    if t >= 0.0 {
        Ok(t)
    } else {
        Err(format!(
            "{topic}: field `{key}` is {t}, a time before the mission's start"
        ))
    }
}

pub(super) fn integer(v: &Value, topic: &str, key: &str) -> Result<u64, String> {
    field(v, topic, key)?
        .as_u64()
        .ok_or_else(|| format!("{topic}: field `{key}` is not a non-negative integer"))
}

/// Field `key`, a non-negative integer that fits `T` (no silent truncation of a value that does
/// not).
pub(super) fn integer_as<T: TryFrom<u64>>(v: &Value, topic: &str, key: &str) -> Result<T, String> {
    let n = integer(v, topic, key)?;
    T::try_from(n).map_err(|_| {
        format!(
            "{topic}: field `{key}` is {n}, more than this field can hold ({})",
            std::any::type_name::<T>()
        )
    })
}

/// The optional field `key`, an `[x, y]` pair of numbers: `None` when absent (older recordings).
pub(super) fn point(v: &Value, topic: &str, key: &str) -> Result<Option<[f64; 2]>, String> {
    let Some(p) = v.get(key) else {
        return Ok(None);
    };
    match p.as_array().map(Vec::as_slice) {
        Some([x, y]) => x.as_f64().zip(y.as_f64()).map(|(x, y)| Some([x, y])),
        _ => None,
    }
    .ok_or_else(|| format!("{topic}: field `{key}` is not a pair of numbers [x, y]"))
}

/// A `foxglove.Grid` message as written by the recorder: b1 and b2 interleaved per cell.
pub(super) fn grid(v: &Value, topic: &str) -> Result<(GridSpec, Vec<u8>, Vec<u8>), String> {
    let width = integer(v, topic, "column_count")?;
    let res = number(field(v, topic, "cell_size")?, topic, "x")?;
    let position = field(field(v, topic, "pose")?, topic, "position")?;
    let (ox, oy) = (number(position, topic, "x")?, number(position, topic, "y")?);
    let data = field(v, topic, "data")?
        .as_str()
        .ok_or_else(|| format!("{topic}: field `data` is not a string"))?;
    let data = base64::engine::general_purpose::STANDARD
        .decode(data)
        .map_err(|e| format!("{topic}: field `data` is not base64: {e}"))?;
    let row = width.saturating_mul(2);
    if row == 0 || !(data.len() as u64).is_multiple_of(row) {
        return Err(format!(
            "{topic}: {} bytes of data do not make rows of {width} cells (2 bytes each)",
            data.len()
        ));
    }
    let height = data.len() as u64 / row;
    let spec = GridSpec::new(
        u32::try_from(width).map_err(|_| format!("{topic}: {width} columns is too many"))?,
        u32::try_from(height).map_err(|_| format!("{topic}: {height} rows is too many"))?,
        res,
        ox,
        oy,
    )
    .map_err(|e| format!("{topic}: {e}"))?;
    let occupancy = data.iter().step_by(2).copied().collect();
    let known = data.iter().skip(1).step_by(2).copied().collect();
    Ok((spec, occupancy, known))
}
