//! A static 2-d tree over keyed points, with deletion.
//!
//! Built once by median splits; deleting a key only marks it dead and
//! decrements the live counts on the path to the root, so empty subtrees are
//! skipped by later queries. Queries break ties by key: the answer to
//! [`KdTree::nearest`] is the live point with the smallest
//! `(squared distance, key)`, which makes every caller reproducible.

use glam::DVec2;

/// Points per leaf.
const LEAF: usize = 8;
/// Marks a node without children.
const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Node {
    lo: u32,
    hi: u32,
    left: u32,
    right: u32,
    parent: u32,
    live: u32,
    min: DVec2,
    max: DVec2,
}

impl Node {
    /// Squared distance from `p` to this node's box (0 inside).
    #[inline]
    fn box_d2(&self, p: DVec2) -> f64 {
        let d = (self.min - p).max(p - self.max).max(DVec2::ZERO);
        d.length_squared()
    }
}

/// A 2-d tree over points with `u32` keys `0..n`.
#[derive(Debug, Clone)]
pub struct KdTree {
    pts: Vec<DVec2>,
    keys: Vec<u32>,
    /// Leaf node holding each key.
    leaf_of: Vec<u32>,
    /// Slot (index into `pts`/`keys`) of each key.
    slot_of: Vec<u32>,
    /// Live flag per slot (so that a leaf's flags sit together).
    alive: Vec<bool>,
    nodes: Vec<Node>,
    live: usize,
}

impl KdTree {
    /// Builds a tree over `points`; point `i` gets key `i`.
    pub fn new(points: &[DVec2]) -> Self {
        let n = points.len();
        let mut items: Vec<(DVec2, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, i as u32))
            .collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF + 2);
        if n > 0 {
            build(&mut items, 0, NONE, &mut nodes);
        }
        let mut leaf_of = vec![0u32; n];
        for (id, node) in nodes.iter().enumerate() {
            if node.left == NONE {
                for &(_, k) in &items[node.lo as usize..node.hi as usize] {
                    leaf_of[k as usize] = id as u32;
                }
            }
        }
        let mut slot_of = vec![0u32; n];
        for (slot, &(_, k)) in items.iter().enumerate() {
            slot_of[k as usize] = slot as u32;
        }
        Self {
            pts: items.iter().map(|&(p, _)| p).collect(),
            keys: items.iter().map(|&(_, k)| k).collect(),
            leaf_of,
            slot_of,
            alive: vec![true; n],
            nodes,
            live: n,
        }
    }

    /// How many keys are still live.
    #[cfg(test)] // a reference for the tests
    pub fn live(&self) -> usize {
        self.live
    }

    /// Marks `key` dead; does nothing if it already is.
    pub fn remove(&mut self, key: u32) {
        let k = key as usize;
        if k >= self.alive.len() || !self.alive[self.slot_of[k] as usize] {
            return;
        }
        self.alive[self.slot_of[k] as usize] = false;
        self.live -= 1;
        let mut node = self.leaf_of[k];
        while node != NONE {
            let n = &mut self.nodes[node as usize];
            n.live -= 1;
            node = n.parent;
        }
    }

    /// Push the children `l` and `r` of an inner node, the farther from `p`
    /// first, so the nearer is searched first.
    #[inline]
    fn push_children(&self, stack: &mut Vec<u32>, l: u32, r: u32, p: DVec2) {
        let dl = self.nodes[l as usize].box_d2(p);
        let dr = self.nodes[r as usize].box_d2(p);
        if dl <= dr {
            stack.push(r);
            stack.push(l);
        } else {
            stack.push(l);
            stack.push(r);
        }
    }

    /// The live point nearest to `p` as `(squared distance, key)`, ties
    /// going to the smaller key; `None` when nothing (finite) is live.
    pub fn nearest(&self, p: DVec2) -> Option<(f64, u32)> {
        self.nearest_within(p, f64::INFINITY)
    }

    /// Like [`KdTree::nearest`], but only among points whose squared
    /// distance is at most `r2` (faster when `r2` is small).
    pub fn nearest_within(&self, p: DVec2, r2: f64) -> Option<(f64, u32)> {
        if self.live == 0 {
            return None;
        }
        let mut best = (r2, u32::MAX);
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            if node.live == 0 || node.box_d2(p) > best.0 {
                continue;
            }
            if node.left == NONE {
                for s in node.lo as usize..node.hi as usize {
                    if !self.alive[s] {
                        continue;
                    }
                    let key = self.keys[s];
                    let d2 = (self.pts[s] - p).length_squared();
                    if d2 < best.0 || (d2 == best.0 && key < best.1) {
                        best = (d2, key);
                    }
                }
            } else {
                self.push_children(&mut stack, node.left, node.right, p);
            }
        }
        // Only non-finite points are left: treat them as absent.
        (best.1 != u32::MAX).then_some(best)
    }

    /// The `k` points nearest to `p`, dead or alive, as `(squared distance,
    /// key)` sorted ascending (ties by key), skipping keys for which `skip`
    /// returns true.
    pub fn k_nearest(&self, p: DVec2, k: usize, skip: impl Fn(u32) -> bool) -> Vec<(f64, u32)> {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        if k == 0 || self.nodes.is_empty() {
            return best;
        }
        let worst = |best: &Vec<(f64, u32)>| {
            if best.len() < k {
                f64::INFINITY
            } else {
                best[best.len() - 1].0
            }
        };
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            if node.box_d2(p) > worst(&best) {
                continue;
            }
            if node.left == NONE {
                for s in node.lo as usize..node.hi as usize {
                    let key = self.keys[s];
                    if skip(key) {
                        continue;
                    }
                    let d2 = (self.pts[s] - p).length_squared();
                    let cand = (d2, key);
                    if best.len() == k && !less(cand, best[k - 1]) {
                        continue;
                    }
                    let at = best.partition_point(|&b| less(b, cand));
                    best.insert(at, cand);
                    best.truncate(k);
                }
            } else {
                self.push_children(&mut stack, node.left, node.right, p);
            }
        }
        best
    }
}

#[inline]
fn less(a: (f64, u32), b: (f64, u32)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// Builds the subtree over `items[..]` (which sit at `offset..` in the
/// final array) and returns its node id.
fn build(items: &mut [(DVec2, u32)], offset: usize, parent: u32, nodes: &mut Vec<Node>) -> u32 {
    let (min, max) = items.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &(p, _)| (lo.min(p), hi.max(p)),
    );
    let id = nodes.len() as u32;
    nodes.push(Node {
        lo: offset as u32,
        hi: (offset + items.len()) as u32,
        left: NONE,
        right: NONE,
        parent,
        live: items.len() as u32,
        min,
        max,
    });
    if items.len() > LEAF {
        let ext = max - min;
        let axis = usize::from(ext.y > ext.x);
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        let (left, right) = items.split_at_mut(mid);
        let l = build(left, offset, id, nodes);
        let r = build(right, offset + mid, id, nodes);
        nodes[id as usize].left = l;
        nodes[id as usize].right = r;
    }
    id
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice() -> Vec<DVec2> {
        (0..400)
            .map(|i| DVec2::new((i % 20) as f64, (i / 20) as f64 * 0.5))
            .collect()
    }

    fn brute(points: &[DVec2], alive: &[bool], p: DVec2) -> Option<(f64, u32)> {
        points
            .iter()
            .enumerate()
            .filter(|&(i, _)| alive[i])
            .map(|(i, q)| ((*q - p).length_squared(), i as u32))
            .reduce(|a, b| if less(b, a) { b } else { a })
    }

    #[test]
    fn nearest_matches_brute_force_with_ties_and_removals() {
        let pts = lattice();
        let mut tree = KdTree::new(&pts);
        let mut alive = vec![true; pts.len()];
        let probe = |i: usize| DVec2::new((i * 7 % 23) as f64 - 1.5, (i * 3 % 13) as f64 * 0.75);
        for step in 0..pts.len() {
            let p = probe(step);
            assert_eq!(tree.nearest(p), brute(&pts, &alive, p), "step {step}");
            let (_, k) = tree.nearest(p).unwrap();
            tree.remove(k);
            alive[k as usize] = false;
        }
        assert_eq!(tree.live(), 0);
        assert_eq!(tree.nearest(DVec2::ZERO), None);
    }

    #[test]
    fn nearest_within_respects_the_radius() {
        let pts = lattice();
        let tree = KdTree::new(&pts);
        // (4.2, 3.1): nearest lattice point is (4, 3) at d² = 0.05.
        assert_eq!(tree.nearest_within(DVec2::new(4.2, 3.1), 0.04), None);
        let (d2, k) = tree
            .nearest_within(DVec2::new(4.2, 3.1), 0.05 + 1e-12)
            .unwrap();
        assert_eq!(pts[k as usize], DVec2::new(4.0, 3.0));
        assert!((d2 - 0.05).abs() < 1e-12);
        // Exactly on the radius counts.
        assert_eq!(
            tree.nearest_within(DVec2::new(4.0, 3.5), 0.0).map(|x| x.0),
            Some(0.0)
        );
    }

    #[test]
    fn k_nearest_matches_sorted_brute_force() {
        let pts = lattice();
        let tree = KdTree::new(&pts);
        let p = DVec2::new(4.2, 3.1);
        let got = tree.k_nearest(p, 7, |k| k == 5);
        let mut all: Vec<(f64, u32)> = pts
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != 5)
            .map(|(i, q)| ((*q - p).length_squared(), i as u32))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        assert_eq!(got, all[..7].to_vec());
    }

    #[test]
    fn empty_tree_answers_nothing() {
        let tree = KdTree::new(&[]);
        assert_eq!(tree.nearest(DVec2::ZERO), None);
        assert!(tree.k_nearest(DVec2::ZERO, 3, |_| false).is_empty());
    }
}
