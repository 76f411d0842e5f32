//! Nearest-word suggestions for unknown keywords and names (deck cards,
//! ellipsoids and joints, device profiles).

/// Words longer than this (in characters) are only compared for a
/// case-insensitive exact match, never by edit distance, so that a very long
/// word cannot make a suggestion quadratic in the line length.
const MAX_COMPARED_LEN: usize = 64;

/// Optimal-string-alignment distance between `a` and `b`, in characters:
/// the number of single-character insertions, deletions, substitutions and
/// swaps of two adjacent characters that turn one into the other.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let n = b.len();
    let mut before_prev = vec![0; n + 1];
    let mut prev: Vec<usize> = (0..=n).collect();
    let mut cur = vec![0; n + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=n {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(before_prev[j - 2] + 1);
            }
            cur[j] = best;
        }
        std::mem::swap(&mut before_prev, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[n]
}

/// The candidate nearest to `word`, with its distance: a case-insensitive
/// exact match first (distance 0), otherwise the smallest edit distance
/// between the lower-cased words; ties go to the earlier candidate.
pub(crate) fn nearest<'c, I>(word: &str, candidates: I) -> Option<(&'c str, usize)>
where
    I: IntoIterator<Item = &'c str> + Clone,
{
    let lower = word.to_lowercase();
    if let Some(exact) = candidates
        .clone()
        .into_iter()
        .find(|c| c.to_lowercase() == lower)
    {
        return Some((exact, 0));
    }
    if lower.chars().count() > MAX_COMPARED_LEN {
        return None;
    }
    let mut best: Option<(&'c str, usize)> = None;
    for candidate in candidates {
        if candidate.chars().count() > MAX_COMPARED_LEN {
            continue;
        }
        let d = edit_distance(&lower, &candidate.to_lowercase());
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((candidate, d));
        }
    }
    best
}

/// Whether a suggestion at distance `distance` from a word of `len`
/// characters is close enough to be a likely typo.
pub(crate) fn is_close(distance: usize, len: usize) -> bool {
    distance <= (len / 2).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_by_hand() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("", "ab"), 2);
        assert_eq!(edit_distance("draw", "draw"), 0);
        // one swap of adjacent letters
        assert_eq!(edit_distance("drwa", "draw"), 1);
        // substitution
        assert_eq!(edit_distance("shin", "chin"), 1);
        // kitten -> sitting: 2 substitutions and 1 insertion
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        // non-ASCII counts characters, not bytes
        assert_eq!(edit_distance("épaule", "epaule"), 1);
        // device names
        assert_eq!(edit_distance("hp7475", "hp7475a"), 1);
        assert_eq!(edit_distance("hp7457a", "hp7475a"), 1);
    }

    #[test]
    fn case_insensitive_match_wins_over_a_closer_spelling() {
        let names = ["thigx", "Thigh"];
        assert_eq!(nearest("thigh", names.iter().copied()), Some(("Thigh", 0)));
    }

    #[test]
    fn nearest_by_distance_then_first() {
        let names = ["head", "thigh", "shin", "chin"];
        assert_eq!(nearest("thihg", names.iter().copied()), Some(("thigh", 1)));
        // "xhin" is 1 from both "shin" and "chin": the first defined wins.
        assert_eq!(nearest("xhin", names.iter().copied()), Some(("shin", 1)));
        assert_eq!(nearest("x", std::iter::empty::<&str>()), None);
    }

    #[test]
    fn very_long_words_are_not_compared() {
        let long = "a".repeat(1000);
        let names = ["aaa"];
        assert_eq!(nearest(&long, names.iter().copied()), None);
    }
}
