//! One-dimensional sampling shared by traces and drill holes: sorted
//! parameters along a path, refined by halving intervals.

use super::Token;

/// Sorted sample parameters (arc length or measured depth).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chain {
    /// Parameters, strictly increasing.
    pub t: Vec<f64>,
    /// `splittable[i]`: the interval `(t[i], t[i+1])` may be halved. A
    /// drill-hole contact pair must not be, or a site would land on the
    /// contact itself.
    pub splittable: Vec<bool>,
    /// No interval is halved below this length.
    pub min_dt: f64,
}

/// `a..=b` cut into `ceil((b - a) / step)` equal pieces: the samples
/// "at a given step" of §3.1, with both ends kept (corners and contact
/// ends are where the geometry matters, §4.3).
pub(crate) fn pieces(a: f64, b: f64, step: f64) -> Vec<f64> {
    let len = b - a;
    if len <= 0.0 {
        return vec![a];
    }
    let n = ((len / step).ceil() as usize).max(1);
    (0..=n)
        .map(|i| {
            if i == n {
                b
            } else {
                a + len * i as f64 / n as f64
            }
        })
        .collect()
}

impl Chain {
    /// A chain over the given parameters, every interval splittable.
    pub fn new(t: Vec<f64>, min_dt: f64) -> Chain {
        let n = t.len().saturating_sub(1);
        Chain {
            t,
            splittable: vec![true; n],
            min_dt,
        }
    }

    /// Halves the intervals named by the failing tokens (`Segment(i)`, or
    /// both sides of `Sample(i)`); an interval that may not be split passes
    /// the request to its neighbours. Returns whether anything changed.
    // Marks move to neighbouring intervals: index loops say that plainly.
    #[allow(clippy::needless_range_loop)]
    pub fn refine(&mut self, failing: &[Token]) -> bool {
        let n = self.splittable.len();
        let mut mark = vec![false; n];
        let want = |i: usize, mark: &mut Vec<bool>| {
            if i < n {
                mark[i] = true;
            }
        };
        for tok in failing {
            match *tok {
                Token::Segment(i) => want(i, &mut mark),
                Token::Sample(i) => {
                    if i > 0 {
                        want(i - 1, &mut mark);
                    }
                    want(i, &mut mark);
                }
                _ => {}
            }
        }
        // Unsplittable intervals (a contact pair) ask their neighbours.
        for i in 0..n {
            if mark[i] && !self.splittable[i] {
                mark[i] = false;
                if i > 0 && self.splittable[i - 1] {
                    mark[i - 1] = true;
                }
                if i + 1 < n && self.splittable[i + 1] {
                    mark[i + 1] = true;
                }
            }
        }
        let mut changed = false;
        let mut t = Vec::with_capacity(self.t.len() * 2);
        let mut s = Vec::with_capacity(n * 2);
        for i in 0..n {
            t.push(self.t[i]);
            let dt = self.t[i + 1] - self.t[i];
            if mark[i] && self.splittable[i] && dt * 0.5 >= self.min_dt {
                t.push(self.t[i] + dt * 0.5);
                s.push(true);
                s.push(true);
                changed = true;
            } else {
                s.push(self.splittable[i]);
            }
        }
        if let Some(&last) = self.t.last() {
            t.push(last);
        }
        self.t = t;
        self.splittable = s;
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_keep_both_ends() {
        assert_eq!(
            pieces(0.0, 10.0, 4.0),
            vec![0.0, 10.0 / 3.0, 20.0 / 3.0, 10.0]
        );
        assert_eq!(pieces(1.0, 1.0, 4.0), vec![1.0]);
    }

    #[test]
    fn refine_halves_marked_and_passes_over_pairs() {
        let mut c = Chain::new(vec![0.0, 4.0, 5.0, 9.0], 0.5);
        c.splittable[1] = false;
        assert!(c.refine(&[Token::Segment(1)]));
        assert_eq!(c.t, vec![0.0, 2.0, 4.0, 5.0, 7.0, 9.0]);
        assert_eq!(c.splittable, vec![true, true, false, true, true]);
        let mut d = Chain::new(vec![0.0, 0.8], 0.5);
        assert!(!d.refine(&[Token::Segment(0)]));
    }
}
