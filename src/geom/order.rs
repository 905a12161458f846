//! A spatial order of points along a Hilbert curve.
//!
//! Numbering the vertices of a large mesh so that neighbours in the plane
//! are near in memory makes every pass over stars and edges read memory in
//! order: the caches then hold the neighbourhood being worked on. A Hilbert
//! curve keeps consecutive points adjacent (a Morton curve jumps at every
//! quadrant boundary).

/// Cells per side of the grid the curve runs on (2^16).
const BITS: u32 = 16;

/// The index of the cell `(x, y)` (each below `2^BITS`) along the Hilbert
/// curve of the `2^BITS × 2^BITS` grid.
fn hilbert_index(mut x: u32, mut y: u32) -> u64 {
    let top = (1u32 << BITS) - 1;
    let mut d = 0u64;
    let mut s = 1u32 << (BITS - 1);
    while s > 0 {
        let rx = u32::from(x & s != 0);
        let ry = u32::from(y & s != 0);
        d += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
        // Rotate the quadrant so that the sub-curve is entered and left on
        // the sides the curve expects.
        if ry == 0 {
            if rx == 1 {
                x = top - x;
                y = top - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s >>= 1;
    }
    d
}

/// Hilbert keys of `points` on a grid over their bounding square; points
/// with a non-finite coordinate get `u64::MAX`.
pub fn hilbert_keys(points: &[[f64; 2]]) -> Vec<u64> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
    {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let scale = if span > 0.0 {
        f64::from((1u32 << BITS) - 1) / span
    } else {
        0.0
    };
    points
        .iter()
        .map(|p| {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return u64::MAX;
            }
            // In [0, 2^BITS - 1] by construction; the cast saturates anyway.
            let cell = |d: usize| ((p[d] - lo[d]) * scale) as u32;
            hilbert_index(cell(0), cell(1))
        })
        .collect()
}

/// The indices of `points` sorted along a Hilbert curve (ties by index,
/// so the order is deterministic).
pub fn hilbert_order(points: &[[f64; 2]]) -> Vec<u32> {
    let keys = hilbert_keys(points);
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.sort_unstable_by_key(|&i| (keys[i as usize], i));
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_visits_every_cell_of_a_grid_once_stepping_to_a_neighbour() {
        let w = 16usize;
        let points: Vec<[f64; 2]> = (0..w * w)
            .map(|i| [(i % w) as f64, (i / w) as f64])
            .collect();
        let order = hilbert_order(&points);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..(w * w) as u32).collect::<Vec<_>>());
        for pair in order.windows(2) {
            let (a, b) = (points[pair[0] as usize], points[pair[1] as usize]);
            let step = (a[0] - b[0]).abs() + (a[1] - b[1]).abs();
            assert_eq!(step, 1.0, "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn degenerate_inputs_keep_the_index_order() {
        assert!(hilbert_order(&[]).is_empty());
        assert_eq!(hilbert_order(&[[2.0, 2.0]; 3]), vec![0, 1, 2]);
        let keys = hilbert_keys(&[[0.0, 0.0], [f64::NAN, 1.0], [1.0, 1.0]]);
        assert_eq!(keys[1], u64::MAX);
        assert!(keys[0] < u64::MAX && keys[2] < u64::MAX);
    }
}
