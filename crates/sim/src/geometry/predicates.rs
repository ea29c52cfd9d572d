//! Points and the orientation predicates everything else stands on: the rounded [`cross`], its
//! exact sign [`orient`] (with the big-integer fallback behind it) and the closed-segment test
//! [`segments_intersect`]. Kept apart because it is the one place where floating-point exactness
//! is argued; the polygon operations and the simplicity sweep only call it.

use std::cmp::Ordering;

/// A point or vector in world (or shape-local) coordinates.
pub type Point = [f64; 2];

/// Twice the signed area of triangle (a, b, c): positive when a → b → c turns counter-clockwise.
#[inline]
pub fn cross(a: Point, b: Point, c: Point) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The exact sign of [`cross`]`(a, b, c)`: `Greater` when a → b → c turns counter-clockwise, `Less`
/// when it turns clockwise, `Equal` when the three points are collinear — for every finite input,
/// however large, small or nearly collinear (the rounded `cross` can overflow to NaN above ~1e154,
/// underflow to 0 below ~1e-154, and get the sign of a nearly collinear triple wrong). Most calls
/// are settled by the rounded value and an error bound; the rest are evaluated exactly.
pub fn orient(a: Point, b: Point, c: Point) -> Ordering {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let (vx, vy) = (c[0] - a[0], c[1] - a[1]);
    let (left, right) = (ux * vy, uy * vx);
    let det = left - right;
    // Shewchuk's bound for this evaluation ("orient2d", stage A) is (3ε + 16ε²)(|left| + |right|)
    // with ε = 2⁻⁵³; 4 · EPSILON = 8ε is more than that. It assumes no underflow: each product that
    // underflows errs by at most 2⁻¹⁰⁷⁵ more (a subtraction that lands in the subnormal range is
    // exact), which the added MIN_POSITIVE (2⁻¹⁰²²) covers. An overflow makes the bound infinite
    // or NaN, and then neither comparison holds.
    let bound = 4.0 * f64::EPSILON * (left.abs() + right.abs()) + f64::MIN_POSITIVE;
    if det > bound {
        Ordering::Greater
    } else if -det > bound {
        Ordering::Less
    } else {
        exact_orient(a, b, c)
    }
}

/// Limbs of the fixed-point accumulator of [`exact_orient`]: the six products span at most
/// 2 · 971 + 2 · 1074 + 106 bits (4,196) and [`exact_orient`] uses span / 64 + 4 limbs, at most 67.
const ORIENT_LIMBS: usize = 68;

/// The sign of (b − a) × (c − a) computed without rounding: expanded into its six products of two
/// coordinates, each coordinate is an integer (< 2⁵³) times a power of two, so each product is a
/// u128 times a power of two, and their signed sum is accumulated exactly in a fixed-point big
/// integer whose lowest bit is the smallest of those powers.
pub(super) fn exact_orient(a: Point, b: Point, c: Point) -> Ordering {
    // bx·cy − bx·ay − ax·cy − by·cx + by·ax + ay·cx (the ax·ay terms cancel).
    let products = [
        (false, b[0], c[1]),
        (true, b[0], a[1]),
        (true, a[0], c[1]),
        (true, b[1], c[0]),
        (false, b[1], a[0]),
        (false, a[1], c[0]),
    ];
    let mut terms = [(false, 0u128, 0i32); 6];
    let mut count = 0;
    for (negated, x, y) in products {
        let (x_neg, x_man, x_exp) = decompose(x);
        let (y_neg, y_man, y_exp) = decompose(y);
        if x_man != 0 && y_man != 0 {
            terms[count] = (
                negated ^ x_neg ^ y_neg,
                u128::from(x_man) * u128::from(y_man),
                x_exp + y_exp,
            );
            count += 1;
        }
    }
    let terms = &terms[..count];
    let (Some(low), Some(high)) = (
        terms.iter().map(|t| t.2).min(),
        terms.iter().map(|t| t.2).max(),
    ) else {
        return Ordering::Equal; // every product is zero
    };
    // Each term is below 2^(high − low + 106), their sum below 2^(high − low + 109), so this many
    // limbs hold it with its sign and leave the three limbs a shifted term touches in range.
    let len = (((high - low) as usize) / 64 + 4).min(ORIENT_LIMBS);
    let mut acc = [0u64; ORIENT_LIMBS];
    let acc = &mut acc[..len];
    for &(negative, value, exp) in terms {
        add_shifted(acc, value, (exp - low) as usize, negative);
    }
    if acc[len - 1] >> 63 == 1 {
        Ordering::Less
    } else if acc.iter().any(|&limb| limb != 0) {
        Ordering::Greater
    } else {
        Ordering::Equal
    }
}

/// `x` as (negative, mantissa, exponent) with |x| = mantissa · 2^exponent exactly (±0 has
/// mantissa 0).
fn decompose(x: f64) -> (bool, u64, i32) {
    let bits = x.to_bits();
    let negative = bits >> 63 == 1;
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    if biased == 0 {
        (negative, fraction, -1074) // zero or subnormal
    } else {
        (negative, fraction | (1u64 << 52), biased - 1075)
    }
}

/// Adds (or subtracts, if `negative`) `value · 2^shift` to the two's-complement integer `acc`
/// (little-endian limbs), modulo 2^(64 · len); carries stop at the top limb.
fn add_shifted(acc: &mut [u64], value: u128, shift: usize, negative: bool) {
    let (q, r) = (shift / 64, shift % 64);
    let (lo, hi) = (value as u64, (value >> 64) as u64);
    let words = if r == 0 {
        [lo, hi, 0]
    } else {
        [lo << r, (hi << r) | (lo >> (64 - r)), hi >> (64 - r)]
    };
    let mut carry = false; // a carry when adding, a borrow when subtracting
    for (k, limb) in acc.iter_mut().enumerate().skip(q) {
        let word = words.get(k - q).copied().unwrap_or(0);
        let (step, c1) = if negative {
            limb.overflowing_sub(word)
        } else {
            limb.overflowing_add(word)
        };
        let (step, c2) = if negative {
            step.overflowing_sub(u64::from(carry))
        } else {
            step.overflowing_add(u64::from(carry))
        };
        *limb = step;
        carry = c1 || c2;
        if k - q >= 2 && !carry {
            break;
        }
    }
}

/// Whether the closed segments ab and cd share at least one point (crossing, touching or
/// overlapping collinearly). Exact for all finite coordinates (see [`orient`]).
pub fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == Ordering::Equal && on_segment(c, d, a))
        || (d2 == Ordering::Equal && on_segment(c, d, b))
        || (d3 == Ordering::Equal && on_segment(a, b, c))
        || (d4 == Ordering::Equal && on_segment(a, b, d))
}

/// Whether two orientation signs are strictly opposite.
fn opposite(p: Ordering, q: Ordering) -> bool {
    matches!(
        (p, q),
        (Ordering::Greater, Ordering::Less) | (Ordering::Less, Ordering::Greater)
    )
}

/// Whether p, known to be collinear with ab, lies within the segment's extent.
pub(super) fn on_segment(a: Point, b: Point, p: Point) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}
