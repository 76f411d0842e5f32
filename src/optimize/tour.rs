//! The order being improved, as a cycle in an array: home and every
//! polyline are nodes with an entry and an exit point, and a node may be
//! drawn flipped. Reversing a stretch flips its nodes; an Or-opt move shifts
//! the nodes on the shorter side. Changes can be journalled and undone.

use glam::DVec2;

use super::index::KdTree;
use super::moves::MAX_RUN;

/// The cycle being improved. Node `m - 1` is home.
pub(super) struct Tour {
    pub(super) m: usize,
    /// Entry and exit point of each node when not flipped.
    pub(super) s: Vec<DVec2>,
    pub(super) e: Vec<DVec2>,
    pub(super) tour: Vec<u32>,
    pub(super) pos: Vec<u32>,
    pub(super) flip: Vec<bool>,
    /// `k` nearest end points of every end point `2·node + (0 = s, 1 = e)`.
    pub(super) neigh: Vec<u32>,
    pub(super) k: usize,
    pub(super) max_span: usize,
    /// When set, every change records here what it overwrites:
    /// `(position, node there, its flip)`, so it can be undone.
    pub(super) log: Option<Vec<(u32, u32, bool)>>,
}

impl Tour {
    pub(super) fn new(nodes: &[(DVec2, DVec2)], home: DVec2, k: usize, max_span: usize) -> Self {
        let m = nodes.len() + 1;
        let mut s: Vec<DVec2> = nodes.iter().map(|&(a, _)| a).collect();
        let mut e: Vec<DVec2> = nodes.iter().map(|&(_, b)| b).collect();
        s.push(home);
        e.push(home);
        let eps: Vec<DVec2> = (0..2 * m)
            .map(|i| if i % 2 == 0 { s[i / 2] } else { e[i / 2] })
            .collect();
        let tree = KdTree::new(&eps);
        let mut neigh = vec![u32::MAX; 2 * m * k];
        for (i, &p) in eps.iter().enumerate() {
            let node = (i / 2) as u32;
            let near = tree.k_nearest(p, k, |key| key / 2 == node);
            for (j, &(_, key)) in near.iter().enumerate() {
                neigh[i * k + j] = key;
            }
        }
        Self {
            m,
            s,
            e,
            tour: (0..m as u32).collect(),
            pos: (0..m as u32).collect(),
            flip: vec![false; m],
            neigh,
            k,
            max_span,
            log: None,
        }
    }

    #[inline]
    pub(super) fn succ(&self, a: u32) -> u32 {
        let p = self.pos[a as usize] as usize + 1;
        self.tour[if p == self.m { 0 } else { p }]
    }

    #[inline]
    pub(super) fn pred(&self, a: u32) -> u32 {
        let p = self.pos[a as usize] as usize;
        self.tour[if p == 0 { self.m - 1 } else { p - 1 }]
    }

    #[inline]
    pub(super) fn entry(&self, a: u32) -> DVec2 {
        let a = a as usize;
        if self.flip[a] { self.e[a] } else { self.s[a] }
    }

    #[inline]
    pub(super) fn exit(&self, a: u32) -> DVec2 {
        let a = a as usize;
        if self.flip[a] { self.s[a] } else { self.e[a] }
    }

    /// The end point id at a node's entry / exit.
    #[inline]
    pub(super) fn entry_ep(&self, a: u32) -> usize {
        2 * a as usize + usize::from(self.flip[a as usize])
    }

    #[inline]
    pub(super) fn exit_ep(&self, a: u32) -> usize {
        2 * a as usize + usize::from(!self.flip[a as usize])
    }

    /// Whether end point `ep` is currently its node's exit.
    #[inline]
    pub(super) fn is_exit(&self, ep: u32) -> bool {
        (ep % 2 == 1) != self.flip[(ep / 2) as usize]
    }

    #[inline]
    pub(super) fn point(&self, ep: u32) -> DVec2 {
        let n = (ep / 2) as usize;
        if ep.is_multiple_of(2) {
            self.s[n]
        } else {
            self.e[n]
        }
    }

    pub(super) fn neighbours(&self, ep: usize) -> impl Iterator<Item = u32> + '_ {
        self.neigh[ep * self.k..(ep + 1) * self.k]
            .iter()
            .copied()
            .take_while(|&c| c != u32::MAX)
    }

    /// Forward distance in positions from `a` to `b`.
    #[inline]
    pub(super) fn fwd(&self, a: u32, b: u32) -> usize {
        let (pa, pb) = (self.pos[a as usize] as usize, self.pos[b as usize] as usize);
        (pb + self.m - pa) % self.m
    }

    /// Reverses the forward path `from..=to` (or, equivalently for the
    /// cycle, everything else, whichever is shorter), flipping its nodes.
    pub(super) fn reverse_path(&mut self, from: u32, to: u32) {
        let m = self.m;
        let i = self.pos[from as usize] as usize;
        let j = self.pos[to as usize] as usize;
        let len = (j + m - i) % m + 1;
        if 2 * len > m {
            self.reverse_at((j + 1) % m, m - len);
        } else {
            self.reverse_at(i, len);
        }
    }

    /// Reverses the `len` positions from position `i` on (cyclically),
    /// flipping their nodes. Its own inverse.
    pub(super) fn reverse_at(&mut self, i: usize, len: usize) {
        self.journal(i, len);
        let m = self.m;
        let mut i = i;
        let mut j = (i + len + m - 1) % m;
        for _ in 0..len / 2 {
            let (a, b) = (self.tour[i], self.tour[j]);
            self.tour[i] = b;
            self.tour[j] = a;
            self.pos[b as usize] = i as u32;
            self.pos[a as usize] = j as u32;
            self.flip[a as usize] ^= true;
            self.flip[b as usize] ^= true;
            i = if i + 1 == m { 0 } else { i + 1 };
            j = if j == 0 { m - 1 } else { j - 1 };
        }
        if len % 2 == 1 {
            let mid = self.tour[i] as usize;
            self.flip[mid] ^= true;
        }
    }

    /// Records in the log (if on) the `count` positions from `start`.
    pub(super) fn journal(&mut self, start: usize, count: usize) {
        if let Some(log) = &mut self.log {
            for k in 0..count {
                let at = (start + k) % self.m;
                let node = self.tour[at];
                log.push((at as u32, node, self.flip[node as usize]));
            }
        }
    }

    /// Undoes everything recorded in `log`.
    pub(super) fn undo(&mut self, log: &[(u32, u32, bool)]) {
        for &(at, node, f) in log.iter().rev() {
            self.tour[at as usize] = node;
            self.pos[node as usize] = at;
            self.flip[node as usize] = f;
        }
    }

    /// Moves the run `s1..=s2` (at most [`MAX_RUN`] nodes) to between `p`
    /// and its successor (`p` outside the run and not its predecessor),
    /// shifting the nodes on the shorter side; `reversed` draws the run the
    /// other way round.
    pub(super) fn move_run(&mut self, s1: u32, s2: u32, p: u32, reversed: bool) {
        let m = self.m;
        let len = self.fwd(s1, s2) + 1;
        let mut run = [0u32; MAX_RUN];
        let i = self.pos[s1 as usize] as usize;
        let b = self.succ(s2);
        let ahead = self.fwd(b, p) + 1; // nodes b..=p
        let behind = m - len - ahead; // nodes succ(p)..=pred(s1)
        if ahead <= behind {
            self.journal(i, len + ahead);
        } else {
            self.journal(i + m - behind, behind + len);
        }
        for (k, r) in run.iter_mut().enumerate().take(len) {
            *r = self.tour[(i + k) % m];
        }
        if reversed {
            run[..len].reverse();
            for &r in &run[..len] {
                self.flip[r as usize] ^= true;
            }
        }
        let put = |t: &mut Self, at: usize, node: u32| {
            t.tour[at] = node;
            t.pos[node as usize] = at as u32;
        };
        if ahead <= behind {
            // Shift b..=p back by len, then the run after them.
            for k in 0..ahead {
                let node = self.tour[(i + len + k) % m];
                put(self, (i + k) % m, node);
            }
            for (k, &r) in run[..len].iter().enumerate() {
                put(self, (i + ahead + k) % m, r);
            }
        } else {
            // Shift succ(p)..=pred(s1) forward by len, the run before them.
            let start = (i + m - behind) % m;
            for k in (0..behind).rev() {
                let node = self.tour[(start + k) % m];
                put(self, (start + k + len) % m, node);
            }
            for (k, &r) in run[..len].iter().enumerate() {
                put(self, (start + k) % m, r);
            }
        }
    }

    /// The order from home, as `(node, flipped)`.
    pub(super) fn order(&self) -> Vec<(u32, bool)> {
        let home = (self.m - 1) as u32;
        let start = self.pos[home as usize] as usize;
        (1..self.m)
            .map(|i| {
                let n = self.tour[(start + i) % self.m];
                (n, self.flip[n as usize])
            })
            .collect()
    }
}
