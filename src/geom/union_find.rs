//! Disjoint sets with path halving: the connected components behind
//! regions (face-connected cells), vertex clusters (welding short edges),
//! shells and surface vertices (face uses glued along radial pairs).
//!
//! The representative of a set is always its smallest element, so a
//! component's id does not depend on the order in which its links were
//! added: callers that number components "in order of their smallest
//! member" get that for free.

/// Disjoint sets over `0..len`.
///
/// ```
/// use terrane::geom::UnionFind;
/// let mut uf = UnionFind::new(5);
/// assert!(uf.union(3, 1));
/// assert!(uf.union(4, 3));
/// assert!(!uf.union(1, 4)); // already one set
/// assert_eq!(uf.find(4), 1); // the smallest member represents the set
/// assert_eq!(uf.sets(), 3); // {0}, {1, 3, 4}, {2}
/// ```
#[derive(Clone, Debug)]
pub struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    /// `len` singletons.
    pub fn new(len: usize) -> UnionFind {
        UnionFind {
            parent: (0..len).collect(),
        }
    }

    /// The number of elements.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// The representative (smallest member) of `i`'s set.
    ///
    /// # Panics
    /// If `i` is not below [`UnionFind::len`].
    pub fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            // Path halving: every other node on the path skips a level.
            let up = self.parent[self.parent[i]];
            self.parent[i] = up;
            i = up;
        }
        i
    }

    /// Joins the sets of `a` and `b`; `false` if they were one set already.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (a, b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        // Smallest root wins: both roots are their sets' minima, so the
        // new root is the union's minimum.
        self.parent[a.max(b)] = a.min(b);
        true
    }

    /// Whether `i` represents its set.
    pub fn is_root(&mut self, i: usize) -> bool {
        self.find(i) == i
    }

    /// The number of sets.
    pub fn sets(&mut self) -> usize {
        (0..self.len()).filter(|&i| self.is_root(i)).count()
    }

    /// The representative of every element, in element order.
    pub fn representatives(&mut self) -> Vec<usize> {
        (0..self.len()).map(|i| self.find(i)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Components of a random graph against a flood fill of the same
    /// graph, and the representative against the component's minimum.
    #[test]
    fn agrees_with_a_flood_fill() {
        let n = 400;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        let edges: Vec<(usize, usize)> = (0..300).map(|_| (next(), next())).collect();
        let mut uf = UnionFind::new(n);
        for &(a, b) in &edges {
            uf.union(a, b);
        }
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in &edges {
            adj[a].push(b);
            adj[b].push(a);
        }
        let mut comp = vec![usize::MAX; n];
        let mut count = 0;
        for s in 0..n {
            if comp[s] != usize::MAX {
                continue;
            }
            count += 1;
            let mut stack = vec![s];
            comp[s] = s; // s is the smallest unvisited, so the minimum
            while let Some(v) = stack.pop() {
                for &w in &adj[v] {
                    if comp[w] == usize::MAX {
                        comp[w] = s;
                        stack.push(w);
                    }
                }
            }
        }
        assert_eq!(uf.representatives(), comp);
        assert_eq!(uf.sets(), count);
    }
}
