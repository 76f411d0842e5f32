//! Which outlines can overlap: a uniform grid over axis-aligned boxes, so a
//! frame of n ellipsoids of bounded overlap costs about O(n) rather than the
//! O(n²) of trying every pair.
//!
//! Each box is entered in every grid cell it touches; a pair of boxes is
//! reported once, from the cell holding the low corner of their
//! intersection (that corner lies in both boxes, so both are in the cell).
//! The cell size is the mean box size, enlarged if needed so the grid has at
//! most about 4n cells.

use glam::DVec2;

/// An axis-aligned box (min, max).
pub type Aabb = (DVec2, DVec2);

/// Whether two boxes overlap or touch.
#[inline]
pub fn overlap(a: &Aabb, b: &Aabb) -> bool {
    a.0.x <= b.1.x && b.0.x <= a.1.x && a.0.y <= b.1.y && b.0.y <= a.1.y
}

/// Calls `found(i, j)` (i < j) once for every pair of overlapping or
/// touching boxes. Boxes that are not finite are paired with every other
/// box, so nothing is missed.
pub fn overlapping_pairs(boxes: &[Aabb], mut found: impl FnMut(usize, usize)) {
    let n = boxes.len();
    if n < 2 {
        return;
    }
    let finite = |b: &Aabb| b.0.is_finite() && b.1.is_finite() && b.0.x <= b.1.x && b.0.y <= b.1.y;
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    let mut size = 0.0;
    let mut good = 0usize;
    for b in boxes.iter().filter(|b| finite(b)) {
        lo = lo.min(b.0);
        hi = hi.max(b.1);
        size += (b.1 - b.0).max_element();
        good += 1;
    }
    // Anything not finite is paired with everything.
    for (i, b) in boxes.iter().enumerate() {
        if !finite(b) {
            for (j, bj) in boxes.iter().enumerate() {
                if j != i && (j > i || finite(bj)) {
                    found(i.min(j), i.max(j));
                }
            }
        }
    }
    if good < 2 {
        return;
    }
    let extent = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let mut cell = (size / good as f64).max(f64::MIN_POSITIVE);
    let max_cells = 4.0 * good as f64 + 16.0;
    if (extent.x / cell).ceil() * (extent.y / cell).ceil() > max_cells {
        cell = (extent.x * extent.y / max_cells)
            .sqrt()
            .max(extent.max_element() / max_cells);
    }
    let nx = ((extent.x / cell).ceil() as usize).clamp(1, 1 << 20);
    let ny = ((extent.y / cell).ceil() as usize).clamp(1, 1 << 20);
    let inv_cell = cell.recip();
    let index = |v: f64, lo: f64, n: usize| (((v - lo) * inv_cell) as usize).min(n - 1);
    let span = |b: &Aabb| {
        (
            index(b.0.x, lo.x, nx),
            index(b.1.x, lo.x, nx),
            index(b.0.y, lo.y, ny),
            index(b.1.y, lo.y, ny),
        )
    };
    // Counting sort of (cell, box) entries.
    let mut start = vec![0usize; nx * ny + 1];
    for b in boxes.iter().filter(|b| finite(b)) {
        let (x0, x1, y0, y1) = span(b);
        for y in y0..=y1 {
            for x in x0..=x1 {
                start[y * nx + x + 1] += 1;
            }
        }
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    // Each cell's boxes side by side (with their indices), so a cell's
    // pairs are tried over contiguous memory.
    let mut fill = start.clone();
    // An entry: the box's index, its corners and its low cell (x, y).
    let mut entries = vec![(0u32, [0.0f64; 4], 0u32, 0u32); start[nx * ny]];
    for (i, b) in boxes.iter().enumerate().filter(|(_, b)| finite(b)) {
        let (x0, x1, y0, y1) = span(b);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = y * nx + x;
                entries[fill[c]] = (i as u32, [b.0.x, b.0.y, b.1.x, b.1.y], x0 as u32, y0 as u32);
                fill[c] += 1;
            }
        }
    }
    for c in 0..nx * ny {
        let here = &mut entries[start[c]..start[c + 1]];
        // Sorted by their left sides, a box's partners in x are the boxes
        // after it up to the first that starts right of it.
        here.sort_unstable_by(|a, b| a.1[0].total_cmp(&b.1[0]));
        let here = &*here;
        let (cx, cy) = ((c % nx) as u32, (c / nx) as u32);
        for (k, &(i, bi, xi, yi)) in here.iter().enumerate() {
            for &(j, bj, xj, yj) in &here[k + 1..] {
                if bj[0] > bi[2] {
                    break;
                }
                // They meet in y, and this is the cell of the intersection's
                // low corner (the cell index is monotone, so it is the
                // larger of the two low cells): one branch, not short-circuit.
                let meet = (bi[1] <= bj[3]) & (bj[1] <= bi[3]);
                let mine = (xi.max(xj) == cx) & (yi.max(yj) == cy);
                if meet & mine {
                    let (i, j) = (i as usize, j as usize);
                    found(i.min(j), i.max(j));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(boxes: &[Aabb]) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if overlap(&boxes[i], &boxes[j]) {
                    v.push((i, j));
                }
            }
        }
        v
    }

    #[test]
    fn grid_finds_exactly_the_overlapping_pairs() {
        let mut rng = crate::test_rng::Lcg::new(7);
        let mut rnd = || rng.unit();
        for n in [0, 1, 2, 5, 50, 400] {
            let mut boxes: Vec<Aabb> = (0..n)
                .map(|_| {
                    let c = DVec2::new(rnd() * 100.0, rnd() * 60.0);
                    let h = DVec2::new(rnd() * 6.0, rnd() * 3.0)
                        * if rnd() < 0.05 { 10.0 } else { 1.0 };
                    (c - h, c + h)
                })
                .collect();
            if n > 3 {
                // A point box, a touching pair and a non-finite box.
                boxes[0] = (DVec2::new(5.0, 5.0), DVec2::new(5.0, 5.0));
                boxes[1] = (DVec2::new(10.0, 0.0), DVec2::new(20.0, 1.0));
                boxes[2] = (DVec2::new(20.0, 1.0), DVec2::new(30.0, 2.0));
                boxes[3] = (DVec2::new(f64::NAN, 0.0), DVec2::new(1.0, 1.0));
            }
            let mut got = Vec::new();
            overlapping_pairs(&boxes, |i, j| got.push((i, j)));
            got.sort_unstable();
            let mut want = brute(&boxes);
            if n > 3 {
                // The non-finite box is paired with every other.
                want.retain(|&(i, j)| i != 3 && j != 3);
                want.extend((0..n).filter(|&j| j != 3).map(|j| (j.min(3), j.max(3))));
                want.sort_unstable();
            }
            assert_eq!(got, want, "n = {n}");
        }
    }
}
