//! The joint tree: checking that the joints connect all ellipsoids into one
//! tree, and the partition of the tree at a joint that `bend` needs.
//!
//! The tree is rooted at the first ellipsoid. Each joint has a *parent* end
//! (nearer the root) and a *child* end. Ellipsoids are numbered in depth-first
//! preorder, so the subtree below a joint's child end is one contiguous
//! interval `[enter, leave)` of preorder numbers, and removing a joint splits
//! the figure into that subtree and its complement.

use std::collections::VecDeque;

use crate::deck::Deck;

use super::error::{CardRef, FigureError};

/// The rooted joint tree of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTree {
    /// For each joint, its end farther from the root.
    child: Vec<usize>,
    /// For each ellipsoid, its preorder number.
    enter: Vec<usize>,
    /// For each ellipsoid, one past the last preorder number of its subtree.
    leave: Vec<usize>,
    /// Ellipsoids in breadth-first order from the root, with the joint that
    /// reached each (`None` for the root).
    bfs: Vec<(usize, Option<usize>)>,
}

/// Which side of a joint moves in a `bend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Side {
    /// The interval of preorder numbers of the subtree below the joint.
    enter: usize,
    leave: usize,
    /// `true`: the subtree moves; `false`: everything outside it moves.
    inside: bool,
}

impl JointTree {
    /// Checks the deck's joints and builds the tree. Loops are reported first
    /// (the first joint, in definition order, that closes one), then the
    /// first ellipsoid no joint reaches.
    pub fn new(deck: &Deck) -> Result<Self, FigureError> {
        let n = deck.ellipsoids.len();
        let ell = |i: usize| CardRef {
            name: deck.ellipsoids[i].name.clone(),
            span: deck.ellipsoids[i].span.clone(),
        };
        let jnt = |k: usize| CardRef {
            name: deck.joints[k].name.clone(),
            span: deck.joints[k].span.clone(),
        };
        // Adjacency of the joints accepted so far: (joint, other ellipsoid).
        let mut adjacent: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        let mut component: Vec<usize> = (0..n).collect();
        for (k, joint) in deck.joints.iter().enumerate() {
            let [a, b] = joint.ellipsoids;
            for index in [a, b] {
                if index >= n {
                    return Err(FigureError::NoSuchEllipsoid {
                        joint: jnt(k),
                        index,
                        count: n,
                    });
                }
            }
            if a == b {
                return Err(FigureError::SelfJoint {
                    joint: jnt(k),
                    ellipsoid: ell(a),
                });
            }
            let (ra, rb) = (find(&mut component, a), find(&mut component, b));
            if ra == rb {
                let path = path_between(&adjacent, a, b).into_iter().map(jnt).collect();
                return Err(FigureError::Loop {
                    joint: jnt(k),
                    ends: Box::new([ell(a), ell(b)]),
                    path,
                });
            }
            component[ra] = rb;
            adjacent[a].push((k, b));
            adjacent[b].push((k, a));
        }

        // Breadth-first from the root for placing; depth-first for intervals.
        let mut bfs = Vec::with_capacity(n);
        let mut child = vec![usize::MAX; deck.joints.len()];
        let mut seen = vec![false; n];
        if n > 0 {
            let mut queue = VecDeque::from([(0usize, None)]);
            seen[0] = true;
            while let Some((e, via)) = queue.pop_front() {
                bfs.push((e, via));
                for &(k, other) in &adjacent[e] {
                    if !seen[other] {
                        seen[other] = true;
                        child[k] = other;
                        queue.push_back((other, Some(k)));
                    }
                }
            }
        }
        let unreached: Vec<usize> = (0..n).filter(|&i| !seen[i]).collect();
        if let Some((&first, rest)) = unreached.split_first() {
            return Err(FigureError::Unreached {
                ellipsoid: ell(first),
                first: ell(0),
                others: rest.iter().map(|&i| ell(i)).collect(),
            });
        }

        let mut enter = vec![0; n];
        let mut leave = vec![0; n];
        if n > 0 {
            let mut clock = 0;
            // (ellipsoid, parent joint, next adjacency position)
            let mut stack: Vec<(usize, Option<usize>, usize)> = vec![(0, None, 0)];
            enter[0] = clock;
            clock += 1;
            while let Some(top) = stack.last_mut() {
                let (e, via, pos) = *top;
                if let Some(&(k, other)) = adjacent[e].get(pos) {
                    top.2 += 1;
                    if Some(k) != via {
                        enter[other] = clock;
                        clock += 1;
                        stack.push((other, Some(k), 0));
                    }
                } else {
                    leave[e] = clock;
                    stack.pop();
                }
            }
        }
        Ok(JointTree {
            child,
            enter,
            leave,
            bfs,
        })
    }

    /// Ellipsoids in breadth-first order from the first, each with the joint
    /// through which it was reached (`None` for the first ellipsoid).
    pub fn breadth_first(&self) -> &[(usize, Option<usize>)] {
        &self.bfs
    }

    /// The side of `joint` that does NOT contain `still` (which must be one of
    /// the joint's two ellipsoids, `ends`).
    pub(crate) fn moving_side(&self, joint: usize, ends: [usize; 2], still: usize) -> Side {
        let child = self.child[joint];
        let parent = if ends[0] == child { ends[1] } else { ends[0] };
        debug_assert!(still == child || still == parent);
        Side {
            enter: self.enter[child],
            leave: self.leave[child],
            inside: still == parent,
        }
    }

    /// Whether ellipsoid `e` is on `side`.
    pub(crate) fn on_side(&self, side: Side, e: usize) -> bool {
        let within = (side.enter..side.leave).contains(&self.enter[e]);
        within == side.inside
    }

    /// Whether joint `k` lies wholly on `side` (both its ends do). The joint
    /// that defines the side lies on neither.
    pub(crate) fn joint_on_side(&self, side: Side, k: usize, ends: [usize; 2]) -> bool {
        debug_assert!(k < self.child.len());
        self.on_side(side, ends[0]) && self.on_side(side, ends[1])
    }
}

/// Union-find root, with path halving.
fn find(component: &mut [usize], mut i: usize) -> usize {
    while component[i] != i {
        component[i] = component[component[i]];
        i = component[i];
    }
    i
}

/// The joints on the path from `a` to `b` through `adjacent` (which must
/// connect them), in order from `a`.
fn path_between(adjacent: &[Vec<(usize, usize)>], a: usize, b: usize) -> Vec<usize> {
    let mut came: Vec<Option<(usize, usize)>> = vec![None; adjacent.len()];
    let mut seen = vec![false; adjacent.len()];
    let mut queue = VecDeque::from([a]);
    seen[a] = true;
    while let Some(e) = queue.pop_front() {
        if e == b {
            break;
        }
        for &(k, other) in &adjacent[e] {
            if !seen[other] {
                seen[other] = true;
                came[other] = Some((k, e));
                queue.push_back(other);
            }
        }
    }
    let mut path = Vec::new();
    let mut at = b;
    while let Some((k, from)) = came[at] {
        path.push(k);
        at = from;
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::DVec3;

    use super::*;
    use crate::deck::{EllipsoidCard, JointCard, Span};

    fn span(line: u32) -> Span {
        Span {
            file: Arc::from("t.deck"),
            line,
            col: 1,
        }
    }

    /// `n` ellipsoids; joint k connects `pairs[k]`.
    fn deck(n: usize, pairs: &[(usize, usize)]) -> Deck {
        Deck {
            ellipsoids: (0..n)
                .map(|i| EllipsoidCard {
                    name: format!("e{i}"),
                    axes: DVec3::ONE,
                    span: span(i as u32 + 1),
                })
                .collect(),
            joints: pairs
                .iter()
                .enumerate()
                .map(|(k, &(a, b))| JointCard {
                    name: format!("j{k}"),
                    ellipsoids: [a, b],
                    offsets: [DVec3::NEG_Y, DVec3::Y],
                    span: span((n + k) as u32 + 1),
                })
                .collect(),
            actions: Vec::new(),
        }
    }

    fn moving(t: &JointTree, d: &Deck, joint: usize, still: usize) -> Vec<usize> {
        let side = t.moving_side(joint, d.joints[joint].ellipsoids, still);
        (0..d.ellipsoids.len())
            .filter(|&e| t.on_side(side, e))
            .collect()
    }

    #[test]
    fn a_long_chain_needs_no_deep_recursion() {
        let n = 200_000;
        let pairs: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        let d = deck(n, &pairs);
        let t = JointTree::new(&d).unwrap();
        // Removing joint k (between k and k+1) keeping k: k+1.. move.
        let m = moving(&t, &d, 1000, 1000);
        assert_eq!(m.len(), n - 1001);
        assert_eq!(m[0], 1001);
        let m = moving(&t, &d, 1000, 1001);
        assert_eq!(m, (0..=1000).collect::<Vec<_>>());
        assert_eq!(t.breadth_first().len(), n);
    }

    #[test]
    fn a_star_and_joints_named_child_first() {
        // centre 2; joints name the leaf first for 0 and 3.
        let d = deck(4, &[(1, 2), (2, 0), (3, 2)]);
        let t = JointTree::new(&d).unwrap();
        assert_eq!(moving(&t, &d, 0, 2), vec![1]);
        assert_eq!(moving(&t, &d, 0, 1), vec![0, 2, 3]);
        assert_eq!(moving(&t, &d, 1, 2), vec![0]);
        assert_eq!(moving(&t, &d, 1, 0), vec![1, 2, 3]);
        assert_eq!(moving(&t, &d, 2, 3), vec![0, 1, 2]);
        let side = t.moving_side(1, [2, 0], 0);
        // Joints 0 and 2 lie wholly on the side with 1, 2, 3; joint 1 on neither.
        assert!(t.joint_on_side(side, 0, [1, 2]));
        assert!(t.joint_on_side(side, 2, [3, 2]));
        assert!(!t.joint_on_side(side, 1, [2, 0]));
    }

    #[test]
    fn out_of_range_ellipsoid_is_an_error() {
        let d = deck(2, &[(0, 5)]);
        let err = JointTree::new(&d).unwrap_err();
        assert!(matches!(err, FigureError::NoSuchEllipsoid { index: 5, .. }));
        assert!(err.to_string().starts_with("t.deck:3:1: error: joint `j0`"));
    }
}
