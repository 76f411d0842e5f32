//! Greedy nearest-endpoint ordering and reloop.
//!
//! From the pen's position (home at first) the next polyline is the one with
//! the nearest *entry*: an open polyline can be entered at its start or, drawn
//! reversed, at its end; a closed polyline, when reloop is on, at any of its
//! vertices (it is rotated to start there), else at its first point. Ties go
//! to the smallest `(squared distance, polyline index, entry)` so the order is
//! reproducible.

use glam::DVec2;

use super::index::KdTree;
use crate::geom::Polyline;

/// How a polyline is entered.
#[derive(Debug, Clone, Copy)]
struct Entry {
    line: u32,
    /// For an open polyline 0 = start, 1 = end; for a closed one the vertex.
    at: u32,
}

/// The entries of `line` (index `l`) in tie-break order.
fn entries_of(l: u32, line: &Polyline, reloop: bool, out: &mut Vec<(DVec2, Entry)>) {
    let pts = &line.points;
    if line.closed && reloop {
        for (i, &p) in pts.iter().enumerate() {
            out.push((
                p,
                Entry {
                    line: l,
                    at: i as u32,
                },
            ));
        }
    } else if line.closed || pts.len() == 1 {
        out.push((pts[0], Entry { line: l, at: 0 }));
    } else {
        out.push((pts[0], Entry { line: l, at: 0 }));
        out.push((pts[pts.len() - 1], Entry { line: l, at: 1 }));
    }
}

/// `line` redrawn so that it starts at entry `at` (see [`Entry::at`]).
fn enter(mut line: Polyline, at: u32) -> Polyline {
    if line.closed {
        line.points.rotate_left(at as usize);
    } else if at == 1 {
        line.points.reverse();
    }
    line
}

/// Where the pen is after drawing `line`.
pub fn exit_point(line: &Polyline) -> DVec2 {
    if line.closed {
        line.points[0]
    } else {
        line.points[line.points.len() - 1]
    }
}

/// Orders `lines` greedily by nearest entry from `home` (empty polylines are
/// dropped). With `reloop`, closed polylines may be entered at any vertex.
pub fn greedy(lines: Vec<Polyline>, home: DVec2, reloop: bool) -> Vec<Polyline> {
    let lines: Vec<Polyline> = lines.into_iter().filter(|l| !l.points.is_empty()).collect();
    let mut items = Vec::with_capacity(2 * lines.len());
    let mut first = Vec::with_capacity(lines.len() + 1);
    for (l, line) in lines.iter().enumerate() {
        first.push(items.len() as u32);
        entries_of(l as u32, line, reloop, &mut items);
    }
    first.push(items.len() as u32);
    let pts: Vec<DVec2> = items.iter().map(|&(p, _)| p).collect();
    let mut tree = KdTree::new(&pts);
    let mut slots: Vec<Option<Polyline>> = lines.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(slots.len());
    let mut pen = home;
    while let Some((_, key)) = tree.nearest(pen) {
        let e = items[key as usize].1;
        let l = e.line as usize;
        for k in first[l]..first[l + 1] {
            tree.remove(k);
        }
        let Some(line) = slots[l].take() else {
            continue;
        };
        let line = enter(line, e.at);
        pen = exit_point(&line);
        out.push(line);
    }
    out
}

/// Rotates every closed polyline (in drawing order) to start at the vertex
/// that makes the travel into it from the pen and out of it to the next
/// polyline's start (or home, after the last) shortest; among equals, the
/// vertex nearest the pen, then the current start. Never adds travel.
pub fn reloop(lines: &mut [Polyline], home: DVec2) {
    let mut pen = home;
    for i in 0..lines.len() {
        if lines[i].points.is_empty() {
            continue;
        }
        if lines[i].closed && lines[i].points.len() > 1 {
            let next = lines[i + 1..]
                .iter()
                .find(|l| !l.points.is_empty())
                .map_or(home, |l| l.points[0]);
            let pts = &lines[i].points;
            let cost = |j: usize| {
                let a = pen.distance(pts[j]);
                (a + pts[j].distance(next), a)
            };
            let mut best = 0usize;
            let mut best_cost = cost(0);
            for j in 1..pts.len() {
                let c = cost(j);
                if c.0 < best_cost.0 || (c.0 == best_cost.0 && c.1 < best_cost.1) {
                    best = j;
                    best_cost = c;
                }
            }
            lines[i].points.rotate_left(best);
        }
        pen = exit_point(&lines[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;

    #[test]
    fn hand_made_order_with_reversal() {
        // From (0,0): b's end (1,0) is nearest → b reversed; pen (1,5);
        // then a's start (2,5); pen (2,9); then c.
        let a = Polyline::open(vec![v(2.0, 5.0), v(2.0, 9.0)]);
        let b = Polyline::open(vec![v(1.0, 5.0), v(1.0, 0.0)]);
        let c = Polyline::open(vec![v(9.0, 9.0), v(9.0, 1.0)]);
        let out = greedy(vec![a.clone(), b, c.clone()], DVec2::ZERO, true);
        assert_eq!(
            out,
            vec![Polyline::open(vec![v(1.0, 0.0), v(1.0, 5.0)]), a, c]
        );
    }

    #[test]
    fn closed_polyline_entered_at_nearest_vertex() {
        let sq = Polyline::closed(vec![
            v(10.0, 10.0),
            v(11.0, 10.0),
            v(11.0, 11.0),
            v(10.0, 11.0),
        ]);
        let out = greedy(vec![sq.clone()], v(12.0, 12.0), true);
        assert_eq!(out[0].points[0], v(11.0, 11.0));
        assert!(out[0].closed);
        let out = greedy(vec![sq.clone()], v(12.0, 12.0), false);
        assert_eq!(out[0], sq);
    }

    #[test]
    fn reloop_picks_vertex_nearest_the_pen() {
        let mut lines = vec![Polyline::closed(vec![
            v(10.0, 10.0),
            v(11.0, 10.0),
            v(11.0, 11.0),
            v(10.0, 11.0),
        ])];
        reloop(&mut lines, v(0.0, 20.0));
        assert_eq!(
            lines[0].points,
            vec![v(10.0, 11.0), v(10.0, 10.0), v(11.0, 10.0), v(11.0, 11.0)]
        );
    }

    #[test]
    fn reloop_weighs_the_way_out() {
        // Pen at (0,0), next line starts at (4,0): vertices (1,1) and (3,1)
        // tie on the way in + out (√2+√10 each way); (1,1) is nearer the pen.
        let mut lines = vec![
            Polyline::closed(vec![v(2.0, 3.0), v(3.0, 1.0), v(1.0, 1.0)]),
            Polyline::open(vec![v(4.0, 0.0), v(5.0, 0.0)]),
        ];
        reloop(&mut lines, DVec2::ZERO);
        assert_eq!(lines[0].points[0], v(1.0, 1.0));
    }
}
