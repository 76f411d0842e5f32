//! Cutting a closed outline's visibility flags into maximal visible runs.

/// A maximal stretch of consecutive visible points of a closed outline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stretch {
    /// Every point is visible: one closed run.
    Whole,
    /// `len` points from index `start`, wrapping past the end of the
    /// outline back to index 0 when needed (a stretch through the start
    /// point is one stretch, not two).
    Open {
        /// The first visible point.
        start: usize,
        /// How many points (at least 1).
        len: usize,
    },
}

/// The maximal visible stretches of a closed outline whose points have the
/// visibility `visible`, in order of their start index after the first
/// hidden point.
pub fn stretches(visible: &[bool]) -> Vec<Stretch> {
    let n = visible.len();
    let Some(first_hidden) = visible.iter().position(|v| !v) else {
        return if n == 0 {
            Vec::new()
        } else {
            vec![Stretch::Whole]
        };
    };
    let mut out = Vec::new();
    let mut current: Option<(usize, usize)> = None;
    // Walk once round, starting just after a hidden point, so that no
    // stretch is split by the wrap-around.
    for k in 1..=n {
        let i = (first_hidden + k) % n;
        if visible[i] {
            match &mut current {
                Some((_, len)) => *len += 1,
                None => current = Some((i, 1)),
            }
        } else if let Some((start, len)) = current.take() {
            out.push(Stretch::Open { start, len });
        }
    }
    if let Some((start, len)) = current {
        out.push(Stretch::Open { start, len });
    }
    out
}

/// The indices of a stretch's points in order.
pub fn indices(stretch: Stretch, n: usize) -> impl Iterator<Item = usize> {
    let (start, len) = match stretch {
        Stretch::Whole => (0, n),
        Stretch::Open { start, len } => (start, len),
    };
    (0..len).map(move |k| (start + k) % n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flags(s: &str) -> Vec<bool> {
        s.chars().map(|c| c == '#').collect()
    }

    #[test]
    fn whole_and_nothing() {
        assert_eq!(stretches(&flags("####")), vec![Stretch::Whole]);
        assert_eq!(stretches(&flags("....")), vec![]);
        assert_eq!(stretches(&[]), vec![]);
    }

    #[test]
    fn stretch_through_the_start_is_joined() {
        // Indices 6, 7, 0, 1 form one stretch; 3..=4 another.
        let s = stretches(&flags("##.##.##"));
        assert_eq!(
            s,
            vec![
                Stretch::Open { start: 3, len: 2 },
                Stretch::Open { start: 6, len: 4 },
            ]
        );
        let idx: Vec<usize> = indices(s[1], 8).collect();
        assert_eq!(idx, vec![6, 7, 0, 1]);
    }

    #[test]
    fn single_points_are_stretches() {
        assert_eq!(
            stretches(&flags(".#..")),
            vec![Stretch::Open { start: 1, len: 1 }]
        );
    }
}
