//! A starting order from a greedy matching of end points.

use glam::DVec2;

use super::index::KdTree;
use super::tour::Tour;

/// Neighbours per end point offered to the greedy matching.
const MATCH_NEIGHBOURS: usize = 6;

impl Tour {
    /// Replaces the order by one built from a greedy matching of end
    /// points: the candidate pen-up moves (from the neighbour lists) are
    /// taken shortest first whenever both end points are still free and no
    /// cycle closes; the resulting chains are then linked nearest end first,
    /// starting from home.
    pub(super) fn start_from_greedy_matching(&mut self) {
        let m = self.m;
        let k = self.k;
        let k = k.min(MATCH_NEIGHBOURS);
        let mut cand: Vec<(f32, u32, u32)> = Vec::with_capacity(2 * m * k);
        for ep in 0..2 * m as u32 {
            for c in self.neighbours(ep as usize).take(k) {
                let (a, b) = (ep.min(c), ep.max(c));
                cand.push((self.point(a).distance(self.point(b)) as f32, a, b));
            }
        }
        cand.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        cand.dedup_by(|x, y| x.1 == y.1 && x.2 == y.2);
        let mut partner = vec![u32::MAX; 2 * m];
        let mut set: Vec<u32> = (0..m as u32).collect();
        fn find(set: &mut [u32], mut x: u32) -> u32 {
            while set[x as usize] != x {
                let up = set[set[x as usize] as usize];
                set[x as usize] = up;
                x = up;
            }
            x
        }
        for &(_, a, b) in &cand {
            if partner[a as usize] != u32::MAX || partner[b as usize] != u32::MAX {
                continue;
            }
            let (ra, rb) = (find(&mut set, a / 2), find(&mut set, b / 2));
            if ra == rb {
                continue;
            }
            set[ra as usize] = rb;
            partner[a as usize] = b;
            partner[b as usize] = a;
        }
        // The tour starts by entering home at its first end, so that end
        // must be free: cut the chain there.
        let home = (m - 1) as u32;
        let back = partner[2 * home as usize];
        if back != u32::MAX {
            partner[back as usize] = u32::MAX;
            partner[2 * home as usize] = u32::MAX;
        }
        // Link the chains, entering each at the free end nearest the pen.
        let free: Vec<DVec2> = (0..2 * m as u32).map(|ep| self.point(ep)).collect();
        let mut tree = KdTree::new(&free);
        for (ep, &other) in partner.iter().enumerate() {
            if other != u32::MAX {
                tree.remove(ep as u32);
            }
        }
        let mut seen = vec![false; m];
        let mut order: Vec<(u32, bool)> = Vec::with_capacity(m);
        let mut ep = 2 * home; // enter home at its first end
        tree.remove(ep);
        loop {
            let node = ep / 2;
            if seen[node as usize] {
                break;
            }
            seen[node as usize] = true;
            order.push((node, ep % 2 == 1));
            let out = ep ^ 1;
            let next = partner[out as usize];
            if next != u32::MAX {
                ep = next;
                continue;
            }
            tree.remove(out);
            let Some((_, e)) = tree.nearest(self.point(out)) else {
                break;
            };
            tree.remove(e);
            ep = e;
        }
        debug_assert_eq!(order.len(), m, "the matching visits every node once");
        if order.len() != m {
            return;
        }
        for (i, &(node, f)) in order.iter().enumerate() {
            self.tour[i] = node;
            self.pos[node as usize] = i as u32;
            self.flip[node as usize] = f;
        }
    }
}
