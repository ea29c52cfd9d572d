//! The bounds-checked reader of a message's header section. Both the header fields (in `decode`)
//! and the label tags (in `labels`) are read with it, so it is separate from either.

use super::error::MessageError;

/// Reads the header section. Every read is bounds-checked, so a short or corrupted header is an
/// error, never a panic.
pub(super) struct Reader<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Reader<'a> {
    fn truncated(&self, n: usize) -> MessageError {
        MessageError::TruncatedHeader {
            needed: self.pos.saturating_add(n),
            len: self.bytes.len(),
        }
    }

    pub(super) fn take(&mut self, n: usize) -> Result<&'a [u8], MessageError> {
        let slice = self
            .pos
            .checked_add(n)
            .and_then(|end| self.bytes.get(self.pos..end))
            .ok_or_else(|| self.truncated(n))?;
        self.pos += n;
        Ok(slice)
    }

    pub(super) fn array<const N: usize>(&mut self) -> Result<[u8; N], MessageError> {
        let chunk = self
            .bytes
            .get(self.pos..)
            .and_then(|rest| rest.first_chunk::<N>())
            .copied()
            .ok_or_else(|| self.truncated(N))?;
        self.pos += N;
        Ok(chunk)
    }

    pub(super) fn u8(&mut self) -> Result<u8, MessageError> {
        Ok(self.array::<1>()?[0])
    }
    pub(super) fn u16(&mut self) -> Result<u16, MessageError> {
        self.array().map(u16::from_le_bytes)
    }
    pub(super) fn u32(&mut self) -> Result<u32, MessageError> {
        self.array().map(u32::from_le_bytes)
    }
    pub(super) fn u64(&mut self) -> Result<u64, MessageError> {
        self.array().map(u64::from_le_bytes)
    }
    pub(super) fn f64(&mut self) -> Result<f64, MessageError> {
        self.u64().map(f64::from_bits)
    }
}
