//! A small deterministic mutator for the seeded runs of `cargo test` (no coverage feedback, no
//! libFuzzer): from the seed corpus of a target and a fixed seed it makes the same inputs on every
//! machine, so a failure there is reproducible by its index alone.

/// xorshift64*: tiny, and the same everywhere.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Bytes that tend to matter to parsers: boundaries of integers, digits and TOML/JSON punctuation.
const INTERESTING: [u8; 20] = [
    0, 1, 0x7f, 0x80, 0xff, b'0', b'9', b'-', b'.', b'e', b'=', b'"', b'[', b']', b'{', b'}', b',',
    b'\n', b' ', b'#',
];

/// Numbers spliced into text inputs.
const NUMBERS: [&str; 12] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "1e9",
    "18446744073709551615",
    "9223372036854775808",
    "4294967296",
    "0.000001",
    "65536",
];

/// `seed` with 1 to 8 random edits, some taking bytes from `other` (another seed).
pub fn mutate(rng: &mut Rng, seed: &[u8], other: &[u8], max_len: usize) -> Vec<u8> {
    let mut out = seed.to_vec();
    let edits = 1 + rng.below(8);
    for _ in 0..edits {
        let n = out.len();
        match rng.below(8) {
            0 if n > 0 => {
                let i = rng.below(n);
                out[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                out[i] = INTERESTING[rng.below(INTERESTING.len())];
            }
            2 => {
                let i = rng.below(n + 1);
                out.insert(i, INTERESTING[rng.below(INTERESTING.len())]);
            }
            3 if n > 0 => {
                let i = rng.below(n);
                let len = 1 + rng.below(16.min(n - i));
                out.drain(i..i + len);
            }
            4 if n > 0 => {
                // Replace a run of digits (or any byte) with a number that stresses a range check.
                let i = rng.below(n);
                let end = (i..n)
                    .find(|&k| !out[k].is_ascii_digit() && out[k] != b'.')
                    .unwrap_or(n)
                    .max(i + 1);
                let num = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
                out.splice(i..end, num.iter().copied());
            }
            5 if !other.is_empty() => {
                // Splice a stretch of another seed in.
                let a = rng.below(other.len());
                let len = 1 + rng.below(64.min(other.len() - a));
                let i = rng.below(n + 1);
                out.splice(i..i, other[a..a + len].iter().copied());
            }
            6 if n > 1 => {
                // Duplicate a stretch (a repeated table, a longer list).
                let a = rng.below(n);
                let len = 1 + rng.below(64.min(n - a));
                let chunk = out[a..a + len].to_vec();
                let i = rng.below(n + 1);
                out.splice(i..i, chunk);
            }
            _ if n > 0 => {
                let i = rng.below(n);
                out[i] = rng.next_u64() as u8;
            }
            _ => out.push(rng.next_u64() as u8),
        }
    }
    out.truncate(max_len);
    out
}
