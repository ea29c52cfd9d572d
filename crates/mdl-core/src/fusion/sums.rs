//! Γ from running sums: the equal-vote fusion of a set of maps that changes one map at a time.
//!
//! A team's robots fuse nearly the same maps: every teammate's newest broadcast, plus each its
//! own current map. Summing every map again for every robot costs robots² × cells an exchange.
//! [`FusionSums`] keeps Σ b1 and Σ b2 per cell over a set of maps, updated as a map joins or
//! leaves it; [`Fusion::fuse_sums_into`] finishes the fusion of that set with one map taken out
//! and one put in, at the cost of one pass over the cells. The sums are exact integers and the
//! finishing is the one [`Fusion::fuse_into`] uses, so the result is the same bytes as fusing the
//! maps one by one.

use super::{Fusion, FusionError, Numerator, BLOCK, NARROW_MAX_MAPS};
use crate::grid::{GlobalMap, GridSpec, LocalMap};
use crate::robot_id::RobotId;

/// Σ b1 and Σ b2 per cell over a set of local maps on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FusionSums {
    spec: GridSpec,
    b1: Vec<u32>,
    b2: Vec<u32>,
    maps: usize,
}

impl FusionSums {
    /// The sums of no map on `spec`.
    pub fn new(spec: GridSpec) -> Self {
        FusionSums {
            spec,
            b1: vec![0; spec.cells()],
            b2: vec![0; spec.cells()],
            maps: 0,
        }
    }

    /// The grid the sums are on.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// How many maps are summed.
    pub fn maps(&self) -> usize {
        self.maps
    }

    fn check(&self, map: &LocalMap) -> Result<(), FusionError> {
        match self.spec.ensure_same(map.spec()) {
            Err(crate::grid::GridError::Mismatch(detail)) => Err(FusionError::SpecMismatch {
                agent: RobotId(u32::MAX),
                detail,
            }),
            _ => Ok(()),
        }
    }

    /// Adds `map` to the set.
    pub fn add(&mut self, map: &LocalMap) -> Result<(), FusionError> {
        self.check(map)?;
        if self.maps >= super::MAX_MAPS {
            return Err(FusionError::TooManyMaps {
                count: self.maps + 1,
                max: super::MAX_MAPS,
            });
        }
        for (s, &v) in self.b1.iter_mut().zip(map.occupancy()) {
            *s += u32::from(v);
        }
        for (s, &v) in self.b2.iter_mut().zip(map.known()) {
            *s += u32::from(v);
        }
        self.maps += 1;
        Ok(())
    }

    /// Takes `map` out of the set; it must be a map added before (the same bands), or the sums
    /// stop meaning anything.
    pub fn remove(&mut self, map: &LocalMap) -> Result<(), FusionError> {
        self.check(map)?;
        for (s, &v) in self.b1.iter_mut().zip(map.occupancy()) {
            *s = s.wrapping_sub(u32::from(v));
        }
        for (s, &v) in self.b2.iter_mut().zip(map.known()) {
            *s = s.wrapping_sub(u32::from(v));
        }
        self.maps = self.maps.saturating_sub(1);
        Ok(())
    }
}

impl Fusion {
    /// Whether this is the paper's equal vote: nobody excluded, no weight set. Only then does
    /// [`Fusion::fuse_sums_into`] give what [`Fusion::fuse_into`] gives.
    pub fn is_equal_vote(&self) -> bool {
        self.excluded.is_empty() && self.weights.is_empty()
    }

    /// The equal-vote Γ of the maps summed in `sums`, with `minus` (a map among them) taken out
    /// and `plus` put in, into `out`: the same bytes as [`Fusion::fuse_into`] of that set under
    /// [`Fusion::new`].
    pub fn fuse_sums_into(
        sums: &FusionSums,
        minus: Option<&LocalMap>,
        plus: &LocalMap,
        out: &mut GlobalMap,
    ) -> Result<(), FusionError> {
        sums.check(plus)?;
        if let Some(m) = minus {
            sums.check(m)?;
        }
        if out.spec != sums.spec
            || out.occupancy.len() != sums.b1.len()
            || out.known.len() != sums.b1.len()
        {
            return Err(FusionError::OutputShape {
                band: "occupancy",
                len: out.occupancy.len(),
                cells: sums.b1.len(),
            });
        }
        let n = sums.maps.saturating_sub(usize::from(minus.is_some())) + 1;
        if n <= NARROW_MAX_MAPS {
            finish::<u16>(sums, minus, plus, out, |v| v as u16, |v| v as u8);
        } else {
            finish::<u32>(sums, minus, plus, out, |v| v, |v| v);
        }
        Ok(())
    }
}

/// Block by block as `fuse_equal` runs: the sums with `minus` out and `plus` in, narrowed to the
/// path's types (they fit: at most `n` maps of 255), then the same finishing.
fn finish<N: Numerator>(
    sums: &FusionSums,
    minus: Option<&LocalMap>,
    plus: &LocalMap,
    out: &mut GlobalMap,
    num_of: impl Fn(u32) -> N,
    den_of: impl Fn(u32) -> N::Count,
) {
    let mut num = [N::default(); BLOCK];
    let mut den = [N::Count::default(); BLOCK];
    let mut start = 0;
    for (out_b1, out_b2) in out
        .occupancy
        .chunks_mut(BLOCK)
        .zip(out.known.chunks_mut(BLOCK))
    {
        let len = out_b1.len();
        let end = start + len;
        let (num, den) = (&mut num[..len], &mut den[..len]);
        let (p1, p2) = (&plus.occupancy()[start..end], &plus.known()[start..end]);
        let (s1, s2) = (&sums.b1[start..end], &sums.b2[start..end]);
        match minus {
            Some(m) => {
                let (m1, m2) = (&m.occupancy()[start..end], &m.known()[start..end]);
                for i in 0..len {
                    num[i] = num_of(
                        s1[i]
                            .wrapping_sub(u32::from(m1[i]))
                            .wrapping_add(u32::from(p1[i])),
                    );
                    den[i] = den_of(
                        s2[i]
                            .wrapping_sub(u32::from(m2[i]))
                            .wrapping_add(u32::from(p2[i])),
                    );
                }
            }
            None => {
                for i in 0..len {
                    num[i] = num_of(s1[i].wrapping_add(u32::from(p1[i])));
                    den[i] = den_of(s2[i].wrapping_add(u32::from(p2[i])));
                }
            }
        }
        N::finish_block(num, den, out_b1, out_b2);
        start = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::splitmix::SplitMix64;

    /// A map on `spec` knowing about `known` of its cells, each at a random occupancy (0 and 255
    /// often, so exact halves occur).
    fn random_map(spec: GridSpec, rng: &mut SplitMix64, known: f64) -> LocalMap {
        let n = spec.cells();
        let (mut b1, mut b2) = (vec![0u8; n], vec![0u8; n]);
        for i in 0..n {
            if rng.unit() < known {
                b2[i] = 1;
                b1[i] = match rng.below(3) {
                    0 => 0,
                    1 => 255,
                    _ => rng.below(256) as u8,
                };
            }
        }
        LocalMap::from_bands(spec, b1, b2, vec![0; n]).unwrap()
    }

    /// `fuse_sums_into` against `fuse_into` for `count` summed maps, one out and one in.
    fn agrees(spec: GridSpec, count: usize, seed: u64) {
        let mut rng = SplitMix64(seed);
        let maps: Vec<LocalMap> = (0..count)
            .map(|k| random_map(spec, &mut rng, 0.2 + 0.6 * (k % 3) as f64 / 2.0))
            .collect();
        let own = random_map(spec, &mut rng, 0.5);
        let mut sums = FusionSums::new(spec);
        for m in &maps {
            sums.add(m).unwrap();
        }
        let ids = |ms: &[&LocalMap]| -> Vec<(RobotId, LocalMap)> {
            ms.iter()
                .enumerate()
                .map(|(i, m)| (RobotId(i as u32), (*m).clone()))
                .collect()
        };
        // Taking out map 0 and putting in `own`: the set is own + maps[1..].
        let mut set: Vec<&LocalMap> = vec![&own];
        set.extend(maps.iter().skip(1));
        let owned = ids(&set);
        let refs: Vec<(RobotId, &LocalMap)> = owned.iter().map(|(i, m)| (*i, m)).collect();
        let expected = Fusion::new().fuse(spec, &refs).unwrap();
        let mut got = GlobalMap::new(spec).unwrap();
        Fusion::fuse_sums_into(&sums, Some(&maps[0]), &own, &mut got).unwrap();
        assert_eq!(got, expected, "{count} maps, seed {seed}, one out");
        // Nothing taken out: own + every map.
        let mut set: Vec<&LocalMap> = vec![&own];
        set.extend(maps.iter());
        let owned = ids(&set);
        let refs: Vec<(RobotId, &LocalMap)> = owned.iter().map(|(i, m)| (*i, m)).collect();
        let expected = Fusion::new().fuse(spec, &refs).unwrap();
        Fusion::fuse_sums_into(&sums, None, &own, &mut got).unwrap();
        assert_eq!(got, expected, "{count} maps, seed {seed}, none out");
    }

    #[test]
    fn running_sums_fuse_to_the_same_bytes_as_fusing_every_map() {
        // A grid not a multiple of the block, so the last block is short.
        let spec = GridSpec::new(97, 61, 1.0, 0.0, 0.0).unwrap();
        for (count, seed) in [(1, 1), (2, 2), (3, 3), (8, 4), (40, 5), (254, 6), (255, 7)] {
            agrees(spec, count, seed);
        }
        // Past 255 maps fusion takes its wide path; so do the sums.
        let small = GridSpec::new(23, 11, 1.0, 0.0, 0.0).unwrap();
        agrees(small, 300, 8);
    }

    #[test]
    fn a_map_removed_leaves_the_sums_as_before_it_was_added() {
        let spec = GridSpec::new(30, 20, 1.0, 0.0, 0.0).unwrap();
        let mut rng = SplitMix64(9);
        let (a, b) = (
            random_map(spec, &mut rng, 0.5),
            random_map(spec, &mut rng, 0.7),
        );
        let mut sums = FusionSums::new(spec);
        sums.add(&a).unwrap();
        let before = sums.clone();
        sums.add(&b).unwrap();
        assert_eq!(sums.maps(), 2);
        sums.remove(&b).unwrap();
        assert_eq!(sums, before);
        // A map on another grid is refused, and changes nothing.
        let other = random_map(GridSpec::new(30, 21, 1.0, 0.0, 0.0).unwrap(), &mut rng, 0.5);
        assert!(matches!(
            sums.add(&other),
            Err(FusionError::SpecMismatch { .. })
        ));
        assert_eq!(sums, before);
    }

    #[test]
    fn only_the_equal_vote_may_fuse_from_sums() {
        assert!(Fusion::new().is_equal_vote());
        assert!(!Fusion::new().exclude(RobotId(2)).is_equal_vote());
        assert!(!Fusion::new()
            .weight(RobotId(1), 0.5)
            .unwrap()
            .is_equal_vote());
    }
}
