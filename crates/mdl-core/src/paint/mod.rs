//! The painter Ψ (Eq. 18): turns statements into a local map with the brushes of Fig. 19.
//!
//! This is the hot loop of the whole system: every correction repaints a robot's whole log. Every
//! brush is a union of convex pieces (cone, disc, band, annulus sector), so it is rasterised row by
//! row: for each grid row one square root and a few divisions give the span of cells whose centres
//! lie inside, and the span is filled with `slice::fill` (a memset). Trigonometry is per statement
//! (one `sin_cos` of the heading; mount angles are pre-rotated once per painter), never per cell.
//! Painting allocates nothing.
//!
//! Painting is in time order and later statements overwrite earlier ones. Within one sonar ring
//! all free cones are painted before any echo arc, so one beam's cone never erases a neighbour's echo.
//! A brush's label (if any) is written to band b3 on every cell the statement paints; statements
//! without a label leave b3 alone, so a terrain tag survives later sensor sweeps.

// Each part is a private module and everything public is re-exported here, so the public paths
// stay `paint::*`. The convex pieces a brush is made of, one x interval per grid row (`shapes`),
// stand below the `canvas` that fills those rows and walks rays, which stands below the `painter`
// that turns statements into brushes.
mod canvas;
mod painter;
mod shapes;

pub use painter::{PaintMode, PaintStats, Painter};
