//! The treap that holds the simplicity sweep's active edges: an arena of nodes with parent links,
//! so that removal and neighbour steps go by handle without comparing. Separate because it is a
//! general data structure with its own guarantee (no comparator, however inconsistent, can make it
//! loop or panic) and its own test, independent of the geometry around it.

/// No node.
pub(super) const NIL: usize = usize::MAX;

#[derive(Debug, Clone, Copy)]
struct TreapNode {
    edge: usize,
    prio: u64,
    left: usize,
    right: usize,
    parent: usize,
}

/// A treap (binary search tree by position, max-heap by priority) over an arena of nodes, with
/// parent links so that a node can be removed, and its neighbours found, from its handle alone.
/// Only placing a new node compares anything, and it only picks a left/right path down a finite
/// tree; rotations keep the in-order sequence and the tree shape whatever the comparisons said.
/// So no operation can loop or index out of bounds; the depth is that of a random treap whose
/// expected value is O(log n) for priorities unrelated to the order.
#[derive(Debug, Default)]
pub(super) struct Treap {
    nodes: Vec<TreapNode>,
    root: usize,
}

impl Treap {
    pub(super) fn with_capacity(n: usize) -> Self {
        Treap {
            nodes: Vec::with_capacity(n),
            root: NIL,
        }
    }

    pub(super) fn edge(&self, node: usize) -> usize {
        self.nodes[node].edge
    }

    /// Walks down from the root, going right where `go_right(edge at node)` says so, to the free
    /// slot (parent, as its right child?) where a new node would hang. An `Err` from the callback
    /// stops the walk.
    pub(super) fn find_slot<E>(
        &self,
        mut go_right: impl FnMut(usize) -> Result<bool, E>,
    ) -> Result<(usize, bool), E> {
        let (mut parent, mut right, mut node) = (NIL, false, self.root);
        while node != NIL {
            parent = node;
            right = go_right(self.nodes[node].edge)?;
            node = if right {
                self.nodes[node].right
            } else {
                self.nodes[node].left
            };
        }
        Ok((parent, right))
    }

    /// Hangs a new node at a slot from [`Treap::find_slot`] and rotates it up to its heap place.
    pub(super) fn attach(&mut self, edge: usize, prio: u64, parent: usize, right: bool) -> usize {
        let node = self.nodes.len();
        self.nodes.push(TreapNode {
            edge,
            prio,
            left: NIL,
            right: NIL,
            parent,
        });
        if parent == NIL {
            self.root = node;
        } else if right {
            self.nodes[parent].right = node;
        } else {
            self.nodes[parent].left = node;
        }
        while self.nodes[node].parent != NIL && self.nodes[self.nodes[node].parent].prio < prio {
            self.rotate_up(node);
        }
        node
    }

    /// Rotates `node` above its parent, keeping the in-order sequence.
    fn rotate_up(&mut self, node: usize) {
        let parent = self.nodes[node].parent;
        let grand = self.nodes[parent].parent;
        if self.nodes[parent].left == node {
            let moved = self.nodes[node].right;
            self.nodes[parent].left = moved;
            if moved != NIL {
                self.nodes[moved].parent = parent;
            }
            self.nodes[node].right = parent;
        } else {
            let moved = self.nodes[node].left;
            self.nodes[parent].right = moved;
            if moved != NIL {
                self.nodes[moved].parent = parent;
            }
            self.nodes[node].left = parent;
        }
        self.nodes[parent].parent = node;
        self.nodes[node].parent = grand;
        if grand == NIL {
            self.root = node;
        } else if self.nodes[grand].left == parent {
            self.nodes[grand].left = node;
        } else {
            self.nodes[grand].right = node;
        }
    }

    /// Unlinks `node`: rotates it down below its higher-priority child until it is a leaf, then
    /// cuts it off. Each rotation moves it one level down, so this ends.
    pub(super) fn remove(&mut self, node: usize) {
        loop {
            let TreapNode { left, right, .. } = self.nodes[node];
            let child = match (left != NIL, right != NIL) {
                (false, false) => break,
                (true, false) => left,
                (false, true) => right,
                (true, true) if self.nodes[left].prio > self.nodes[right].prio => left,
                (true, true) => right,
            };
            self.rotate_up(child);
        }
        let parent = self.nodes[node].parent;
        if parent == NIL {
            self.root = NIL;
        } else if self.nodes[parent].left == node {
            self.nodes[parent].left = NIL;
        } else {
            self.nodes[parent].right = NIL;
        }
        self.nodes[node].parent = NIL;
    }

    /// The in-order predecessor of `node`, or NIL.
    pub(super) fn prev(&self, node: usize) -> usize {
        self.step(node, |n| n.left, |n| n.right)
    }

    /// The in-order successor of `node`, or NIL.
    pub(super) fn next(&self, node: usize) -> usize {
        self.step(node, |n| n.right, |n| n.left)
    }

    /// The in-order neighbour on the `toward` side: the nearest node of `node`'s `toward` subtree
    /// if it has one, else the lowest ancestor that has `node` in its `back` subtree.
    fn step(
        &self,
        node: usize,
        toward: impl Fn(&TreapNode) -> usize,
        back: impl Fn(&TreapNode) -> usize,
    ) -> usize {
        let sub = toward(&self.nodes[node]);
        if sub != NIL {
            let mut m = sub;
            while back(&self.nodes[m]) != NIL {
                m = back(&self.nodes[m]);
            }
            return m;
        }
        let (mut child, mut up) = (node, self.nodes[node].parent);
        while up != NIL && toward(&self.nodes[up]) == child {
            child = up;
            up = self.nodes[up].parent;
        }
        up
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::mix64;

    #[test]
    fn treap_survives_an_inconsistent_comparator() {
        // Placement by coin flips (no order at all), removals by handle: the tree stays a tree,
        // a heap on priorities, and prev/next walk the same in-order sequence minus what left.
        let mut treap = Treap::with_capacity(3000);
        let mut coin = 12345u64;
        let mut live: Vec<usize> = Vec::new();
        for e in 0..3000usize {
            let slot = treap.find_slot(|_| -> Result<bool, ()> {
                coin = mix64(coin);
                Ok(coin & 1 == 1)
            });
            let (parent, right) = slot.unwrap();
            let node = treap.attach(e, mix64(e as u64 ^ 77), parent, right);
            live.push(node);
            if e % 3 == 2 {
                coin = mix64(coin);
                let victim = live.swap_remove((coin % live.len() as u64) as usize);
                treap.remove(victim);
            }
        }
        let mut in_order = Vec::new();
        fn walk(t: &Treap, node: usize, out: &mut Vec<usize>) {
            if node != NIL {
                let n = t.nodes[node];
                for child in [n.left, n.right] {
                    if child != NIL {
                        assert_eq!(t.nodes[child].parent, node);
                        assert!(t.nodes[child].prio <= n.prio);
                    }
                }
                walk(t, n.left, out);
                out.push(node);
                walk(t, n.right, out);
            }
        }
        walk(&treap, treap.root, &mut in_order);
        let mut expected = live.clone();
        expected.sort_unstable();
        let mut seen = in_order.clone();
        seen.sort_unstable();
        assert_eq!(seen, expected);
        for w in in_order.windows(2) {
            assert_eq!(treap.next(w[0]), w[1]);
            assert_eq!(treap.prev(w[1]), w[0]);
        }
        assert_eq!(treap.prev(in_order[0]), NIL);
        assert_eq!(treap.next(*in_order.last().unwrap()), NIL);
    }
}
