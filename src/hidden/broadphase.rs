//! Which outlines can overlap: the boxes cut into horizontal strips and
//! swept along x within each, so a frame of n ellipsoids of bounded overlap
//! costs about O(n log n) rather than the O(n²) of trying every pair.
//!
//! Each box is entered in every strip it touches, the strips' entries in
//! order of the boxes' left sides (one sort of all the boxes, then a
//! counting sort by strip, which keeps that order). In a strip, a box's
//! partners in x are the boxes after it up to the first that starts right
//! of it; a pair is reported once, from the strip holding the low edge of
//! their intersection (that edge lies in both boxes, so both are in the
//! strip). The strips are as high as the mean box, fewer if that would make
//! more than n of them.

use glam::DVec2;

/// An axis-aligned box (min, max).
pub type Aabb = (DVec2, DVec2);

/// Whether two boxes overlap or touch.
#[inline]
#[cfg(test)] // a reference for the tests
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
    let height = (hi.y - lo.y).max(f64::MIN_POSITIVE);
    let strip = (size / good as f64)
        .max(height / good as f64)
        .max(f64::MIN_POSITIVE);
    let ns = ((height / strip).ceil() as usize).clamp(1, good);
    let inv = strip.recip();
    let row = |y: f64| (((y - lo.y) * inv) as usize).min(ns - 1);
    // The finite boxes by their left sides.
    let mut order: Vec<(f64, u32)> = boxes
        .iter()
        .enumerate()
        .filter(|(_, b)| finite(b))
        .map(|(i, b)| (b.0.x, i as u32))
        .collect();
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    // Counting sort of (strip, box) entries, in that order.
    let mut start = vec![0usize; ns + 1];
    for &(_, i) in &order {
        let b = &boxes[i as usize];
        for r in row(b.0.y)..=row(b.1.y) {
            start[r + 1] += 1;
        }
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    let mut fill = start.clone();
    // An entry: the box's index, its corners and its low strip.
    let mut entries = vec![(0u32, [0.0f64; 4], 0u32); start[ns]];
    for &(_, i) in &order {
        let b = &boxes[i as usize];
        let (r0, r1) = (row(b.0.y), row(b.1.y));
        for r in r0..=r1 {
            entries[fill[r]] = (i, [b.0.x, b.0.y, b.1.x, b.1.y], r0 as u32);
            fill[r] += 1;
        }
    }
    // A strip's pairs are gathered first and reported after: whether a
    // pair meets is random, so it is stored whatever the answer and kept
    // by advancing the count (a mispredicted branch per pair costs more
    // than the store).
    let mut found_here: Vec<(u32, u32)> = Vec::new();
    for r in 0..ns {
        let here = &entries[start[r]..start[r + 1]];
        let mut kept = 0;
        for (k, &(i, bi, ri)) in here.iter().enumerate() {
            let room = kept + here.len() - k;
            if found_here.len() < room {
                found_here.resize(room, (0, 0));
            }
            for &(j, bj, rj) in &here[k + 1..] {
                if bj[0] > bi[2] {
                    break;
                }
                // They meet in y, and this is the strip of the
                // intersection's low edge (the larger of the two low
                // strips).
                let meet = (bi[1] <= bj[3]) & (bj[1] <= bi[3]) & (ri.max(rj) == r as u32);
                found_here[kept] = (i.min(j), i.max(j));
                kept += usize::from(meet);
            }
        }
        for &(i, j) in &found_here[..kept] {
            found(i as usize, j as usize);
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
        let mut rnd = crate::test_rng::units(7);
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

    #[test]
    fn flat_tall_and_equal_boxes_are_paired_exactly() {
        let mut rnd = crate::test_rng::units(11);
        let scenes: [Vec<Aabb>; 3] = [
            // All on one line (no height at all).
            (0..200)
                .map(|_| {
                    let x = rnd() * 100.0;
                    (DVec2::new(x, 2.0), DVec2::new(x + rnd() * 3.0, 2.0))
                })
                .collect(),
            // Tall and thin, each crossing many strips.
            (0..200)
                .map(|_| {
                    let (x, y) = (rnd() * 100.0, rnd() * 100.0);
                    (DVec2::new(x, y), DVec2::new(x + 0.5, y + rnd() * 80.0))
                })
                .collect(),
            // The same box many times.
            vec![(DVec2::new(1.0, 1.0), DVec2::new(2.0, 3.0)); 50],
        ];
        for (k, boxes) in scenes.iter().enumerate() {
            let mut got = Vec::new();
            overlapping_pairs(boxes, |i, j| got.push((i, j)));
            got.sort_unstable();
            assert_eq!(got, brute(boxes), "scene {k}");
        }
    }
}
