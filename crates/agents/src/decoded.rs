//! Map broadcasts decoded once for all their recipients.
//!
//! A broadcast's bytes are held once however many robots they are queued for
//! ([`Payload`]); every recipient that gets them intact would decode the same bytes into the same
//! map. [`DecodedMaps`] decodes each payload once and hands every recipient the same map by
//! reference, so a team of N keeps a few maps a robot instead of N − 1, and decodes N maps an
//! exchange instead of N × (N − 1). A copy the radio damaged has bytes of its own and
//! is decoded on its own. Decoding is a function of the bytes and the grid alone, so what each
//! agent ends up with is bit for bit what decoding every copy would give.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::sync::Arc;

use mdl_core::fusion::FusionSums;
use mdl_core::message::{decode, MapHeader, MessageError};
use mdl_core::{GridSpec, LocalMap};
use mdl_sim::radio::Payload;

/// A received map message, decoded: what [`mdl_core::message::DecodedMap`] holds, with the map
/// shared.
#[derive(Debug, Clone)]
pub struct SharedDecode {
    /// The header as received.
    pub header: MapHeader,
    /// The map on the receiver's grid.
    pub map: Arc<LocalMap>,
    /// Tiles that could not be used, in increasing order.
    pub dropped_tiles: Vec<u32>,
}

/// The identity of a payload's bytes in memory: the same bytes, not merely equal ones. Valid while
/// the payload is held (each entry holds its payload, so the address cannot be reused meanwhile).
type BytesAt = (usize, usize);

fn bytes_at(payload: &Payload) -> BytesAt {
    (payload.as_slice().as_ptr() as usize, payload.len())
}

struct Entry {
    /// Held so that its address stays its own while the entry lives.
    _payload: Payload,
    grid: GridSpec,
    decoded: Arc<Result<SharedDecode, MessageError>>,
}

/// How many of a sender's broadcasts are kept decoded: the newest, and the ones before it that a
/// recipient may still be about to hear (a robot hears every copy queued for it in the order sent,
/// so at the closing round one can hear a sender's older broadcast after another robot heard a
/// newer one).
pub const KEPT_PER_SENDER: usize = 3;

/// The maps decoded from the newest broadcasts of each sender (at most [`KEPT_PER_SENDER`] a
/// sender, so memory is bounded by the team's size), shared by every agent of a mission.
#[derive(Default)]
pub struct DecodedMaps {
    entries: HashMap<BytesAt, Entry>,
    /// Each sender's entries, oldest first: a new broadcast pushes out the oldest.
    by_sender: BTreeMap<u32, VecDeque<BytesAt>>,
    /// Each sender's newest version decoded whole (no tile dropped), and its map.
    newest: BTreeMap<u32, (u32, Arc<LocalMap>)>,
    /// Σ b1 and Σ b2 over the maps of `newest`, while they are all on one grid (`None` before the
    /// first, and for good once a map on another grid came).
    sums: Option<FusionSums>,
    /// A map on a second grid was decoded: no sums from then on.
    mixed_grids: bool,
}

impl DecodedMaps {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// `payload` decoded on `grid`: from the store when these very bytes were decoded on this
    /// grid before (and are still kept), else decoded now (and kept as their sender's newest, when
    /// they are a map).
    pub fn decode(
        &mut self,
        payload: &Payload,
        grid: &GridSpec,
    ) -> Arc<Result<SharedDecode, MessageError>> {
        let key = bytes_at(payload);
        if let Some(e) = self.entries.get(&key) {
            if e.grid == *grid {
                return Arc::clone(&e.decoded);
            }
        }
        let decoded = Arc::new(decode(payload, grid).map(|d| SharedDecode {
            header: d.header,
            map: Arc::new(d.map),
            dropped_tiles: d.dropped_tiles,
        }));
        if let Ok(d) = decoded.as_ref() {
            if d.dropped_tiles.is_empty() {
                self.note_newest(d);
            }
            let kept = self.by_sender.entry(d.header.robot).or_default();
            // The same bytes decoded on another grid: this decode takes the entry's place.
            kept.retain(|k| *k != key);
            kept.push_back(key);
            while kept.len() > KEPT_PER_SENDER {
                if let Some(old) = kept.pop_front() {
                    self.entries.remove(&old);
                }
            }
            self.entries.insert(
                key,
                Entry {
                    _payload: payload.clone(),
                    grid: *grid,
                    decoded: Arc::clone(&decoded),
                },
            );
        }
        decoded
    }

    /// Makes `d` its sender's newest map if it is a later version than the one held, keeping
    /// the sums in step.
    fn note_newest(&mut self, d: &SharedDecode) {
        let robot = d.header.robot;
        if self
            .newest
            .get(&robot)
            .is_some_and(|(v, _)| *v >= d.header.version)
        {
            return;
        }
        if !self.mixed_grids {
            let sums = self
                .sums
                .get_or_insert_with(|| FusionSums::new(*d.map.spec()));
            let old = self.newest.get(&robot).map(|(_, m)| m);
            let updated = old
                .map_or(Ok(()), |m| sums.remove(m))
                .and_then(|_| sums.add(&d.map));
            if updated.is_err() {
                self.mixed_grids = true;
                self.sums = None;
            }
        }
        self.newest
            .insert(robot, (d.header.version, Arc::clone(&d.map)));
    }

    /// What robot `me` can fuse from instead of summing every map: the sums over every sender's
    /// newest map, and `me`'s own newest broadcast among them (to be taken out), when what `me`
    /// has received is exactly those newest maps, each by reference, of every sender but itself.
    /// `None` when it is not (a map missed, patched or not yet heard by all), so `me` fuses its
    /// maps one by one.
    pub fn sums_for(
        &self,
        me: u32,
        received: &BTreeMap<u32, (u32, Arc<LocalMap>)>,
    ) -> Option<(&FusionSums, Option<&LocalMap>)> {
        let sums = self.sums.as_ref()?;
        let own = self.newest.get(&me).map(|(_, m)| m.as_ref());
        let others = self.newest.len() - usize::from(own.is_some());
        let same = received.len() == others
            && received.iter().all(|(r, (_, m))| {
                *r != me && self.newest.get(r).is_some_and(|(_, n)| Arc::ptr_eq(n, m))
            });
        same.then_some((sums, own))
    }

    /// How many decoded maps the store holds: at most [`KEPT_PER_SENDER`] a sender.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests_support {
    use super::*;
    use mdl_core::message::{encode, DEFAULT_TILE_SIZE};

    pub(super) fn grid() -> GridSpec {
        GridSpec::square(40.0, 40).unwrap()
    }

    /// Robot `robot`'s map message, version `version`: cell `version` known occupied.
    pub(super) fn message(robot: u32, version: u32) -> Payload {
        let spec = grid();
        let n = spec.cells();
        let (mut occupancy, mut known) = (vec![0; n], vec![0; n]);
        occupancy[version as usize] = 255;
        known[version as usize] = 1;
        let map = LocalMap::from_bands(spec, occupancy, known, vec![0; n]).unwrap();
        let header = MapHeader {
            robot,
            version,
            time: 0,
            spec,
            tile_size: DEFAULT_TILE_SIZE,
        };
        Payload::from(encode(&map, &header).unwrap())
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::*;
    use super::*;

    fn map_of(d: &Arc<Result<SharedDecode, MessageError>>) -> Arc<LocalMap> {
        Arc::clone(&d.as_ref().as_ref().unwrap().map)
    }

    #[test]
    fn the_same_bytes_are_decoded_once_and_shared() {
        let mut maps = DecodedMaps::new();
        let p = message(3, 1);
        let a = map_of(&maps.decode(&p, &grid()));
        let b = map_of(&maps.decode(&p.clone(), &grid()));
        assert!(Arc::ptr_eq(&a, &b));
        // Equal bytes held elsewhere (a copy the radio made) are decoded on their own, to the
        // same map.
        let copy = Payload::from(p.to_vec());
        let c = map_of(&maps.decode(&copy, &grid()));
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(*a, *c);
        // And what the store gives is what decoding alone gives.
        assert_eq!(*a, decode(&p, &grid()).unwrap().map);
    }

    #[test]
    fn each_sender_keeps_its_newest_broadcasts_only() {
        let mut maps = DecodedMaps::new();
        let sent: Vec<Payload> = (1..=5).map(|v| message(7, v)).collect();
        let first = map_of(&maps.decode(&sent[0], &grid()));
        for p in &sent[1..] {
            maps.decode(p, &grid());
        }
        maps.decode(&message(8, 1), &grid());
        assert_eq!(maps.len(), KEPT_PER_SENDER + 1);
        // The oldest was let go: asked again, it is decoded again (a new map, equal content).
        let again = map_of(&maps.decode(&sent[0], &grid()));
        assert!(!Arc::ptr_eq(&first, &again));
        assert_eq!(*first, *again);
        // The newest is still shared.
        let newest = map_of(&maps.decode(&sent[4], &grid()));
        assert!(Arc::ptr_eq(
            &newest,
            &map_of(&maps.decode(&sent[4], &grid()))
        ));
    }

    #[test]
    fn what_is_not_a_map_is_not_kept() {
        let mut maps = DecodedMaps::new();
        let junk = Payload::from(vec![1u8, 2, 3]);
        assert!(maps.decode(&junk, &grid()).is_err());
        // On another grid a map is refused, as decoding refuses it.
        let other = GridSpec::square(40.0, 20).unwrap();
        assert!(maps.decode(&message(1, 1), &other).is_err());
        assert!(maps.is_empty());
    }
}

#[cfg(test)]
mod team_tests {
    use super::tests_support::*;
    use super::*;
    use crate::agent::{MappingAgent, Pose};
    use crate::scenario::RobotEntry;
    use mdl_sim::Message;

    fn agent(id: u32) -> MappingAgent {
        let start = Pose {
            x: 20.0,
            y: 20.0,
            heading: 0.0,
        };
        let spec = RobotEntry::paper(20.0, 20.0, 0.0).robot_spec();
        MappingAgent::new(
            id,
            spec,
            start,
            grid(),
            mdl_core::tdt::TdtKind::from_name("linear").unwrap(),
        )
        .unwrap()
    }

    fn from(robot: u32, payload: &Payload) -> Message {
        Message {
            from: robot,
            sent_at: 0.0,
            payload: payload.clone(),
        }
    }

    #[test]
    fn a_team_fusing_from_the_shared_sums_gets_the_maps_it_would_get_alone() {
        // Four robots; robots 1-3 broadcast two versions each, robot 0 a first one. Every agent
        // hears every other's broadcasts through one store and fuses from its sums; the same
        // agents hearing and fusing alone are the reference.
        let rounds: Vec<Vec<(u32, Payload)>> = vec![
            (0..4).map(|r| (r, message(r, 10 * r + 1))).collect(),
            (1..4).map(|r| (r, message(r, 10 * r + 2))).collect(),
        ];
        let mut store = DecodedMaps::new();
        let mut shared: Vec<MappingAgent> = (0..4).map(agent).collect();
        let mut alone: Vec<MappingAgent> = (0..4).map(agent).collect();
        for round in &rounds {
            for (i, (a, b)) in shared.iter_mut().zip(&mut alone).enumerate() {
                let heard: Vec<Message> = round
                    .iter()
                    .filter(|(r, _)| *r != i as u32)
                    .map(|(r, p)| from(*r, p))
                    .collect();
                a.hear_decoding(heard.clone(), &mut store);
                b.hear(heard);
                // What it received is every other's newest, by reference: it fuses from the sums.
                assert!(store.sums_for(i as u32, a.received_maps()).is_some());
                a.fuse_decoded(&store);
                b.fuse();
                assert_eq!(a.global_map(), b.global_map(), "robot {i}");
                assert!(a.global_map().known_cells() > 0);
            }
        }
        // A robot that missed a broadcast does not fuse from them (and still agrees).
        let mut late = agent(3);
        late.hear_decoding(vec![from(1, &rounds[0][1].1)], &mut store);
        assert!(store.sums_for(3, late.received_maps()).is_none());
        late.fuse_decoded(&store);
        let mut reference = agent(3);
        reference.hear(vec![from(1, &rounds[0][1].1)]);
        reference.fuse();
        assert_eq!(late.global_map(), reference.global_map());
    }
}
