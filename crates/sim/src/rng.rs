//! Named, version-stable random streams.
//!
//! Every source of randomness in the simulator (a robot's wheel slip, its sonar noise, the radio's
//! loss decisions for its messages, a beacon's ranging noise, …) draws from its own [`StreamRng`],
//! derived from the mission seed and the stream's *name* — never from OS entropy and never from a
//! shared generator. That is what makes two promises of the design hold:
//!
//! * same scenario + seed ⇒ bit-identical numbers, whatever the thread count or the order in which
//!   robots are stepped, because no two consumers share a generator;
//! * adding a robot, a sensor or a beacon never changes anybody else's numbers, because a stream's
//!   seed depends only on `(mission_seed, owner, stream tag)`.
//!
//! This module owns the generator (ChaCha8, a published algorithm whose output `rand_chacha`
//! keeps stable), the seed derivation, and the conversions to `f64` and to gaussian values. The
//! conversions are written here rather than taken from `rand`/`rand_distr` so that their value
//! stability is ours to guard: `golden_values_are_stable` fails if any of them changes.
//!
//! One caveat, stated so nobody over-promises: [`StreamRng::gaussian`] uses `ln`, `sqrt` and `cos`.
//! `sqrt` is exactly rounded everywhere; `ln` and `cos` come from the platform's math library, so
//! gaussian values are bit-identical on one platform and toolchain, and agree to the last bit or so
//! across platforms. The integer and uniform outputs are bit-identical everywhere.

use mdl_core::math;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// The named streams a robot owns. The discriminant is the stream's tag, mixed into its seed.
///
/// **Never renumber or reuse a tag**: doing so changes every number that stream produces and so
/// every recorded mission. A new stream gets a new, previously unused tag appended at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u64)]
pub enum Stream {
    /// Traction loss of moves (Eq. 41).
    Move = 1,
    /// Rotation error (Eq. 40).
    Rotate = 2,
    /// Sonar range error (Eq. 39).
    Sonar = 3,
    /// Laser range error (Eq. 39, half magnitude).
    Laser = 4,
    /// Contact-sensor noise.
    Contact = 5,
    /// Waypoint ranging: a robot's queries, or (through [`StreamRng::for_entity`]) a beacon's own.
    Waypoint = 6,
    /// Radio loss and corruption decisions for messages this robot sends.
    Radio = 7,
    /// Randomness an agent program asks for (random back-off, wander turns, …).
    Program = 8,
    /// Traction-sensor noise.
    Traction = 9,
}

impl Stream {
    /// Every stream, in tag order.
    pub const ALL: [Stream; 9] = [
        Stream::Move,
        Stream::Rotate,
        Stream::Sonar,
        Stream::Laser,
        Stream::Contact,
        Stream::Waypoint,
        Stream::Radio,
        Stream::Program,
        Stream::Traction,
    ];

    /// The fixed tag mixed into the stream's seed.
    pub const fn tag(self) -> u64 {
        self as u64
    }
}

/// Domain separators, so that robot 3's `Waypoint` stream and beacon 3's `Waypoint` stream differ.
/// Like the tags, these are part of the value-stability contract and must never change.
const ROBOT_DOMAIN: u64 = 0x6d64_6c2d_726f_626f; // "mdl-robo"
const ENTITY_DOMAIN: u64 = 0x6d64_6c2d_656e_7479; // "mdl-enty"

/// The splitmix64 output function (Steele, Lea & Flood 2014): a bijection on `u64` that spreads
/// every input bit over every output bit.
pub(crate) const fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A splitmix64 generator step: advances `state` and returns the next output. Used for small local
/// sequences seeded from one draw of a [`StreamRng`] (e.g. which bytes a corrupted message loses).
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    let out = mix64(*state);
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    out
}

/// Derives the 32-byte ChaCha key of a stream.
///
/// The four key words are chained through the bijection [`mix64`]:
///
/// ```text
/// w0 = mix64(mission_seed)
/// w1 = mix64(w0 ^ domain)
/// w2 = mix64(w1 ^ owner)
/// w3 = mix64(w2 ^ tag)
/// key = w0 ‖ w1 ‖ w2 ‖ w3   (each little-endian)
/// ```
///
/// Each word depends on every earlier input, and because `mix64` is invertible the inputs can be
/// recovered word by word from the key: the map is injective, so two distinct
/// `(mission_seed, domain, owner, tag)` never share a key. ChaCha is a pseudo-random function of its
/// key, so distinct keys give statistically independent streams.
fn derive_key(mission_seed: u64, domain: u64, owner: u32, tag: u64) -> [u8; 32] {
    let w0 = mix64(mission_seed);
    let w1 = mix64(w0 ^ domain);
    let w2 = mix64(w1 ^ u64::from(owner));
    let w3 = mix64(w2 ^ tag);
    let mut key = [0u8; 32];
    for (chunk, w) in key.chunks_exact_mut(8).zip([w0, w1, w2, w3]) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    key
}

/// One named random stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StreamRng {
    inner: ChaCha8Rng,
}

impl StreamRng {
    /// The stream `stream` of robot `robot` in the mission seeded with `mission_seed`.
    pub fn new(mission_seed: u64, robot: u32, stream: Stream) -> Self {
        Self::from_key(derive_key(mission_seed, ROBOT_DOMAIN, robot, stream.tag()))
    }

    /// A stream owned by something that is not a robot: beacon `index`'s ranging noise is
    /// `for_entity(seed, Stream::Waypoint, index)`, and so on. The stream tags are shared with the
    /// robot streams but a separate domain separator keeps the two families apart, so beacon 3 never
    /// shares numbers with robot 3.
    pub fn for_entity(mission_seed: u64, kind: Stream, index: u32) -> Self {
        Self::from_key(derive_key(mission_seed, ENTITY_DOMAIN, index, kind.tag()))
    }

    fn from_key(key: [u8; 32]) -> Self {
        Self {
            inner: ChaCha8Rng::from_seed(key),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform in `[0, 1)`: the top 53 bits of one `next_u64`, scaled by 2⁻⁵³, so every value is a
    /// multiple of 2⁻⁵³ and exactly representable.
    pub fn next_f64(&mut self) -> f64 {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        (self.next_u64() >> 11) as f64 * SCALE
    }

    /// A normal deviate with the given mean and standard deviation, by the Box–Muller transform.
    ///
    /// Each call consumes exactly two `next_u64` draws; the transform's second (sine) deviate is
    /// discarded so that no hidden cache makes a value depend on how many calls came before.
    pub fn gaussian(&mut self, mean: f64, sd: f64) -> f64 {
        // 1 − U lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        let r = (-2.0 * math::ln(u1)).sqrt();
        mean + sd * r * math::cos(std::f64::consts::TAU * u2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn take(rng: &mut StreamRng, n: usize) -> Vec<u64> {
        (0..n).map(|_| rng.next_u64()).collect()
    }

    #[test]
    fn same_inputs_same_sequence() {
        let mut a = StreamRng::new(42, 3, Stream::Sonar);
        let mut b = StreamRng::new(42, 3, Stream::Sonar);
        assert_eq!(take(&mut a, 100), take(&mut b, 100));
        let mut a = StreamRng::for_entity(42, Stream::Waypoint, 3);
        let mut b = StreamRng::for_entity(42, Stream::Waypoint, 3);
        assert_eq!(take(&mut a, 100), take(&mut b, 100));
    }

    #[test]
    fn different_seed_robot_stream_or_domain_differ() {
        let base = take(&mut StreamRng::new(42, 3, Stream::Sonar), 8);
        let others = [
            StreamRng::new(43, 3, Stream::Sonar),
            StreamRng::new(42, 4, Stream::Sonar),
            StreamRng::new(42, 3, Stream::Laser),
            StreamRng::for_entity(42, Stream::Sonar, 3),
        ];
        for mut other in others {
            assert_ne!(take(&mut other, 8), base);
        }
        // Every (robot, stream) pair of a small team is distinct from every other.
        let mut firsts = std::collections::BTreeSet::new();
        for robot in 0..16 {
            for stream in Stream::ALL {
                assert!(firsts.insert(StreamRng::new(7, robot, stream).next_u64()));
            }
        }
    }

    #[test]
    fn stream_tags_are_distinct() {
        let tags: std::collections::BTreeSet<u64> = Stream::ALL.iter().map(|s| s.tag()).collect();
        assert_eq!(tags.len(), Stream::ALL.len());
    }

    #[test]
    fn next_f64_is_in_unit_interval_and_uniform() {
        let mut rng = StreamRng::new(1, 0, Stream::Program);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let x = rng.next_f64();
            assert!((0.0..1.0).contains(&x));
            sum += x;
        }
        // Standard error of the mean is 1/sqrt(12 n) ≈ 0.0009.
        assert!((sum / n as f64 - 0.5).abs() < 0.005);
    }

    #[test]
    fn gaussian_has_requested_moments() {
        let mut rng = StreamRng::new(1, 0, Stream::Program);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| rng.gaussian(3.0, 2.0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: mean 2/sqrt(n) ≈ 0.0063, sd ≈ 2/sqrt(2n) ≈ 0.0045.
        assert!((mean - 3.0).abs() < 0.03, "mean {mean}");
        assert!((var.sqrt() - 2.0).abs() < 0.03, "sd {}", var.sqrt());
    }

    /// Value stability. The constants below were recorded once, from this implementation, and are
    /// the one place in the project where a recorded output is the expected value: the test does
    /// not check that the numbers are *right*, it checks that they have not *changed*. If this test
    /// fails, the stream (seed derivation, generator, or conversion) changed, and every recorded
    /// mission, golden map and published figure changes with it. Do not update the constants unless
    /// that is the intent, and say so in the commit.
    #[test]
    fn golden_values_are_stable() {
        let mut rng = StreamRng::new(0x5eed, 1, Stream::Move);
        assert_eq!(take(&mut rng, 3), GOLDEN_U64);
        assert_eq!(rng.next_f64().to_bits(), GOLDEN_F64_BITS);
        // The gaussian goes through the platform's `ln` and `cos`; allow the last few ulps.
        let g = rng.gaussian(0.0, 1.0);
        assert!((g - GOLDEN_GAUSSIAN).abs() < 1e-12, "gaussian {g:e}");

        let mut beacon = StreamRng::for_entity(0x5eed, Stream::Waypoint, 1);
        assert_eq!(beacon.next_u64(), GOLDEN_ENTITY_U64);
    }

    // Recorded once from this implementation (rand_chacha 0.9); see the test's doc.
    const GOLDEN_U64: [u64; 3] = [
        12_870_178_650_516_444_436,
        1_053_892_799_900_457_225,
        1_092_262_086_411_504_565,
    ];
    const GOLDEN_F64_BITS: u64 = 0x3fc6_0c27_7f87_ff14;
    const GOLDEN_GAUSSIAN: f64 = 1.225_426_210_337_071_2;
    const GOLDEN_ENTITY_U64: u64 = 8_850_246_153_387_910_931;
}
