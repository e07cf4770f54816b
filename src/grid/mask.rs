//! Masks on a labelled grid (MMT Fig. 11b): the cells of a set of
//! regions, of formations, or of a layer (a run of the stratigraphic
//! column), combined by union, intersection and difference.
//!
//! The command line writes a mask as an expression: terms
//! `formation:NAME[,NAME…]`, `region:N[,N…]`, `layer:OLDEST..YOUNGEST`
//! (or `layer:NAME`: one formation's regions) and `all`, joined by `|`
//! (union), `&` (intersection) and `-` (difference), evaluated left to
//! right; parentheses group and `!` complements.
//!
//! ```
//! use terrane::grid::MaskExpr;
//! let e: MaskExpr = "layer:Granite..Schist - region:4".parse().unwrap();
//! assert_eq!(e.to_string(), "(layer:Granite..Schist - region:4)");
//! assert!("formation:".parse::<MaskExpr>().is_err());
//! ```

use std::fmt;
use std::str::FromStr;

use super::label::Grid;
use super::GridError;
use crate::data::{FormationId, FormationTable};

/// A set of cells of one grid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    cells: Vec<bool>,
}

impl Mask {
    /// Every cell of a grid of `len` cells, or none.
    pub fn filled(len: usize, value: bool) -> Mask {
        Mask {
            cells: vec![value; len],
        }
    }

    /// The cells whose region is one of `regions`.
    pub fn regions(grid: &Grid, regions: &[u32]) -> Mask {
        Mask {
            cells: grid
                .region()
                .iter()
                .map(|&r| r >= 0 && regions.contains(&(r as u32)))
                .collect(),
        }
    }

    /// The cells whose formation is one of `formations`.
    pub fn formations(grid: &Grid, formations: &[FormationId]) -> Mask {
        Mask {
            cells: grid
                .formation()
                .iter()
                .map(|&f| f >= 0 && formations.contains(&FormationId(f as u32)))
                .collect(),
        }
    }

    /// Number of cells of the grid.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// True for a mask of a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Number of cells in the set.
    pub fn count(&self) -> usize {
        self.cells.iter().filter(|&&c| c).count()
    }

    /// Membership of each cell (x fastest).
    pub fn cells(&self) -> &[bool] {
        &self.cells
    }

    fn zip(&self, other: &Mask, op: impl Fn(bool, bool) -> bool) -> Result<Mask, GridError> {
        if self.len() != other.len() {
            return Err(GridError::Spec(format!(
                "masks of {} and {} cells belong to different grids",
                self.len(),
                other.len()
            )));
        }
        Ok(Mask {
            cells: self
                .cells
                .iter()
                .zip(&other.cells)
                .map(|(&a, &b)| op(a, b))
                .collect(),
        })
    }

    /// Cells in either mask.
    pub fn union(&self, other: &Mask) -> Result<Mask, GridError> {
        self.zip(other, |a, b| a || b)
    }

    /// Cells in both masks.
    pub fn intersection(&self, other: &Mask) -> Result<Mask, GridError> {
        self.zip(other, |a, b| a && b)
    }

    /// Cells in this mask and not in `other`.
    pub fn difference(&self, other: &Mask) -> Result<Mask, GridError> {
        self.zip(other, |a, b| a && !b)
    }

    /// Cells not in this mask.
    pub fn complement(&self) -> Mask {
        Mask {
            cells: self.cells.iter().map(|&c| !c).collect(),
        }
    }
}

/// A term of a mask expression.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Selector {
    /// Every cell.
    All,
    /// Cells of these regions (by number).
    Regions(Vec<u32>),
    /// Cells of these formations (by name).
    Formations(Vec<String>),
    /// Cells of the formations from `oldest` to `youngest` in the
    /// stratigraphic order (either order accepted; both included).
    Layer {
        /// One end of the run.
        oldest: String,
        /// The other end.
        youngest: String,
    },
}

/// A mask expression (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MaskExpr {
    /// One term.
    Term(Selector),
    /// Cells not in the expression.
    Not(Box<MaskExpr>),
    /// Union.
    Or(Box<MaskExpr>, Box<MaskExpr>),
    /// Intersection.
    And(Box<MaskExpr>, Box<MaskExpr>),
    /// Difference.
    Minus(Box<MaskExpr>, Box<MaskExpr>),
}

fn resolve(t: &FormationTable, name: &str) -> Result<FormationId, GridError> {
    t.id(name).ok_or_else(|| {
        GridError::Mask(format!(
            "no formation `{name}` in the model (it has {})",
            t.names_list()
        ))
    })
}

impl MaskExpr {
    /// The cells of `grid` the expression selects.
    pub fn eval(&self, grid: &Grid) -> Result<Mask, GridError> {
        Ok(match self {
            MaskExpr::Term(s) => match s {
                Selector::All => Mask::filled(grid.region().len(), true),
                Selector::Regions(r) => Mask::regions(grid, r),
                Selector::Formations(names) => {
                    let ids = names
                        .iter()
                        .map(|n| resolve(grid.formations(), n))
                        .collect::<Result<Vec<_>, _>>()?;
                    Mask::formations(grid, &ids)
                }
                Selector::Layer { oldest, youngest } => {
                    let t = grid.formations();
                    let (a, b) = (resolve(t, oldest)?, resolve(t, youngest)?);
                    let run = t.column_run(a, b).map_err(|bad| {
                        let n = if bad == a { oldest } else { youngest };
                        GridError::Mask(format!(
                            "`{n}` is not a rock formation of the stratigraphic column"
                        ))
                    })?;
                    Mask::formations(grid, &run)
                }
            },
            MaskExpr::Not(e) => e.eval(grid)?.complement(),
            MaskExpr::Or(a, b) => a.eval(grid)?.union(&b.eval(grid)?)?,
            MaskExpr::And(a, b) => a.eval(grid)?.intersection(&b.eval(grid)?)?,
            MaskExpr::Minus(a, b) => a.eval(grid)?.difference(&b.eval(grid)?)?,
        })
    }
}

impl fmt::Display for Selector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Selector::All => write!(f, "all"),
            Selector::Regions(r) => {
                let r: Vec<String> = r.iter().map(|x| x.to_string()).collect();
                write!(f, "region:{}", r.join(","))
            }
            Selector::Formations(n) => write!(f, "formation:{}", n.join(",")),
            Selector::Layer { oldest, youngest } if oldest == youngest => {
                write!(f, "layer:{oldest}")
            }
            Selector::Layer { oldest, youngest } => write!(f, "layer:{oldest}..{youngest}"),
        }
    }
}

impl fmt::Display for MaskExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MaskExpr::Term(s) => write!(f, "{s}"),
            MaskExpr::Not(e) => write!(f, "!{e}"),
            MaskExpr::Or(a, b) => write!(f, "({a} | {b})"),
            MaskExpr::And(a, b) => write!(f, "({a} & {b})"),
            MaskExpr::Minus(a, b) => write!(f, "({a} - {b})"),
        }
    }
}

/// A recursive-descent parser over the expression's characters.
struct Parser<'a> {
    text: &'a str,
    pos: usize,
}

const TERM_FORMS: &str =
    "formation:NAME[,NAME…], region:N[,N…], layer:OLDEST..YOUNGEST, layer:NAME or all";

impl Parser<'_> {
    fn err(&self, what: &str) -> GridError {
        GridError::Mask(format!(
            "mask `{}`, at character {}: {what}",
            self.text,
            self.pos + 1
        ))
    }

    fn skip_space(&mut self) {
        while self.text[self.pos..].starts_with(char::is_whitespace) {
            self.pos += self.text[self.pos..]
                .chars()
                .next()
                .map_or(1, char::len_utf8);
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.text[self.pos..].chars().next()
    }

    /// expr := unary (('|' | '&' | '-') unary)*
    fn expr(&mut self) -> Result<MaskExpr, GridError> {
        let mut left = self.unary()?;
        while let Some(op @ ('|' | '&' | '-')) = self.peek() {
            self.pos += 1;
            let right = Box::new(self.unary()?);
            let l = Box::new(left);
            left = match op {
                '|' => MaskExpr::Or(l, right),
                '&' => MaskExpr::And(l, right),
                _ => MaskExpr::Minus(l, right),
            };
        }
        Ok(left)
    }

    /// unary := '!' unary | '(' expr ')' | term
    fn unary(&mut self) -> Result<MaskExpr, GridError> {
        match self.peek() {
            Some('!') => {
                self.pos += 1;
                Ok(MaskExpr::Not(Box::new(self.unary()?)))
            }
            Some('(') => {
                self.pos += 1;
                let e = self.expr()?;
                if self.peek() != Some(')') {
                    return Err(self.err("expected `)`"));
                }
                self.pos += 1;
                Ok(e)
            }
            Some(_) => self.term().map(MaskExpr::Term),
            None => Err(self.err(&format!("expected a term ({TERM_FORMS})"))),
        }
    }

    fn term(&mut self) -> Result<Selector, GridError> {
        self.skip_space();
        let rest = &self.text[self.pos..];
        // A term runs to the next operator or parenthesis; names may hold
        // spaces (trimmed) but not these characters.
        let end = rest.find(['|', '&', '(', ')', '!']).unwrap_or(rest.len());
        // `-` is an operator only after a space, so `Lower-Ordovician`
        // stays one name.
        let end = rest[..end].find(" -").map_or(end, |i| i);
        let word = rest[..end].trim();
        let bad = |p: &Parser, why: &str| p.err(&format!("`{word}`: {why} ({TERM_FORMS})"));
        let sel = if word == "all" {
            Selector::All
        } else if let Some(list) = word.strip_prefix("formation:") {
            let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
            if names.iter().any(String::is_empty) {
                return Err(bad(self, "an empty formation name"));
            }
            Selector::Formations(names)
        } else if let Some(list) = word.strip_prefix("region:") {
            let ids = list
                .split(',')
                .map(|s| s.trim().parse::<u32>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|_| bad(self, "region numbers are whole numbers ≥ 0"))?;
            Selector::Regions(ids)
        } else if let Some(run) = word.strip_prefix("layer:") {
            let (a, b) = run.split_once("..").unwrap_or((run, run));
            let (a, b) = (a.trim(), b.trim());
            if a.is_empty() || b.is_empty() {
                return Err(bad(self, "an empty formation name"));
            }
            Selector::Layer {
                oldest: a.to_string(),
                youngest: b.to_string(),
            }
        } else {
            return Err(bad(self, "not a mask term"));
        };
        self.pos += end;
        Ok(sel)
    }
}

impl FromStr for MaskExpr {
    type Err = GridError;

    fn from_str(s: &str) -> Result<MaskExpr, GridError> {
        let mut p = Parser { text: s, pos: 0 };
        let e = p.expr()?;
        if p.peek().is_some() {
            return Err(p.err("unexpected text after the expression"));
        }
        Ok(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions_parse_left_to_right_with_groups() {
        let p = |s: &str| s.parse::<MaskExpr>().unwrap().to_string();
        assert_eq!(p("all"), "all");
        assert_eq!(
            p("formation:A, B | region:1,2 & !layer:C"),
            "((formation:A,B | region:1,2) & !layer:C)"
        );
        assert_eq!(
            p("formation:A | (region:3 - formation:Lower-Ordovician)"),
            "(formation:A | (region:3 - formation:Lower-Ordovician))"
        );
        for bad in [
            "",
            "formation:",
            "region:x",
            "layer:..A",
            "(all",
            "all)",
            "granite",
            "all |",
        ] {
            let e = bad.parse::<MaskExpr>().unwrap_err().to_string();
            assert!(e.starts_with("mask `"), "{bad}: {e}");
        }
    }

    #[test]
    fn set_operations_follow_their_truth_tables() {
        let a = Mask {
            cells: vec![true, true, false, false],
        };
        let b = Mask {
            cells: vec![true, false, true, false],
        };
        let v = |m: Mask| m.cells;
        assert_eq!(v(a.union(&b).unwrap()), [true, true, true, false]);
        assert_eq!(v(a.intersection(&b).unwrap()), [true, false, false, false]);
        assert_eq!(v(a.difference(&b).unwrap()), [false, true, false, false]);
        assert_eq!(v(a.complement()), [false, false, true, true]);
        assert!(a.union(&Mask::filled(3, true)).is_err());
    }
}
