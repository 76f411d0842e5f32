//! Joining polylines whose ends meet.
//!
//! Open polylines are taken in input order; each grows at its tail, then at
//! its head, by the nearest other open polyline whose start or end lies
//! within the tolerance (reversing it when its end is the one that meets),
//! ties going to the lower input index, start before end. A chain whose two
//! ends then meet becomes closed, so a closed outline that was split at its
//! start — into one run or several — is closed again.
//!
//! A junction point is kept once when the two ends coincide (closer than
//! [`SAME_POINT`]); ends that are merely within tolerance keep both points,
//! so every input segment survives unchanged and the gap is drawn as a
//! short stroke no longer than the tolerance.

use glam::DVec2;

use super::index::KdTree;
use crate::geom::Polyline;

/// Ends closer than this (mm) are the same point.
pub const SAME_POINT: f64 = 1e-9;

/// Joins `lines` whose ends lie within `tolerance` mm of each other.
///
/// Closed polylines and single points pass through unchanged; the output
/// keeps the input order (a chain sits where its first line was); empty
/// polylines are dropped.
pub fn join(lines: Vec<Polyline>, tolerance: f64) -> Vec<Polyline> {
    let tol2 = tolerance.max(0.0).powi(2);
    // Output items carry the input index of their first line, to keep order.
    let mut out: Vec<(usize, Polyline)> = Vec::with_capacity(lines.len());
    let mut open: Vec<Vec<DVec2>> = Vec::new();
    let mut seq: Vec<usize> = Vec::new();
    for (k, line) in lines.into_iter().enumerate() {
        if line.points.is_empty() {
            continue;
        }
        if line.closed || line.points.len() < 2 {
            out.push((k, line));
        } else {
            open.push(line.points);
            seq.push(k);
        }
    }
    let ends: Vec<DVec2> = open.iter().flat_map(|p| [p[0], p[p.len() - 1]]).collect();
    let mut tree = KdTree::new(&ends);
    let mut used = vec![false; open.len()];
    for i in 0..open.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        tree.remove(2 * i as u32);
        tree.remove(2 * i as u32 + 1);
        // The chain is head_rev (reversed) followed by tail.
        let mut tail: Vec<DVec2> = std::mem::take(&mut open[i]);
        let mut head_rev: Vec<DVec2> = Vec::new();
        // Grow at the tail.
        while let Some(j_end) = take_near(
            &mut tree,
            &mut used,
            *tail.last().unwrap_or(&DVec2::ZERO),
            tol2,
        ) {
            let (j, at_end) = j_end;
            let mut pts = std::mem::take(&mut open[j]);
            if at_end {
                pts.reverse();
            }
            push_joined(&mut tail, pts);
        }
        // Grow at the head.
        loop {
            let head = head_rev.last().copied().unwrap_or(tail[0]);
            let Some((j, at_end)) = take_near(&mut tree, &mut used, head, tol2) else {
                break;
            };
            let mut pts = std::mem::take(&mut open[j]);
            // Walked from the end that meets the head, the run extends the
            // chain backwards: reverse it when its end is the one that meets.
            if at_end {
                pts.reverse();
            }
            if head_rev.is_empty() {
                head_rev.push(tail[0]);
                tail.remove(0);
            }
            push_joined(&mut head_rev, pts);
        }
        head_rev.reverse();
        head_rev.extend(tail);
        out.push((seq[i], close_if_meeting(head_rev, tol2)));
    }
    out.sort_by_key(|&(k, _)| k);
    out.into_iter().map(|(_, l)| l).collect()
}

/// Takes the nearest live end within `tol2` (squared) of `p`: the line's
/// index and whether it is that line's end (rather than its start).
fn take_near(tree: &mut KdTree, used: &mut [bool], p: DVec2, tol2: f64) -> Option<(usize, bool)> {
    let (_, key) = tree.nearest_within(p, tol2)?;
    let j = (key / 2) as usize;
    used[j] = true;
    tree.remove(2 * j as u32);
    tree.remove(2 * j as u32 + 1);
    Some((j, key % 2 == 1))
}

/// Appends `pts` (which starts at or near the end of `chain`) to `chain`,
/// keeping a coinciding junction point once.
fn push_joined(chain: &mut Vec<DVec2>, pts: Vec<DVec2>) {
    let skip = match (chain.last(), pts.first()) {
        (Some(a), Some(b)) if a.distance(*b) <= SAME_POINT => 1,
        _ => 0,
    };
    chain.extend(pts.into_iter().skip(skip));
}

/// A closed polyline when the chain's ends meet and it has at least three
/// points, else the open chain.
fn close_if_meeting(mut pts: Vec<DVec2>, tol2: f64) -> Polyline {
    let n = pts.len();
    if n >= 3 && (pts[0] - pts[n - 1]).length_squared() <= tol2 {
        if pts[0].distance(pts[n - 1]) <= SAME_POINT {
            pts.pop();
        }
        Polyline::closed(pts)
    } else {
        Polyline::open(pts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;

    #[test]
    fn reversed_run_is_flipped_and_junction_kept_once() {
        let lines = vec![
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]),
            Polyline::open(vec![v(2.0, 0.0), v(1.0, 0.0)]),
        ];
        let out = join(lines, 0.05);
        assert_eq!(
            out,
            vec![Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)])]
        );
    }

    #[test]
    fn grows_at_the_head_too() {
        let lines = vec![
            Polyline::open(vec![v(1.0, 0.0), v(2.0, 0.0)]),
            Polyline::open(vec![v(5.0, 5.0), v(7.0, 7.0)]),
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]),
        ];
        let out = join(lines, 0.05);
        assert_eq!(
            out,
            vec![
                Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)]),
                Polyline::open(vec![v(5.0, 5.0), v(7.0, 7.0)]),
            ]
        );
    }

    #[test]
    fn square_split_in_two_runs_closes_again() {
        // A square drawn as two runs meeting at both ends: (0,0)→(1,0)→(1,1)
        // and (0,0)→(0,1)→(1,1).
        let lines = vec![
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)]),
            Polyline::open(vec![v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0)]),
        ];
        let out = join(lines, 0.05);
        assert_eq!(
            out,
            vec![Polyline::closed(vec![
                v(0.0, 0.0),
                v(1.0, 0.0),
                v(1.0, 1.0),
                v(0.0, 1.0)
            ])]
        );
    }

    #[test]
    fn one_run_whose_ends_meet_closes() {
        let lines = vec![Polyline::open(vec![
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 0.0),
        ])];
        let out = join(lines, 0.05);
        assert_eq!(
            out,
            vec![Polyline::closed(vec![
                v(0.0, 0.0),
                v(1.0, 0.0),
                v(1.0, 1.0)
            ])]
        );
    }

    #[test]
    fn near_miss_within_tolerance_keeps_both_points() {
        let lines = vec![
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]),
            Polyline::open(vec![v(1.03, 0.0), v(2.0, 0.0)]),
        ];
        let out = join(lines, 0.05);
        assert_eq!(
            out,
            vec![Polyline::open(vec![
                v(0.0, 0.0),
                v(1.0, 0.0),
                v(1.03, 0.0),
                v(2.0, 0.0)
            ])]
        );
    }

    #[test]
    fn ends_beyond_tolerance_stay_apart() {
        let lines = vec![
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]),
            Polyline::open(vec![v(1.06, 0.0), v(2.0, 0.0)]),
        ];
        assert_eq!(join(lines.clone(), 0.05), lines);
    }

    #[test]
    fn closed_and_point_lines_pass_through_and_empty_dropped() {
        let sq = Polyline::closed(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)]);
        let dot = Polyline::open(vec![v(0.0, 0.0)]);
        let out = join(vec![sq.clone(), Polyline::default(), dot.clone()], 0.05);
        assert_eq!(out, vec![sq, dot]);
    }

    #[test]
    fn tie_goes_to_lower_index() {
        // Two candidates start exactly at (1,0): the lower index wins.
        let lines = vec![
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]),
            Polyline::open(vec![v(1.0, 0.0), v(1.0, -1.0)]),
            Polyline::open(vec![v(1.0, 0.0), v(1.0, 1.0)]),
        ];
        let out = join(lines, 0.05);
        assert_eq!(out.len(), 2);
        // Tail grows with line 1 first: (0,0)→(1,0)→(1,-1); then the head
        // (0,0) has no partner, so line 2 stays separate.
        assert_eq!(
            out[0],
            Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, -1.0)])
        );
        assert_eq!(out[1], Polyline::open(vec![v(1.0, 0.0), v(1.0, 1.0)]));
    }
}
