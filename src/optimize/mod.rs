//! The path optimizer: fewer lifts, less pen-up travel, fewer points.
//!
//! [`optimize`] runs, in this order:
//!
//! 1. [`join`](join::join): polylines whose ends meet within
//!    [`OptimizeOptions::join_tolerance`] become one; split outlines close again.
//! 2. [`simplify`](simplify::simplify_all): vertices that move the drawing by
//!    at most [`OptimizeOptions::simplify_tolerance`] are dropped.
//! 3. [`greedy`](order::greedy): nearest entry first from
//!    [`OptimizeOptions::home`], reversing open polylines and (with
//!    [`OptimizeOptions::reloop`]) entering closed ones at any vertex.
//! 4. [`improve`](improve::improve): 2-opt and Or-opt moves within
//!    [`OptimizeOptions::improve`]'s budget; never worse than the greedy order.
//! 5. [`reloop`](order::reloop): each closed polyline starts where travel in
//!    and out is shortest.
//!
//! The result is the one with the least pen-up travel among the improved
//! order, the greedy order and the input order (simplified and relooped
//! only), so optimizing never adds travel.
//!
//! Pen-up travel counts home → first and last → home. A [`Sheet`] is
//! optimized layer by layer ([`optimize_sheet`]): layers keep their order and
//! their lines, and each is drawn from home and back.

pub mod improve;
pub(crate) mod index;
pub mod join;
mod matching;
mod moves;
pub mod order;
pub mod simplify;
pub(crate) mod stats;
mod tour;

use std::time::Duration;

use glam::DVec2;

pub use stats::PlotStats;

use crate::geom::Polyline;
use crate::page::Sheet;

/// How hard to try after the greedy order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Improve {
    /// Greedy order only.
    None,
    /// At most this many passes (reproducible: use this in tests).
    Passes(u32),
    /// Until no move improves or this much time has passed (the result then
    /// depends on the machine's speed).
    TimeBudget(Duration),
}

/// What the optimizer does.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeOptions {
    /// Join ends within this many mm (`None`: do not join). Default 0.05.
    pub join_tolerance: Option<f64>,
    /// Drop vertices that move the drawing by at most this many mm (`None`:
    /// keep every vertex). Default 0.01, or the device resolution.
    pub simplify_tolerance: Option<f64>,
    /// Let closed polylines start at any vertex. Default true.
    pub reloop: bool,
    /// The improvement budget. Default 100 passes.
    pub improve: Improve,
    /// Where the pen starts and ends, page mm. Default (0, 0).
    pub home: DVec2,
    /// Neighbours per end point in the improvement search. Default 14.
    pub neighbours: usize,
    /// The longest stretch of the order (in polylines) one improving move
    /// may reverse or move a run across. Default 50 000.
    pub max_span: usize,
    /// Perturbation kicks per polyline after the local search converges
    /// (iterated local search; 0 turns it off; layers of more than 20 000
    /// polylines get none). Default 1.
    pub kicks_per_line: f64,
    /// At most this many kicks in all. Default 10 000.
    pub max_kicks: usize,
    /// Start the improvement from a greedy matching of end points rather
    /// than the nearest-entry order (the better of the two results is kept
    /// either way). Default true.
    pub greedy_matching: bool,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            join_tolerance: Some(0.05),
            simplify_tolerance: Some(0.01),
            reloop: true,
            improve: Improve::Passes(100),
            home: DVec2::ZERO,
            neighbours: 14,
            max_span: 50_000,
            kicks_per_line: 1.0,
            max_kicks: 10_000,
            greedy_matching: true,
        }
    }
}

/// The optimized lines and what they cost before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimized {
    /// The lines in drawing order.
    pub lines: Vec<Polyline>,
    /// Statistics of the input, in input order (non-finite points dropped).
    pub before: PlotStats,
    /// Statistics of the output.
    pub after: PlotStats,
}

/// Joins, simplifies, orders and improves `lines` (see the module docs).
///
/// Deterministic: the same lines and options give the same output, unless
/// the budget is [`Improve::TimeBudget`]. Points that are not finite are
/// dropped first (and empty polylines with them).
pub fn optimize(lines: Vec<Polyline>, opts: &OptimizeOptions) -> Optimized {
    // Points that are not finite cannot be drawn: they are dropped.
    let input: Vec<Polyline> = lines
        .into_iter()
        .map(|mut l| {
            l.points.retain(|p| p.is_finite());
            l
        })
        .filter(|l| !l.points.is_empty())
        .collect();
    let before = PlotStats::of(&input, opts.home);
    // The fallback: the input as it was, only simplified and relooped, which
    // cannot travel more than the input.
    let mut kept = match opts.simplify_tolerance {
        Some(tol) => simplify::simplify_all(input.clone(), tol),
        None => input.clone(),
    };
    let mut lines = input;
    if let Some(tol) = opts.join_tolerance {
        lines = join::join(lines, tol);
    }
    if let Some(tol) = opts.simplify_tolerance {
        lines = simplify::simplify_all(lines, tol);
    }
    let mut greedy = order::greedy(lines, opts.home, opts.reloop);
    let improved = if opts.improve == Improve::None {
        None
    } else {
        let mut better = improved_order(&greedy, opts);
        if opts.reloop {
            order::reloop(&mut better, opts.home);
        }
        Some(better)
    };
    if opts.reloop {
        order::reloop(&mut greedy, opts.home);
        order::reloop(&mut kept, opts.home);
    }
    // The shortest travel wins; on a tie the earlier (more optimized) one.
    let mut best: Option<(Vec<Polyline>, PlotStats)> = None;
    for candidate in [improved, Some(greedy), Some(kept)].into_iter().flatten() {
        let s = PlotStats::of(&candidate, opts.home);
        if best.as_ref().is_none_or(|(_, b)| s.pen_up < b.pen_up) {
            best = Some((candidate, s));
        }
    }
    let (lines, after) = best.unwrap_or_default();
    Optimized {
        lines,
        before,
        after,
    }
}

/// `greedy` reordered by the improvement search.
fn improved_order(greedy: &[Polyline], opts: &OptimizeOptions) -> Vec<Polyline> {
    let nodes: Vec<(DVec2, DVec2)> = greedy
        .iter()
        .map(|l| (l.points[0], order::exit_point(l)))
        .collect();
    let limits = improve::Limits {
        budget: opts.improve,
        neighbours: opts.neighbours,
        max_span: opts.max_span,
        greedy_edge_start: opts.greedy_matching,
        kicks: ((opts.kicks_per_line.max(0.0) * greedy.len() as f64) as usize).min(opts.max_kicks),
    };
    improve::improve(&nodes, opts.home, &limits)
        .into_iter()
        .map(|(i, flipped)| {
            let mut l = greedy[i as usize].clone();
            if flipped {
                reverse(&mut l);
            }
            l
        })
        .collect()
}

/// Draws `line` the other way round (a closed one keeps its start).
pub fn reverse(line: &mut Polyline) {
    if line.closed {
        if line.points.len() > 2 {
            line.points[1..].reverse();
        }
    } else {
        line.points.reverse();
    }
}

/// Statistics of one layer of a sheet, before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerStats {
    /// The layer's name.
    pub name: String,
    /// Before optimizing, in input order.
    pub before: PlotStats,
    /// After optimizing.
    pub after: PlotStats,
}

/// Optimizes every layer of `sheet` on its own (all of a layer's lines
/// together, so a tiled sheet is optimized as a whole); layers keep their
/// order and names. Colour layers (a pen each, drawn one after another)
/// are planned in a chain: each from where the one before it ends.
///
/// ```
/// use glam::DVec2;
/// use ovoid::geom::Polyline;
/// use ovoid::optimize::{OptimizeOptions, optimize_sheet};
/// use ovoid::page::{Layer, Paper, Sheet};
///
/// // Two halves of one line, the second drawn backwards and far from the first.
/// let a = Polyline::open(vec![DVec2::new(10.0, 10.0), DVec2::new(50.0, 10.0)]);
/// let b = Polyline::open(vec![DVec2::new(90.0, 10.0), DVec2::new(50.0, 10.0)]);
/// let sheet = Sheet {
///     paper: Paper::new("a4", 210.0, 297.0),
///     layers: vec![Layer::new("frame 0001", vec![a, b])],
/// };
/// let (optimized, stats) = optimize_sheet(&sheet, &OptimizeOptions::default());
/// // Joined where the ends meet: one polyline, one lift fewer.
/// assert_eq!(optimized.layers[0].lines.len(), 1);
/// assert_eq!((stats[0].before.polylines, stats[0].after.polylines), (2, 1));
/// assert!(stats[0].after.pen_up <= stats[0].before.pen_up);
/// ```
pub fn optimize_sheet(sheet: &Sheet, opts: &OptimizeOptions) -> (Sheet, Vec<LayerStats>) {
    let mut stats = Vec::with_capacity(sheet.layers.len());
    let mut home = opts.home;
    let layers = sheet
        .layers
        .iter()
        .map(|layer| {
            let o = if layer.colour.is_some() {
                let o = optimize(
                    layer.lines.clone(),
                    &OptimizeOptions {
                        home,
                        ..opts.clone()
                    },
                );
                if let Some(end) = o.lines.last().and_then(|l| l.stroke_points().last()) {
                    home = end;
                }
                o
            } else {
                optimize(layer.lines.clone(), opts)
            };
            stats.push(LayerStats {
                name: layer.name.clone(),
                before: o.before,
                after: o.after,
            });
            layer.with_lines(o.lines)
        })
        .collect();
    (
        Sheet {
            paper: sheet.paper.clone(),
            layers,
        },
        stats,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::Layer;
    use glam::dvec2 as v;

    #[test]
    fn non_finite_points_are_dropped_not_panicked_on() {
        let lines = vec![
            Polyline::open(vec![v(f64::NAN, 0.0), v(1.0, 0.0), v(2.0, 0.0)]),
            Polyline::open(vec![v(f64::INFINITY, 0.0)]),
            Polyline::open(vec![v(5.0, 5.0), v(6.0, 5.0)]),
        ];
        let o = optimize(lines, &OptimizeOptions::default());
        assert_eq!(o.lines.len(), 2);
        assert!(o.after.pen_up.is_finite() && o.before.pen_up.is_finite());
        assert_eq!(o.before.polylines, 2);
    }

    #[test]
    fn colour_layers_are_planned_each_from_where_the_one_before_ends() {
        let seg = |a: (f64, f64), b: (f64, f64)| Polyline::open(vec![v(a.0, a.1), v(b.0, b.1)]);
        let coloured = |n: usize, lines| {
            let mut l = Layer::new(format!("{n}"), lines);
            l.colour = Some(crate::colour::Rgb::new(n as u8, 0, 0));
            l.number = Some(n);
            l
        };
        let sheet = Sheet {
            paper: crate::page::Paper::new("a4", 210.0, 297.0),
            layers: vec![
                coloured(1, vec![seg((100.0, 100.0), (110.0, 100.0))]),
                coloured(
                    2,
                    vec![
                        seg((1.0, 1.0), (2.0, 1.0)),
                        seg((111.0, 100.0), (120.0, 100.0)),
                    ],
                ),
            ],
        };
        let (out, _) = optimize_sheet(&sheet, &OptimizeOptions::default());
        // The second pen starts beside the first one's end, not at home.
        assert_eq!(out.layers[1].lines[0].points[0], v(111.0, 100.0));
    }

    #[test]
    fn reverse_keeps_a_closed_start() {
        let mut sq = Polyline::closed(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)]);
        reverse(&mut sq);
        assert_eq!(sq.points, vec![v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0)]);
    }

    #[test]
    fn split_square_and_stray_segments_hand_checked() {
        // A 10 mm square at (10,10) split into two runs, plus a dash at
        // (0,1)-(0,2). Best: dash from home (1 up), square entered at (10,10).
        let lines = vec![
            Polyline::open(vec![v(20.0, 10.0), v(20.0, 20.0), v(10.0, 20.0)]),
            Polyline::open(vec![v(0.0, 2.0), v(0.0, 1.0)]),
            Polyline::open(vec![v(10.0, 20.0), v(10.0, 10.0), v(20.0, 10.0)]),
        ];
        let o = optimize(lines, &OptimizeOptions::default());
        assert_eq!(o.lines.len(), 2);
        assert_eq!(o.lines[0], Polyline::open(vec![v(0.0, 1.0), v(0.0, 2.0)]));
        assert!(o.lines[1].closed);
        assert_eq!(o.lines[1].points[0], v(10.0, 10.0));
        let up = 1.0 + v(0.0, 2.0).distance(v(10.0, 10.0)) + v(10.0, 10.0).length();
        assert!((o.after.pen_up - up).abs() < 1e-9, "{}", o.after);
        assert_eq!(o.after.lifts, 2);
        assert_eq!(o.before.lifts, 3);
    }

    #[test]
    fn sheet_layers_stay_separate_and_in_order() {
        let paper = crate::page::Paper {
            name: "a4".into(),
            width: 297.0,
            height: 210.0,
        };
        let a = Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.0)]);
        let b = Polyline::open(vec![v(1.0, 0.0), v(2.0, 0.0)]);
        let sheet = Sheet {
            paper,
            layers: vec![
                Layer::new("one", vec![a.clone()]),
                Layer::new("two", vec![b.clone()]),
            ],
        };
        let (out, stats) = optimize_sheet(&sheet, &OptimizeOptions::default());
        // Touching lines in different layers are not joined.
        assert_eq!(out.layers[0].lines, vec![a]);
        assert_eq!(out.layers[0].name, "one");
        assert_eq!(out.layers[1].name, "two");
        assert_eq!(out.layers[1].lines.len(), 1);
        assert_eq!(stats.len(), 2);
        assert_eq!(stats[1].name, "two");
    }
}
