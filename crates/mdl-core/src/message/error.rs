//! Everything that can go wrong encoding or decoding a map message, in one enum: the encoder and
//! the decoder share it, and so do the tiling and label parts below them.

use thiserror::Error;

use super::header::FORMAT_VERSION;
use crate::grid::{GridError, GridSpec};

/// Why a map could not be encoded, or a message not decoded. A bad tile is not an error: the
/// decoder drops it ([`DecodedMap::dropped_tiles`](super::DecodedMap::dropped_tiles)).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MessageError {
    /// The message does not start with [`MAGIC`](super::MAGIC).
    #[error("not a map message: bad magic bytes \"{}\" (expected \"MDLM\")", .found.escape_ascii())]
    BadMagic {
        /// The first four bytes received.
        found: [u8; 4],
    },
    /// The message is in a format version other than [`FORMAT_VERSION`].
    #[error("unsupported map message format version {found} (this build reads version {FORMAT_VERSION})")]
    UnsupportedVersion {
        /// The format version the message names.
        found: u8,
    },
    /// The message ends inside its header section (fixed fields, labels, presence bitmap or
    /// header checksum).
    #[error(
        "truncated map message header: it needs at least {needed} bytes, the message has {len}"
    )]
    TruncatedHeader {
        /// Bytes the header needs up to the end of the field being read.
        needed: usize,
        /// Bytes the message has.
        len: usize,
    },
    /// The header's CRC32 does not match its bytes.
    #[error(
        "map message header checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): \
         the header is corrupted"
    )]
    HeaderChecksum {
        /// The checksum the message carries.
        stored: u32,
        /// The checksum of the header bytes as received.
        computed: u32,
    },
    /// The header's grid is not a valid [`GridSpec`].
    ///
    /// The grid error is part of the message, so it is not also the source (an error chain would
    /// print it twice).
    #[error("invalid grid spec in map message header: {0}")]
    InvalidSpec(GridError),
    /// The header's tile size is 0.
    #[error("map message tile_size is 0: tiles must be at least 1 cell wide")]
    ZeroTileSize,
    /// A tag in the header has a kind code the format does not define.
    #[error("label {label} in the map message header has unknown tag kind {kind}")]
    BadTagKind {
        /// The label (1–255) whose tag is bad.
        label: u8,
        /// The kind code read.
        kind: u8,
    },
    /// A note tag's text in the header is not valid UTF-8.
    #[error("label {label} in the map message header is a note whose text is not valid UTF-8")]
    BadNoteText {
        /// The label (1–255) whose note is bad.
        label: u8,
    },
    /// Encoding: the map's label table has more than 255 tags.
    #[error("the label table has {count} tags; a map message carries at most 255")]
    TooManyLabels {
        /// Tags in the table.
        count: usize,
    },
    /// Encoding: a note is longer than 65535 bytes.
    #[error("label {label} is a note of {len} bytes; a map message carries at most 65535")]
    NoteTooLong {
        /// The label (1–255) of the note.
        label: u8,
        /// The note's length, bytes of UTF-8.
        len: usize,
    },
    /// Encoding: the header names a grid other than the map's.
    #[error("the header's grid spec {header:?} is not the map's grid spec {map:?}")]
    SpecMismatch {
        /// The grid in the header.
        header: GridSpec,
        /// The grid the map is on.
        map: GridSpec,
    },
    /// Decoding: an intact header names a grid other than the receiver's.
    #[error("the map message is on grid {found:?}, not on the receiver's grid {expected:?}")]
    OtherGrid {
        /// The grid the message is on.
        found: GridSpec,
        /// The receiver's grid, as passed to [`decode`](super::decode).
        expected: GridSpec,
    },
}

impl From<GridError> for MessageError {
    fn from(e: GridError) -> Self {
        MessageError::InvalidSpec(e)
    }
}
