//! The label table's wire form: the tag kind codes and one tag written or read. Encoder and
//! decoder must agree on the codes, so both directions live here, apart from the rest of each.

use super::error::MessageError;
use super::reader::Reader;
use crate::grid::Tag;

const TAG_HAZARD: u8 = 0;
const TAG_TERRAIN: u8 = 1;
const TAG_DYNAMIC_OBJECT: u8 = 2;
const TAG_WAYPOINT: u8 = 3;
const TAG_NOTE: u8 = 4;

pub(super) fn put_tag(out: &mut Vec<u8>, label: u8, tag: &Tag) -> Result<(), MessageError> {
    match tag {
        Tag::Hazard => out.push(TAG_HAZARD),
        Tag::Terrain { traction } => {
            out.push(TAG_TERRAIN);
            out.extend_from_slice(&traction.to_bits().to_le_bytes());
        }
        Tag::DynamicObject => out.push(TAG_DYNAMIC_OBJECT),
        Tag::Waypoint { id } => {
            out.push(TAG_WAYPOINT);
            out.extend_from_slice(&id.to_le_bytes());
        }
        Tag::Note { text } => {
            let len = u16::try_from(text.len()).map_err(|_| MessageError::NoteTooLong {
                label,
                len: text.len(),
            })?;
            out.push(TAG_NOTE);
            out.extend_from_slice(&len.to_le_bytes());
            out.extend_from_slice(text.as_bytes());
        }
    }
    Ok(())
}

pub(super) fn read_tag(r: &mut Reader<'_>, label: u8) -> Result<Tag, MessageError> {
    Ok(match r.u8()? {
        TAG_HAZARD => Tag::Hazard,
        TAG_TERRAIN => Tag::Terrain { traction: r.f64()? },
        TAG_DYNAMIC_OBJECT => Tag::DynamicObject,
        TAG_WAYPOINT => Tag::Waypoint { id: r.u32()? },
        TAG_NOTE => {
            // The text is borrowed from the input before anything is allocated, so a corrupted
            // length can ask for at most the bytes that are really there.
            let len = r.u16()?;
            let text = r.take(usize::from(len))?;
            let text =
                std::str::from_utf8(text).map_err(|_| MessageError::BadNoteText { label })?;
            Tag::Note {
                text: text.to_owned(),
            }
        }
        kind => return Err(MessageError::BadTagKind { label, kind }),
    })
}
