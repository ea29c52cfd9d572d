//! The MCAP framing check that runs before the `mcap` crate sees a recording: every record's
//! length, and every length prefix inside a record, must lie within what holds it.
//!
//! It is separate because it reads raw bytes by the MCAP specification's record layouts, not
//! messages: it knows nothing of topics or JSON, and the reader trusts nothing the crate parses
//! until it has passed. Both its checks were found by fuzzing (fuzz/README.md).

/// Opcode of an MCAP chunk record.
pub(super) const OP_CHUNK: u8 = 0x06;

/// One field of a record's body, as far as its length goes.
#[derive(Clone, Copy)]
enum Field {
    /// A fixed number of bytes.
    Fixed(usize),
    /// A u32 length, then that many bytes (a string, a byte array or a map of fixed entries).
    Prefixed32,
    /// A u64 length, then that many bytes.
    Prefixed64,
    /// A u32 byte length, then string–string pairs, each string u32-prefixed.
    StringMap,
}

/// The fields of each record the reader may parse, up to the last length prefix (MCAP
/// specification, records by opcode). The `mcap` crate allocates a string or byte array of the
/// declared length before checking the record holds it, so a 27-byte file could ask for 1.7 GB.
fn layout(opcode: u8) -> &'static [Field] {
    use Field::*;
    match opcode {
        0x01 => &[Prefixed32, Prefixed32],
        0x03 => &[Fixed(2), Prefixed32, Prefixed32, Prefixed32],
        0x04 => &[Fixed(4), Prefixed32, Prefixed32, StringMap],
        0x06 => &[Fixed(28), Prefixed32, Prefixed64],
        0x07 => &[Fixed(2), Prefixed32],
        0x08 => &[Fixed(32), Prefixed32, Fixed(8), Prefixed32],
        0x09 => &[Fixed(16), Prefixed32, Prefixed32, Prefixed64],
        0x0A => &[Fixed(40), Prefixed32, Prefixed32],
        0x0B => &[Fixed(42), Prefixed32],
        0x0C => &[Prefixed32, StringMap],
        0x0D => &[Fixed(16), Prefixed32],
        _ => &[],
    }
}

/// Whether every length prefix in `body` stays within it. A body too short for a fixed field
/// passes: the crate reports that itself, without allocating.
fn lengths_fit(mut body: &[u8], fields: &[Field]) -> bool {
    /// The bytes after a `width`-byte length prefix and what it covers: `None` if they do not
    /// fit, `Some(None)` if the prefix itself is cut off.
    fn prefixed(body: &[u8], width: usize) -> Option<Option<(&[u8], &[u8])>> {
        let Some((len, rest)) = body.split_at_checked(width) else {
            return Some(None);
        };
        let mut n = [0u8; 8];
        n[..width].copy_from_slice(len);
        let n = usize::try_from(u64::from_le_bytes(n)).ok()?;
        rest.split_at_checked(n).map(Some)
    }
    for field in fields {
        let step = match field {
            Field::Fixed(n) => Some(body.get(*n..).map(|rest| (&[][..], rest))),
            Field::Prefixed32 => prefixed(body, 4),
            Field::Prefixed64 => prefixed(body, 8),
            Field::StringMap => match prefixed(body, 4) {
                Some(Some((mut map, rest))) => {
                    // Keys and values alike: each string within the map.
                    let mut fits = true;
                    while fits && !map.is_empty() {
                        match prefixed(map, 4) {
                            Some(Some((_, after))) => map = after,
                            _ => fits = false,
                        }
                    }
                    fits.then_some(Some((&[][..], rest)))
                }
                other => other,
            },
        };
        match step {
            None => return false,
            Some(None) => return true,
            Some(Some((_, rest))) => body = rest,
        }
    }
    true
}

/// Checks that every record length in `bytes` lies within what holds it: each file record within
/// the file and, in each uncompressed chunk, each record within the chunk's records. The `mcap`
/// crate's reader adds and subtracts these lengths unchecked (a length near 2⁶⁴ overflows), so a
/// file is only handed to it once they are known to fit.
///
/// A file that does not end with the MCAP magic was cut short (a crash, a full disk, a partial
/// copy): its last record runs past its end, or stops inside its header. That is not damage: the
/// answer is then `Some(n)`, the length of its complete records, which the reader reads (every
/// complete chunk). A whole file answers `None`, and there a record past the end is damage.
pub(super) fn check_framing(bytes: &[u8]) -> Result<Option<usize>, String> {
    /// One record: opcode, body, and the bytes after it.
    struct Record<'a> {
        opcode: u8,
        body: &'a [u8],
        after: &'a [u8],
    }
    /// The first record of `data`: `None` when fewer than 9 bytes remain, its length when the
    /// body would run past `data`.
    fn record(data: &[u8]) -> Option<Result<Record<'_>, u64>> {
        let (&opcode, rest) = data.split_first()?;
        let (len, rest) = rest.split_first_chunk::<8>()?;
        let len = u64::from_le_bytes(*len);
        Some(
            usize::try_from(len)
                .ok()
                .and_then(|n| rest.split_at_checked(n))
                .map(|(body, after)| Record {
                    opcode,
                    body,
                    after,
                })
                .ok_or(len),
        )
    }
    let whole = bytes.len() >= 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC);
    // Cut inside the magic: nothing complete.
    if !whole && mcap::MAGIC.starts_with(bytes) {
        return Ok(Some(0));
    }
    // Without the magic it is not MCAP at all, which the crate says.
    let Some(mut rest) = bytes.strip_prefix(mcap::MAGIC) else {
        return Ok(None);
    };
    while rest != mcap::MAGIC {
        let Record {
            opcode,
            body,
            after,
        } = match record(rest) {
            None => break,
            Some(Ok(r)) => r,
            Some(Err(_)) if !whole => break,
            Some(Err(len)) => {
                return Err(format!(
                    "a record of {len} bytes at byte {} runs past the file's end",
                    bytes.len() - rest.len()
                ))
            }
        };
        if !lengths_fit(body, layout(opcode)) {
            return Err(format!(
                "a record (opcode {opcode:#04x}) at byte {} declares a field longer than itself",
                bytes.len() - rest.len()
            ));
        }
        if opcode == OP_CHUNK {
            // Start and end time, uncompressed size, uncompressed CRC, the compression (a
            // string), then the records (a byte array).
            let records = body
                .get(28..)
                .and_then(|b| b.split_first_chunk::<4>())
                .and_then(|(n, b)| b.get(u32::from_le_bytes(*n) as usize..).map(|b| (n, b)))
                .and_then(|(n, b)| {
                    let (len, b) = b.split_first_chunk::<8>()?;
                    let len = usize::try_from(u64::from_le_bytes(*len)).ok()?;
                    Some((*n == [0; 4], b.get(..len)?))
                });
            let at = bytes.len() - rest.len();
            let Some((uncompressed, mut inner)) = records else {
                return Err(format!("the chunk at byte {at} is longer than its record"));
            };
            while uncompressed && !inner.is_empty() {
                match record(inner) {
                    Some(Ok(r)) if lengths_fit(r.body, layout(r.opcode)) => inner = r.after,
                    _ => {
                        return Err(format!(
                            "a record in the chunk at byte {at} runs past the chunk's end or \
                             declares a field longer than itself"
                        ))
                    }
                }
            }
        }
        rest = after;
    }
    Ok((!whole).then(|| bytes.len() - rest.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_lengths_fit_their_fields() {
        use Field::*;
        let string = |s: &str| [&(s.len() as u32).to_le_bytes()[..], s.as_bytes()].concat();
        let body = [string("ros1"), string("mdlsim")].concat();
        assert!(lengths_fit(&body, layout(0x01)));
        // A string that claims one byte more than the record holds.
        let mut long = body.clone();
        long[body.len() - 10] += 1;
        assert!(!lengths_fit(&long, &[Prefixed32, Prefixed32]));
        // A map whose key runs past the map.
        let map = [
            &12u32.to_le_bytes()[..],
            &string("key")[..],
            &99u32.to_le_bytes()[..],
        ]
        .concat();
        assert!(!lengths_fit(&map, &[StringMap]));
        // Cut off inside a fixed field: left to the crate, which reports it.
        assert!(lengths_fit(&[0u8; 3], &[Fixed(4), Prefixed32]));
    }
}
