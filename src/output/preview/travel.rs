//! Pen-up travel: where the pen moves without drawing, and the order in
//! which the polylines are drawn.
//!
//! A plotter starts at its home, the paper's lower-left corner (page mm,
//! y up), goes pen up to the start of the first polyline, draws it, goes pen
//! up from its end to the start of the next, and so on. Polylines with fewer
//! than two points draw nothing (the SVG writer skips them too) and are
//! passed over.

use glam::DVec2;

use super::glyphs;
use crate::geom::Polyline;

/// One pen-up move, in page mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Where the pen lifts.
    pub from: DVec2,
    /// Where it comes down.
    pub to: DVec2,
}

impl Move {
    /// The straight-line length of the move.
    pub fn length(&self) -> f64 {
        self.from.distance(self.to)
    }
}

/// The first and last point the pen visits on a polyline (for a closed one,
/// both are its first point), or `None` when it draws nothing.
pub fn ends(line: &Polyline) -> Option<(DVec2, DVec2)> {
    if line.points.len() < 2 {
        return None;
    }
    let first = line.points[0];
    let last = if line.closed {
        first
    } else {
        line.points[line.points.len() - 1]
    };
    Some((first, last))
}

/// The pen-up moves for drawing `lines` in order from `home`: one move to
/// the start of every polyline that draws something (a move of length zero
/// where one polyline starts where the last ended).
pub fn pen_up_moves<'a>(lines: impl IntoIterator<Item = &'a Polyline>, home: DVec2) -> Vec<Move> {
    let mut at = home;
    let mut moves = Vec::new();
    for (start, end) in lines.into_iter().filter_map(ends) {
        moves.push(Move {
            from: at,
            to: start,
        });
        at = end;
    }
    moves
}

/// The total pen-up distance of `moves`.
pub fn total_length(moves: &[Move]) -> f64 {
    moves.iter().map(Move::length).sum()
}

/// The overlay that shows the travel of `lines`: the moves themselves (to be
/// drawn dashed) and the drawing order, each polyline's 1-based number in
/// seven-segment digits `digit_height` tall just above and to the right of
/// where it starts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TravelOverlay {
    /// The pen-up moves as two-point polylines (zero-length moves left out).
    pub moves: Vec<Polyline>,
    /// The order numbers as strokes.
    pub numbers: Vec<Polyline>,
    /// The total pen-up distance, mm.
    pub length: f64,
}

impl TravelOverlay {
    /// The overlay for drawing `lines` in order from `home`.
    pub fn new<'a>(
        lines: impl IntoIterator<Item = &'a Polyline>,
        home: DVec2,
        digit_height: f64,
    ) -> Self {
        let moves = pen_up_moves(lines, home);
        let starts: Vec<DVec2> = moves.iter().map(|m| m.to).collect();
        Self::from_moves(&moves, &starts, digit_height)
    }

    /// The overlay for moves already known (a simulated plotter's, say),
    /// numbering the polylines that start at `starts`, in order.
    pub fn from_moves(moves: &[Move], starts: &[DVec2], digit_height: f64) -> Self {
        let offset = DVec2::splat(digit_height * 0.25);
        let numbers = starts
            .iter()
            .enumerate()
            .flat_map(|(i, &p)| glyphs::text(&(i + 1).to_string(), p + offset, digit_height))
            .collect();
        Self {
            length: total_length(moves),
            moves: moves
                .iter()
                .filter(|m| m.length() > 0.0)
                .map(|m| Polyline::open(vec![m.from, m.to]))
                .collect(),
            numbers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;

    #[test]
    fn moves_go_from_home_then_end_to_start() {
        let lines = [
            Polyline::open(vec![v(10.0, 0.0), v(10.0, 20.0)]),
            Polyline::closed(vec![v(30.0, 20.0), v(40.0, 20.0), v(40.0, 30.0)]),
            Polyline::open(vec![v(5.0, 5.0)]), // draws nothing: skipped
            Polyline::open(vec![v(30.0, 20.0), v(0.0, 0.0)]),
        ];
        let moves = pen_up_moves(&lines, DVec2::ZERO);
        assert_eq!(
            moves,
            vec![
                Move {
                    from: v(0.0, 0.0),
                    to: v(10.0, 0.0)
                },
                Move {
                    from: v(10.0, 20.0),
                    to: v(30.0, 20.0)
                },
                // The closed triangle ends where it began.
                Move {
                    from: v(30.0, 20.0),
                    to: v(30.0, 20.0)
                },
            ]
        );
        // 10 + 20 + 0 by hand.
        assert!((total_length(&moves) - 30.0).abs() < 1e-12);
        let overlay = TravelOverlay::new(&lines, DVec2::ZERO, 2.0);
        assert_eq!(overlay.moves.len(), 2, "the zero-length move is not drawn");
        // "1" (2 strokes), "2" (5 strokes), "3" (5 strokes).
        assert_eq!(overlay.numbers.len(), 12);
        assert!((overlay.length - 30.0).abs() < 1e-12);
    }

    #[test]
    fn nothing_drawn_means_no_travel() {
        assert!(pen_up_moves(&[Polyline::default()], v(1.0, 1.0)).is_empty());
        let overlay = TravelOverlay::new(&[], DVec2::ZERO, 2.0);
        assert!(overlay.moves.is_empty() && overlay.numbers.is_empty());
        assert_eq!(overlay.length, 0.0);
    }
}
