//! The convex pieces every brush is a union of — disc, cone sector, band — as the x interval of
//! each grid row, relative to the brush's origin. Pure geometry on 2-vectors with no grid and no
//! map, so it stands below the canvas that fills the rows and the painter that picks the pieces.

/// A 2-vector.
pub(super) type V = (f64, f64);

#[inline]
pub(super) fn rotate(v: V, c: f64, s: f64) -> V {
    (v.0 * c - v.1 * s, v.0 * s + v.1 * c)
}

/// Empty interval marker.
pub(super) const NONE: V = (1.0, -1.0);

/// The half plane `a·dx + k·dy + c ≥ 0` as a bound on dx that is linear in the row offset dy, so a
/// row costs one multiply-add per edge instead of a division.
#[derive(Debug, Clone, Copy)]
pub(super) enum Bound {
    /// `dx ≥ m·dy + q`
    Lower(f64, f64),
    /// `dx ≤ m·dy + q`
    Upper(f64, f64),
    /// The edge is horizontal: the whole row is in when `k·dy + c ≥ 0`, else none of it.
    Row(f64, f64),
}

impl Bound {
    #[inline]
    fn new(a: f64, k: f64, c: f64) -> Bound {
        if a > 0.0 {
            Bound::Lower(-k / a, -c / a)
        } else if a < 0.0 {
            Bound::Upper(-k / a, -c / a)
        } else {
            Bound::Row(k, c)
        }
    }

    #[inline]
    fn clip(self, iv: V, dy: f64) -> V {
        match self {
            Bound::Lower(m, q) => (iv.0.max(m * dy + q), iv.1),
            Bound::Upper(m, q) => (iv.0, iv.1.min(m * dy + q)),
            Bound::Row(k, c) => {
                if k * dy + c >= 0.0 {
                    iv
                } else {
                    NONE
                }
            }
        }
    }
}

/// Row `dy` of the disc of squared radius `r2` round the origin.
#[inline]
pub(super) fn disc_row(dy: f64, r2: f64) -> V {
    let s2 = r2 - dy * dy;
    if s2 < 0.0 {
        NONE
    } else {
        let s = s2.sqrt();
        (-s, s)
    }
}

/// The two edges of a cone with apex at the origin between the edge directions `right` (clockwise
/// edge) and `left`; the cone is narrower than a half plane.
#[inline]
pub(super) fn cone_edges(left: V, right: V) -> [Bound; 2] {
    // cross(right, d) ≥ 0 and cross(d, left) ≥ 0.
    [
        Bound::new(-right.1, right.0, 0.0),
        Bound::new(left.1, -left.0, 0.0),
    ]
}

/// Row `dy` of the cone with edges `edges` cut at squared radius `r2`.
#[inline]
pub(super) fn sector_row(dy: f64, r2: f64, edges: &[Bound; 2]) -> V {
    let iv = disc_row(dy, r2);
    if iv.0 > iv.1 {
        return iv;
    }
    edges[1].clip(edges[0].clip(iv, dy), dy)
}

/// The band `t_lo ≤ d·u ≤ t_hi`, `|u × d| ≤ half_w` (u a unit vector) as four edges.
#[inline]
pub(super) fn band_edges(u: V, t_lo: f64, t_hi: f64, half_w: f64) -> [Bound; 4] {
    [
        Bound::new(u.0, u.1, -t_lo),
        Bound::new(-u.0, -u.1, t_hi),
        Bound::new(u.1, -u.0, half_w),
        Bound::new(-u.1, u.0, half_w),
    ]
}

#[inline]
pub(super) fn band_row(dy: f64, edges: &[Bound; 4]) -> V {
    edges
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |iv, e| e.clip(iv, dy))
}

#[inline]
pub(super) fn union(a: V, b: V) -> V {
    if a.0 > a.1 {
        b
    } else if b.0 > b.1 {
        a
    } else {
        (a.0.min(b.0), a.1.max(b.1))
    }
}

/// y extent of the cone sector from `p` along `u` (half angle cosine `cos_half`) cut at `r`.
#[inline]
pub(super) fn sector_y_extent(p: V, u: V, cos_half: f64, left: V, right: V, r: f64) -> V {
    let lo = p.1.min(p.1 + r * left.1).min(p.1 + r * right.1);
    let hi = p.1.max(p.1 + r * left.1).max(p.1 + r * right.1);
    // The arc reaches straight up (down) when that direction lies inside the cone.
    let hi = if u.1 >= cos_half { p.1 + r } else { hi };
    let lo = if -u.1 >= cos_half { p.1 - r } else { lo };
    (lo, hi)
}
