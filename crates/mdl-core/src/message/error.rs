//! Everything that can go wrong encoding or decoding a map message, in one enum: the encoder and
//! the decoder share it, and so do the tiling and label parts below them.

use thiserror::Error;

use super::header::FORMAT_VERSION;
use crate::grid::{GridError, GridSpec};

#[derive(Debug, Clone, PartialEq, Error)]
pub enum MessageError {
    #[error("not a map message: bad magic bytes \"{}\" (expected \"MDLM\")", .found.escape_ascii())]
    BadMagic { found: [u8; 4] },
    #[error("unsupported map message format version {found} (this build reads version {FORMAT_VERSION})")]
    UnsupportedVersion { found: u8 },
    #[error(
        "truncated map message header: it needs at least {needed} bytes, the message has {len}"
    )]
    TruncatedHeader { needed: usize, len: usize },
    #[error(
        "map message header checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): \
         the header is corrupted"
    )]
    HeaderChecksum { stored: u32, computed: u32 },
    #[error("invalid grid spec in map message header: {0}")]
    /// The grid error is part of the message, so it is not also the source (an error chain would
    /// print it twice).
    InvalidSpec(GridError),
    #[error("map message tile_size is 0: tiles must be at least 1 cell wide")]
    ZeroTileSize,
    #[error("label {label} in the map message header has unknown tag kind {kind}")]
    BadTagKind { label: u8, kind: u8 },
    #[error("label {label} in the map message header is a note whose text is not valid UTF-8")]
    BadNoteText { label: u8 },
    #[error("the label table has {count} tags; a map message carries at most 255")]
    TooManyLabels { count: usize },
    #[error("label {label} is a note of {len} bytes; a map message carries at most 65535")]
    NoteTooLong { label: u8, len: usize },
    #[error("the header's grid spec {header:?} is not the map's grid spec {map:?}")]
    SpecMismatch { header: GridSpec, map: GridSpec },
    #[error("the map message is on grid {found:?}, not on the receiver's grid {expected:?}")]
    OtherGrid { found: GridSpec, expected: GridSpec },
}

impl From<GridError> for MessageError {
    fn from(e: GridError) -> Self {
        MessageError::InvalidSpec(e)
    }
}
