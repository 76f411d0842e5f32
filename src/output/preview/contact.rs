//! Choosing the grid of a contact sheet: all frames on one sheet, as large
//! as the paper allows.

use crate::geom::Rect;
use crate::page::Tile;

/// A near-square `COLSxROWS` grid with room for `n` frames: `⌈√n⌉` columns
/// and as few rows as hold the rest.
pub fn contact_tile(n: usize) -> Tile {
    let n = n.max(1);
    let mut cols = 1;
    while cols * cols < n {
        cols += 1;
    }
    Tile {
        cols,
        rows: n.div_ceil(cols),
    }
}

/// The scale at which a drawing `size` (any units) fits a cell of `cell` mm.
fn fit_scale(size: (f64, f64), cell: (f64, f64)) -> f64 {
    let sx = if size.0 > 0.0 {
        cell.0 / size.0
    } else {
        f64::INFINITY
    };
    let sy = if size.1 > 0.0 {
        cell.1 / size.1
    } else {
        f64::INFINITY
    };
    sx.min(sy)
}

/// The grid that holds `n` frames on one sheet and draws them largest: every
/// frame is fitted to `bounds` (the union of all frames on the picture
/// plane), the cells fill `area` with `gap` mm between them. Among equally
/// good grids the one with fewest empty cells, then the squarest, wins.
/// Without bounds (nothing drawn), the near-square [`contact_tile`].
pub fn best_tile(n: usize, bounds: Option<Rect>, area: Rect, gap: f64) -> Tile {
    let n = n.max(1);
    let Some(b) = bounds else {
        return contact_tile(n);
    };
    let size = (b.size().x, b.size().y);
    if !(size.0 > 0.0 || size.1 > 0.0) {
        return contact_tile(n);
    }
    let avail = area.size();
    let mut best: Option<(f64, usize, usize, Tile)> = None;
    for cols in 1..=n {
        let rows = n.div_ceil(cols);
        let cell = (
            (avail.x - gap * (cols as f64 - 1.0)) / cols as f64,
            (avail.y - gap * (rows as f64 - 1.0)) / rows as f64,
        );
        if !(cell.0 > 0.0 && cell.1 > 0.0) {
            continue;
        }
        let scale = fit_scale(size, cell);
        let empty = cols * rows - n;
        let skew = cols.abs_diff(rows);
        let better = match &best {
            None => true,
            // Scales within 0.1 % count as equal.
            Some((s, e, k, _)) => {
                scale > s * 1.001 || (scale >= s * 0.999 && (empty, skew) < (*e, *k))
            }
        };
        if better {
            best = Some((scale, empty, skew, Tile { cols, rows }));
        }
    }
    best.map_or_else(|| contact_tile(n), |(_, _, _, t)| t)
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;

    fn t(cols: usize, rows: usize) -> Tile {
        Tile { cols, rows }
    }

    #[test]
    fn contact_tiles_are_near_square() {
        assert_eq!(contact_tile(0), t(1, 1));
        assert_eq!(contact_tile(1), t(1, 1));
        assert_eq!(contact_tile(2), t(2, 1));
        assert_eq!(contact_tile(4), t(2, 2));
        assert_eq!(contact_tile(5), t(3, 2));
        assert_eq!(contact_tile(12), t(4, 3));
        assert_eq!(contact_tile(16), t(4, 4));
        assert_eq!(contact_tile(17), t(5, 4));
    }

    fn area(w: f64, h: f64) -> Rect {
        Rect::new(DVec2::ZERO, DVec2::new(w, h))
    }

    #[test]
    fn square_frames_on_square_paper_tile_square() {
        let square = Some(area(1.0, 1.0));
        assert_eq!(best_tile(16, square, area(100.0, 100.0), 0.0), t(4, 4));
        assert_eq!(best_tile(9, square, area(100.0, 100.0), 0.0), t(3, 3));
        assert_eq!(best_tile(1, square, area(100.0, 100.0), 0.0), t(1, 1));
    }

    /// Frames 6 × 2 (three times as wide as tall), 12 of them on a 180 × 270
    /// area; the scale is min(cell width / 6, cell height / 2). By hand:
    /// 1 column: cells 180 × 22.5 → min(30, 11.25) = 11.25; 2 columns:
    /// 90 × 45 → min(15, 22.5) = 15; 3: 60 × 67.5 → 10; 4: 45 × 90 → 7.5.
    /// Two columns, six rows wins.
    #[test]
    fn wide_frames_on_tall_paper_take_few_columns() {
        let wide = Some(Rect::new(DVec2::new(-3.0, 0.0), DVec2::new(3.0, 2.0)));
        assert_eq!(best_tile(12, wide, area(180.0, 270.0), 0.0), t(2, 6));
        // The near-square grid would be 4 × 3.
        assert_eq!(contact_tile(12), t(4, 3));
    }

    #[test]
    fn gaps_count_and_degenerate_input_falls_back() {
        // Two square frames in 100 × 45 with a 10 mm gap: side by side the
        // cells are 45 × 45 (scale 45), stacked 100 × 17.5 (17.5).
        let square = Some(area(1.0, 1.0));
        assert_eq!(best_tile(2, square, area(100.0, 45.0), 10.0), t(2, 1));
        assert_eq!(best_tile(5, None, area(100.0, 100.0), 0.0), contact_tile(5));
        let point = Some(Rect::new(DVec2::ONE, DVec2::ONE));
        assert_eq!(
            best_tile(5, point, area(100.0, 100.0), 0.0),
            contact_tile(5)
        );
        // A gap that leaves no room at all.
        assert_eq!(
            best_tile(3, square, area(10.0, 10.0), 50.0),
            contact_tile(3)
        );
    }
}
