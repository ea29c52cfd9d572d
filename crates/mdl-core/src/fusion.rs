//! Fusion Γ (Eq. 15–16): the global map as the known-weighted mean of the agents' local maps.
//!
//! This module owns the fusion operator and its knobs: which agents take part ([`Fusion::exclude`],
//! a robot declared defective drops out at the next fusion, §4.8 / Fig. 24) and how much each one
//! counts ([`Fusion::weight`], the "believability factor" §3.2.4 mentions). Per cell,
//!
//! ```text
//! b1_global = round( Σ w_i · b2_i · b1_i / Σ w_i · b2_i ),   b2_global = 1 if any b2_i = 1
//! ```
//!
//! over the contributing agents (not excluded, weight > 0); a cell no contributing agent knows stays
//! unknown (b1 0, b2 0). Rounding is to nearest, halves up: 0 and 255 fuse to 128.
//!
//! Speed: fusion runs every time a robot receives a map, over grids of a million cells and tens of
//! agents, so it is written as a streaming reduction. The grid is processed in blocks small enough
//! that the per-block accumulators stay in L1; for each block every map's bands are added into
//! those accumulators with branch-free, bounds-check-free loops LLVM vectorises, then the block is
//! finalised with vectorised f32 arithmetic, one division shared by two cells. Because unknown cells
//! always hold 0 in b1,
//! `b2 · b1 = b1` and the numerator is a plain sum of b1 (no mask). When every contributing weight
//! is the same (the paper's "equal vote", the default) the sums are exact integers, so the result
//! does not depend on the order of the maps and fusing n copies of a map returns that map exactly.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::grid::{GlobalMap, GridError, GridSpec, LocalMap};

mod sums;
use crate::robot_id::RobotId;
pub use sums::FusionSums;

/// Why a weight was refused or a fusion could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FusionError {
    /// A weight is NaN, infinite or negative.
    #[error("weight {weight} for {agent} is not a finite number >= 0")]
    BadWeight {
        /// The robot the weight was for.
        agent: RobotId,
        /// The refused weight.
        weight: f32,
    },
    /// A local map is not on the global map's grid.
    #[error("the local map of {agent} is on a different grid than the global map: {detail}")]
    SpecMismatch {
        /// The robot whose map it is.
        agent: RobotId,
        /// The two grids, as text.
        detail: String,
    },
    /// One robot appears more than once among the maps (the robot given here).
    #[error("{0} contributes more than one local map to one fusion")]
    DuplicateAgent(RobotId),
    /// A band of the output map does not have one value per cell of its grid.
    #[error("the global map's band {band} has {len} cells, its grid has {cells}")]
    OutputShape {
        /// Which band: `occupancy` or `known`.
        band: &'static str,
        /// The band's length.
        len: usize,
        /// Cells of the grid.
        cells: usize,
    },
    /// More maps contribute than the sums can hold without overflow (`u32::MAX / 255`).
    #[error("{count} local maps contribute to one fusion; at most {max} are supported")]
    TooManyMaps {
        /// Maps contributing (not excluded, weight > 0).
        count: usize,
        /// The largest number supported.
        max: usize,
    },
    /// The grid given for a new global map is invalid.
    #[error(transparent)]
    Grid(#[from] GridError),
}

/// Cells per block: 4096 cells keep the integer accumulators (u16 + u8 = 12 KiB) and the band
/// slices being read well inside L1, and amortise the per-block slicing over enough cells.
const BLOCK: usize = 4096;
/// Cells per block in the weighted path, whose two f64 accumulators are 16 bytes a cell.
const WEIGHTED_BLOCK: usize = 2048;
/// Up to this many maps the numerator fits in u16 (255 · 255 = 65025) and the known count in u8.
const NARROW_MAX_MAPS: usize = 255;
/// The wide path sums b1 in u32: 255 · n must not overflow.
const MAX_MAPS: usize = (u32::MAX / 255) as usize;

/// The fusion operator Γ with its exclusions and weights. `Fusion::default()` is the paper's Γ: every
/// agent counts, with equal weight.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FusionRepr")]
pub struct Fusion {
    excluded: BTreeSet<RobotId>,
    weights: BTreeMap<RobotId, f32>,
}

/// What a `Fusion` deserialises from before its weights are checked.
#[derive(Deserialize)]
struct FusionRepr {
    #[serde(default)]
    excluded: BTreeSet<RobotId>,
    #[serde(default)]
    weights: BTreeMap<RobotId, f32>,
}

impl TryFrom<FusionRepr> for Fusion {
    type Error = FusionError;
    fn try_from(r: FusionRepr) -> Result<Self, FusionError> {
        let mut f = Fusion {
            excluded: r.excluded,
            weights: BTreeMap::new(),
        };
        for (id, w) in r.weights {
            f = f.weight(id, w)?;
        }
        Ok(f)
    }
}

impl Fusion {
    /// The paper's Γ: nobody excluded, every weight 1 (the same as `Fusion::default()`).
    pub fn new() -> Self {
        Self::default()
    }

    /// Leaves `id`'s map out of every later fusion, as if it had never been received.
    pub fn exclude(mut self, id: RobotId) -> Self {
        self.excluded.insert(id);
        self
    }

    /// Lets `id` take part again.
    pub fn include(mut self, id: RobotId) -> Self {
        self.excluded.remove(&id);
        self
    }

    /// Sets `id`'s weight (default 1). Weight 0 is the same as exclusion. Only relative weights
    /// matter: when all contributing agents share one weight the result is the unweighted Γ.
    pub fn weight(mut self, id: RobotId, w: f32) -> Result<Self, FusionError> {
        if !(w.is_finite() && w >= 0.0) {
            return Err(FusionError::BadWeight {
                agent: id,
                weight: w,
            });
        }
        self.weights.insert(id, w);
        Ok(self)
    }

    /// Whether `id` is excluded from fusion.
    pub fn is_excluded(&self, id: RobotId) -> bool {
        self.excluded.contains(&id)
    }

    /// The weight `id` would contribute with: 0 when excluded, else its weight (default 1).
    pub fn effective_weight(&self, id: RobotId) -> f32 {
        if self.is_excluded(id) {
            0.0
        } else {
            self.weights.get(&id).copied().unwrap_or(1.0)
        }
    }

    /// Fuses `maps` into a new global map on `spec`.
    pub fn fuse(
        &self,
        spec: GridSpec,
        maps: &[(RobotId, &LocalMap)],
    ) -> Result<GlobalMap, FusionError> {
        let mut out = GlobalMap::new(spec)?;
        self.fuse_into(maps, &mut out)?;
        Ok(out)
    }

    /// Overwrites `out` with the fusion of `maps` (Eq. 16). Every map must be on `out`'s grid, and
    /// each agent may appear once (both checked for excluded agents too, so an error does not
    /// depend on who is excluded). The result does not depend on the order of `maps`. No map
    /// contributing leaves `out` all unknown.
    pub fn fuse_into(
        &self,
        maps: &[(RobotId, &LocalMap)],
        out: &mut GlobalMap,
    ) -> Result<(), FusionError> {
        let cells = out.spec.cells();
        for (band, len) in [
            ("occupancy", out.occupancy.len()),
            ("known", out.known.len()),
        ] {
            if len != cells {
                return Err(FusionError::OutputShape { band, len, cells });
            }
        }
        for &(agent, map) in maps {
            if let Err(GridError::Mismatch(detail)) = out.spec.ensure_same(map.spec()) {
                return Err(FusionError::SpecMismatch { agent, detail });
            }
        }

        // The one allocation of a call: the contributors, sorted by agent so duplicates are found
        // and the floating-point weighted sums run in a fixed order.
        let mut contributing: Vec<(RobotId, &LocalMap, f32)> = Vec::with_capacity(maps.len());
        contributing.extend(
            maps.iter()
                .map(|&(id, m)| (id, m, self.effective_weight(id))),
        );
        contributing.sort_unstable_by_key(|&(id, _, _)| id);
        if let Some(pair) = contributing.windows(2).find(|p| p[0].0 == p[1].0) {
            return Err(FusionError::DuplicateAgent(pair[0].0));
        }
        contributing.retain(|&(_, _, w)| w > 0.0);

        let n = contributing.len();
        if n > MAX_MAPS {
            return Err(FusionError::TooManyMaps {
                count: n,
                max: MAX_MAPS,
            });
        }
        let equal_weights = contributing.windows(2).all(|p| p[0].2 == p[1].2);
        if n == 0 {
            out.occupancy.fill(0);
            out.known.fill(0);
        } else if equal_weights {
            if n <= NARROW_MAX_MAPS {
                fuse_equal::<u16>(&contributing, out);
            } else {
                fuse_equal::<u32>(&contributing, out);
            }
        } else {
            fuse_weighted(&contributing, out);
        }
        Ok(())
    }
}

/// A per-cell sum of the equal-weight path: b1 numerators and known counts.
trait Sum: Copy + Default + From<u8> + std::ops::Add<Output = Self> {}
impl Sum for u8 {}
impl Sum for u16 {}
impl Sum for u32 {}

/// A numerator type together with the known-count type it is paired with and the finalisation of
/// one block: `b1 = round(num / den)` (halves up, 0 where `den` is 0), `b2 = (den > 0)`.
trait Numerator: Sum {
    type Count: Sum;
    fn finish_block(num: &[Self], den: &[Self::Count], b1: &mut [u8], b2: &mut [u8]);
}

/// Multiplying a quotient by this before rounding to nearest makes exact halves round up. With at
/// most 255 maps a quotient q = num/den is either exactly k + ½ or at least 1/510 ≈ 0.00196 away
/// from one. The computed q has a relative error of a few f32 ulps (< 10⁻⁶); the nudge, a relative
/// 2^-18 ≈ 3.8·10⁻⁶, is larger than that, so a tie lands above k + ½, yet at most
/// 255 · 3.8·10⁻⁶ ≈ 0.001 in absolute terms, so no other quotient crosses a rounding boundary.
/// Folding it into the reciprocal's numerator costs nothing per cell.
const HALF_UP_ONE: f32 = 1.0 + 1.0 / 262_144.0;
/// 2^23: adding it to a float in [0, 2^22) leaves round-to-nearest of that float in the low
/// mantissa bits, a float → int conversion LLVM vectorises (Rust's saturating `as` casts from float
/// are scalarised on x86, a NaN and range check per lane).
const MAGIC_F32: f32 = 8_388_608.0;

impl Numerator for u16 {
    type Count = u8;

    /// The narrow path, n ≤ 255, the hot one. A division per cell was the bottleneck, so cells are
    /// finalised in pairs sharing one: with x = 1/(b·d), a/b = a·d·x and c/d = c·b·x. Every product
    /// before the division is exact in f32 (a·d ≤ 65025 · 255 < 2^24), so the relative error is
    /// three roundings, well inside what [`HALF_UP_ONE`] tolerates. Cells pair across the two
    /// halves of the block so the loop is plain lane-wise arithmetic.
    #[inline(always)]
    fn finish_block(num: &[u16], den: &[u8], b1: &mut [u8], b2: &mut [u8]) {
        let half = num.len() / 2;
        let (n_lo, n_hi) = num.split_at(half);
        let (d_lo, d_hi) = den.split_at(half);
        let (o_lo, o_hi) = b1.split_at_mut(half);
        // Equal lengths up front, so the indexing below needs no bounds checks.
        let (n_hi, d_hi, o_lo, o_hi) = (
            &n_hi[..half],
            &d_hi[..half],
            &mut o_lo[..half],
            &mut o_hi[..half],
        );
        for i in 0..half {
            // max(1) turns the 0/0 of an unknown cell (whose numerator is 0) into 0/1 = 0.
            let (a, b) = (n_lo[i] as f32, d_lo[i].max(1) as f32);
            let (c, d) = (n_hi[i] as f32, d_hi[i].max(1) as f32);
            let x = HALF_UP_ONE / (b * d);
            o_lo[i] = round_nearest_f32(a * d * x);
            o_hi[i] = round_nearest_f32(c * b * x);
        }
        if num.len() % 2 == 1 {
            let last = num.len() - 1;
            let x = HALF_UP_ONE / den[last].max(1) as f32;
            b1[last] = round_nearest_f32(num[last] as f32 * x);
        }
        for (k, &d) in b2.iter_mut().zip(den) {
            *k = d.min(1);
        }
    }
}

/// Round to nearest of `q` in [0, 256) as a u8 (ties to even; callers nudge ties off the tie).
#[inline(always)]
fn round_nearest_f32(q: f32) -> u8 {
    // The low byte of the bits is the rounded value itself: MAGIC_F32's low mantissa bits are 0.
    (q + MAGIC_F32).to_bits() as u8
}

impl Numerator for u32 {
    type Count = u32;

    /// The wide path, n > 255: rare, so plain f64 division; f64 because with many maps the distance
    /// from a quotient to a tie, 1/(2n), shrinks below what f32 resolves.
    fn finish_block(num: &[u32], den: &[u32], b1: &mut [u8], b2: &mut [u8]) {
        for ((o, &a), &d) in b1.iter_mut().zip(num).zip(den) {
            *o = floor_f64(a as f64 / d.max(1) as f64 + 0.5);
        }
        for (k, &d) in b2.iter_mut().zip(den) {
            *k = d.min(1) as u8;
        }
    }
}

/// `floor(y) as u8` for `0 <= y < 256`, written so it vectorises like [`MAGIC_F32`]: adding 2^52
/// leaves round-to-nearest(y) in the low mantissa bits, and one compare corrects it to the floor.
#[inline(always)]
fn floor_f64(y: f64) -> u8 {
    const MAGIC: f64 = 4_503_599_627_370_496.0;
    let t = y + MAGIC;
    let nearest = t.to_bits().wrapping_sub(MAGIC.to_bits());
    let over = (t - MAGIC > y) as u64;
    nearest.wrapping_sub(over) as u8
}

/// Equal-weight Γ with numerator type `N`; the caller picks one wide enough for the number of maps.
fn fuse_equal<N: Numerator>(maps: &[(RobotId, &LocalMap, f32)], out: &mut GlobalMap) {
    // The first map initialises the sums, which saves clearing them.
    let Some(((_, first, _), rest)) = maps.split_first() else {
        out.occupancy.fill(0);
        out.known.fill(0);
        return;
    };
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
        // Re-slicing to the block once lets the zips below run without bounds checks.
        for (a, &v) in num.iter_mut().zip(&first.occupancy()[start..end]) {
            *a = N::from(v);
        }
        for (a, &v) in den.iter_mut().zip(&first.known()[start..end]) {
            *a = N::Count::from(v);
        }
        for &(_, m, _) in rest {
            for (a, &v) in num.iter_mut().zip(&m.occupancy()[start..end]) {
                *a = *a + N::from(v);
            }
            for (a, &v) in den.iter_mut().zip(&m.known()[start..end]) {
                *a = *a + N::Count::from(v);
            }
        }
        N::finish_block(num, den, out_b1, out_b2);
        start = end;
    }
}

/// Weighted Γ. Weights are divided by the largest one and summed in f64, so no weight ratio a
/// finite f32 can express underflows or overflows, and a cell any contributor knows has a positive
/// denominator. `maps` is sorted by agent, which fixes the order of the floating-point sums.
fn fuse_weighted(maps: &[(RobotId, &LocalMap, f32)], out: &mut GlobalMap) {
    let max_w = maps.iter().map(|&(_, _, w)| w as f64).fold(0.0, f64::max);
    let mut num = [0.0f64; WEIGHTED_BLOCK];
    let mut den = [0.0f64; WEIGHTED_BLOCK];
    let mut start = 0;
    for (out_b1, out_b2) in out
        .occupancy
        .chunks_mut(WEIGHTED_BLOCK)
        .zip(out.known.chunks_mut(WEIGHTED_BLOCK))
    {
        let len = out_b1.len();
        let end = start + len;
        let (num, den) = (&mut num[..len], &mut den[..len]);
        num.fill(0.0);
        den.fill(0.0);
        for &(_, m, w) in maps {
            let w = w as f64 / max_w;
            for (a, &v) in num.iter_mut().zip(&m.occupancy()[start..end]) {
                *a += w * v as f64;
            }
            for (a, &v) in den.iter_mut().zip(&m.known()[start..end]) {
                *a += w * v as f64;
            }
        }
        for ((o, &a), &d) in out_b1.iter_mut().zip(num.iter()).zip(den.iter()) {
            // An unknown cell has a = d = 0: dividing by 1 instead gives 0 without a branch.
            let d = if d > 0.0 { d } else { 1.0 };
            *o = floor_f64(a / d + 0.5);
        }
        for (k, &d) in out_b2.iter_mut().zip(den.iter()) {
            *k = (d > 0.0) as u8;
        }
        start = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn spec(w: u32, h: u32) -> GridSpec {
        GridSpec::new(w, h, 0.5, -1.0, 2.0).unwrap()
    }

    /// A map from per-cell `Option<b1>` (None = unknown).
    fn map_of(spec: GridSpec, cells: &[Option<u8>]) -> LocalMap {
        let occ = cells.iter().map(|c| c.unwrap_or(0)).collect();
        let known = cells.iter().map(|c| c.is_some() as u8).collect();
        LocalMap::from_bands(spec, occ, known, vec![0; cells.len()]).unwrap()
    }

    fn cells_of(g: &GlobalMap) -> Vec<Option<u8>> {
        g.occupancy
            .iter()
            .zip(&g.known)
            .map(|(&o, &k)| (k == 1).then_some(o))
            .collect()
    }

    fn arb_map() -> impl Strategy<Value = LocalMap> {
        (1u32..40, 1u32..40).prop_flat_map(|(w, h)| {
            proptest::collection::vec(proptest::option::of(any::<u8>()), (w * h) as usize)
                .prop_map(move |cells| map_of(spec(w, h), &cells))
        })
    }

    proptest! {
        #[test]
        fn fusing_copies_of_one_map_returns_it(m in arb_map()) {
            for n in [1u32, 2, 3, 7] {
                let maps: Vec<_> = (0..n).map(|i| (RobotId(i), &m)).collect();
                let g = Fusion::new().fuse(*m.spec(), &maps).unwrap();
                prop_assert_eq!(&g.occupancy[..], m.occupancy());
                prop_assert_eq!(&g.known[..], m.known());
            }
        }

        #[test]
        fn order_of_maps_does_not_matter(
            a in arb_map(),
            seeds in proptest::collection::vec(any::<u64>(), 2..6),
            wa in 0.0f32..10.0,
        ) {
            // Derive further maps on a's grid from the seeds, so all share one spec.
            let s = *a.spec();
            let others: Vec<LocalMap> = seeds
                .iter()
                .map(|&seed| {
                    let mut x = seed | 1;
                    let cells: Vec<Option<u8>> = (0..s.cells())
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 7;
                            x ^= x << 17;
                            (x % 3 != 0).then_some((x >> 20) as u8)
                        })
                        .collect();
                    map_of(s, &cells)
                })
                .collect();
            let mut maps: Vec<(RobotId, &LocalMap)> = vec![(RobotId(9), &a)];
            maps.extend(others.iter().enumerate().map(|(i, m)| (RobotId(i as u32), m)));
            for fusion in [Fusion::new(), Fusion::new().weight(RobotId(9), wa).unwrap()] {
                let forward = fusion.fuse(s, &maps).unwrap();
                let mut reversed = maps.clone();
                reversed.reverse();
                prop_assert_eq!(&fusion.fuse(s, &reversed).unwrap(), &forward);
                let mut rotated = maps.clone();
                rotated.rotate_left(1);
                prop_assert_eq!(&fusion.fuse(s, &rotated).unwrap(), &forward);
            }
        }
    }

    /// Round half up of num / den in integers, independent of the float code under test.
    fn round_div(num: u32, den: u32) -> u8 {
        if den == 0 {
            0
        } else {
            ((2 * num + den) / (2 * den)) as u8
        }
    }

    #[test]
    fn narrow_finalisation_is_exact_for_every_quotient() {
        // Every (num, den) the narrow path can meet, paired with partners of small and large
        // known counts (the pairing shares one division between two cells).
        for partner_den in [1u8, 2, 254, 255] {
            for den in 0..=255u8 {
                let nums: Vec<u16> = (0..=255 * den as u16).collect();
                let len = nums.len();
                let partner_max = 255 * partner_den as u32 + 1;
                let partner: Vec<u16> = (0..len as u32)
                    .map(|i| (i.wrapping_mul(7919) % partner_max) as u16)
                    .collect();
                // Odd total length exercises the unpaired last cell too.
                let mut num: Vec<u16> = nums.iter().chain(&partner).copied().collect();
                let mut den_v: Vec<u8> = [vec![den; len], vec![partner_den; len]].concat();
                num.push(255 * 2);
                den_v.push(3); // 170 exactly
                let mut b1 = vec![0; num.len()];
                let mut b2 = vec![9; num.len()];
                <u16 as Numerator>::finish_block(&num, &den_v, &mut b1, &mut b2);
                for i in 0..num.len() {
                    let want = round_div(num[i] as u32, den_v[i] as u32);
                    assert_eq!(b1[i], want, "num {} den {}", num[i], den_v[i]);
                    assert_eq!(b2[i], (den_v[i] > 0) as u8);
                }
            }
        }
    }

    #[test]
    fn wide_finalisation_rounds_half_up() {
        let num = [
            0u32,
            255 * 300,
            127 * 2 + 1,
            255 * 1000 / 2,
            85 * 999 + 500,
            0,
        ];
        let den = [0u32, 300, 2, 1000, 999, 7];
        let mut b1 = [0; 6];
        let mut b2 = [0; 6];
        <u32 as Numerator>::finish_block(&num, &den, &mut b1, &mut b2);
        let want: Vec<u8> = num
            .iter()
            .zip(&den)
            .map(|(&n, &d)| round_div(n, d))
            .collect();
        assert_eq!(b1.to_vec(), want);
        assert_eq!(b2, [0, 1, 1, 1, 1, 1]);
    }

    #[test]
    fn eq16_by_hand_two_agents() {
        // Cells: both free; free vs occupied (disagreement); only A occupied; only B free; nobody.
        let s = spec(5, 1);
        let a = map_of(s, &[Some(0), Some(0), Some(255), None, None]);
        let b = map_of(s, &[Some(0), Some(255), None, Some(0), None]);
        let g = Fusion::new()
            .fuse(s, &[(RobotId(1), &a), (RobotId(2), &b)])
            .unwrap();
        // (0 + 255) / 2 = 127.5, rounded to nearest with halves up: 128.
        assert_eq!(
            cells_of(&g),
            vec![Some(0), Some(128), Some(255), Some(0), None]
        );
        assert_eq!(g.occupancy[4], 0, "unknown cells hold 0 in b1");
    }

    #[test]
    fn three_agents_round_to_nearest() {
        // (255 + 255 + 0) / 3 = 170; (255 + 0 + 0) / 3 = 85; (200 + 0) / 2 = 100; (201 + 0) / 2 =
        // 100.5 -> 101; (1 + 0 + 0) / 3 = 0.33 -> 0; (2 + 0 + 0) / 3 = 0.67 -> 1.
        let s = spec(6, 1);
        let a = map_of(
            s,
            &[Some(255), Some(255), Some(200), Some(201), Some(1), Some(2)],
        );
        let b = map_of(s, &[Some(255), Some(0), Some(0), Some(0), Some(0), Some(0)]);
        let c = map_of(s, &[Some(0), Some(0), None, None, Some(0), Some(0)]);
        let g = Fusion::new()
            .fuse(s, &[(RobotId(0), &a), (RobotId(1), &b), (RobotId(2), &c)])
            .unwrap();
        assert_eq!(g.occupancy, vec![170, 85, 100, 101, 0, 1]);
        assert_eq!(g.known, vec![1; 6]);
    }

    #[test]
    fn cells_nobody_knows_stay_unknown() {
        let s = spec(3, 3);
        let a = map_of(s, &[None; 9]);
        let b = map_of(s, &[None; 9]);
        let g = Fusion::new()
            .fuse(s, &[(RobotId(0), &a), (RobotId(1), &b)])
            .unwrap();
        assert_eq!(g.known, vec![0; 9]);
        assert_eq!(g.occupancy, vec![0; 9]);
        let empty = Fusion::new().fuse(s, &[]).unwrap();
        assert_eq!(empty, GlobalMap::new(s).unwrap());
    }

    #[test]
    fn fuse_into_overwrites_previous_content() {
        let s = spec(2, 1);
        let a = map_of(s, &[Some(255), None]);
        let mut out = GlobalMap::new(s).unwrap();
        out.occupancy = vec![7, 9];
        out.known = vec![1, 1];
        Fusion::new()
            .fuse_into(&[(RobotId(0), &a)], &mut out)
            .unwrap();
        assert_eq!(cells_of(&out), vec![Some(255), None]);
    }

    #[test]
    fn exclusion_removes_an_agent_exactly() {
        let s = spec(4, 1);
        let a = map_of(s, &[Some(0), Some(255), None, None]);
        let b = map_of(s, &[Some(255), Some(255), Some(255), None]);
        let maps = [(RobotId(1), &a), (RobotId(2), &b)];
        let without_b = Fusion::new().exclude(RobotId(2)).fuse(s, &maps).unwrap();
        let a_alone = Fusion::new().fuse(s, &[(RobotId(1), &a)]).unwrap();
        assert_eq!(without_b, a_alone);
        assert_eq!(cells_of(&without_b), vec![Some(0), Some(255), None, None]);
        // Including it again restores the full fusion; weight 0 is the same as exclusion.
        let back = Fusion::new()
            .exclude(RobotId(2))
            .include(RobotId(2))
            .fuse(s, &maps)
            .unwrap();
        assert_eq!(cells_of(&back), vec![Some(128), Some(255), Some(255), None]);
        let zero = Fusion::new().weight(RobotId(2), 0.0).unwrap();
        assert_eq!(zero.fuse(s, &maps).unwrap(), a_alone);
    }

    #[test]
    fn weights_bias_the_mean() {
        let s = spec(3, 1);
        let a = map_of(s, &[Some(0), Some(0), None]);
        let b = map_of(s, &[Some(255), None, Some(255)]);
        let f = Fusion::new().weight(RobotId(0), 3.0).unwrap();
        let g = f.fuse(s, &[(RobotId(0), &a), (RobotId(1), &b)]).unwrap();
        // (3·0 + 1·255) / (3 + 1) = 63.75 -> 64; a cell only one agent knows keeps its value.
        assert_eq!(cells_of(&g), vec![Some(64), Some(0), Some(255)]);
        // Equal non-unit weights are the unweighted Γ.
        let same = Fusion::new()
            .weight(RobotId(0), 0.25)
            .unwrap()
            .weight(RobotId(1), 0.25)
            .unwrap();
        assert_eq!(
            cells_of(&same.fuse(s, &[(RobotId(0), &a), (RobotId(1), &b)]).unwrap()),
            vec![Some(128), Some(0), Some(255)]
        );
        // Extreme ratios neither overflow nor lose the lightly weighted agent's cells.
        let extreme = Fusion::new()
            .weight(RobotId(0), f32::MAX)
            .unwrap()
            .weight(RobotId(1), f32::MIN_POSITIVE)
            .unwrap();
        let g = extreme
            .fuse(s, &[(RobotId(0), &a), (RobotId(1), &b)])
            .unwrap();
        assert_eq!(cells_of(&g), vec![Some(0), Some(0), Some(255)]);
    }

    #[test]
    fn more_than_255_maps_use_the_wide_path() {
        let s = spec(3, 1);
        let occ = map_of(s, &[Some(255), Some(255), None]);
        let free = map_of(s, &[Some(0), None, None]);
        // 200 occupied and 100 free votes: 200·255/300 = 170.
        let mut maps: Vec<(RobotId, &LocalMap)> = (0..200).map(|i| (RobotId(i), &occ)).collect();
        maps.extend((200..300).map(|i| (RobotId(i), &free)));
        let g = Fusion::new().fuse(s, &maps).unwrap();
        assert_eq!(cells_of(&g), vec![Some(170), Some(255), None]);
    }

    #[test]
    fn larger_than_one_block() {
        // Exercises full blocks and a partial last block in both paths.
        let s = spec(101, 97);
        let n = s.cells();
        let a_cells: Vec<Option<u8>> = (0..n)
            .map(|i| (i % 3 != 0).then_some(if i % 2 == 0 { 255 } else { 0 }))
            .collect();
        let b_cells: Vec<Option<u8>> = (0..n).map(|i| (i % 5 != 0).then_some(255)).collect();
        let (a, b) = (map_of(s, &a_cells), map_of(s, &b_cells));
        let maps = [(RobotId(0), &a), (RobotId(1), &b)];
        let expect = |wa: u32, wb: u32| -> Vec<Option<u8>> {
            a_cells
                .iter()
                .zip(&b_cells)
                .map(|(x, y)| {
                    let (mut num, mut den) = (0u32, 0u32);
                    for (c, w) in [(x, wa), (y, wb)] {
                        if let Some(v) = c {
                            num += w * *v as u32;
                            den += w;
                        }
                    }
                    // Integer round-half-up of num / den.
                    (den > 0).then(|| ((2 * num + den) / (2 * den)) as u8)
                })
                .collect()
        };
        let g = Fusion::new().fuse(s, &maps).unwrap();
        assert_eq!(cells_of(&g), expect(1, 1));
        let f = Fusion::new().weight(RobotId(1), 4.0).unwrap();
        // (0 + 4·255) / 5 = 204 exactly, the only mixed case: no ties, so f64 agrees exactly.
        assert_eq!(cells_of(&f.fuse(s, &maps).unwrap()), expect(1, 4));
    }

    #[test]
    fn errors_are_typed() {
        let s = spec(2, 2);
        let other = GridSpec::new(2, 2, 1.0, -1.0, 2.0).unwrap();
        let a = map_of(s, &[None; 4]);
        let b = map_of(other, &[None; 4]);
        let err = Fusion::new()
            .fuse(s, &[(RobotId(0), &a), (RobotId(5), &b)])
            .unwrap_err();
        assert!(
            matches!(
                err,
                FusionError::SpecMismatch {
                    agent: RobotId(5),
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("robot 5"), "{err}");

        for w in [f32::NAN, -1.0, f32::INFINITY, -0.5] {
            let err = Fusion::new().weight(RobotId(3), w).unwrap_err();
            match err {
                FusionError::BadWeight { agent, weight } => {
                    assert_eq!(agent, RobotId(3));
                    assert!(weight.to_bits() == w.to_bits());
                }
                e => panic!("unexpected {e:?}"),
            }
        }

        let dup = Fusion::new()
            .fuse(s, &[(RobotId(1), &a), (RobotId(1), &a)])
            .unwrap_err();
        assert_eq!(dup, FusionError::DuplicateAgent(RobotId(1)));

        let mut out = GlobalMap::new(s).unwrap();
        out.known.pop();
        let err = Fusion::new()
            .fuse_into(&[(RobotId(0), &a)], &mut out)
            .unwrap_err();
        assert_eq!(
            err,
            FusionError::OutputShape {
                band: "known",
                len: 3,
                cells: 4
            }
        );
    }

    #[test]
    fn robot_id_serialises_as_a_number() {
        assert_eq!(serde_json::to_string(&RobotId(7)).unwrap(), "7");
        let f = Fusion::new()
            .exclude(RobotId(2))
            .weight(RobotId(1), 2.0)
            .unwrap();
        let json = serde_json::to_string(&f).unwrap();
        let back: Fusion = serde_json::from_str(&json).unwrap();
        assert_eq!(back, f);
        let bad = serde_json::from_str::<Fusion>(r#"{"weights": {"4": -2.0}}"#).unwrap_err();
        assert!(bad.to_string().contains("robot 4"), "{bad}");
    }
}
