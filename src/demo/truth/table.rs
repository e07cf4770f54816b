//! The comparison table of model variants (`terrane demo --truth`).

use super::{HeldOut, TruthScore};
use std::fmt;

/// One variant: its name, whole-model measures and, when run, the
/// leave-one-section-out measures.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthRow {
    /// The variant, e.g. "raw Voronoi".
    pub name: String,
    /// Whole-model measures.
    pub score: TruthScore,
    /// Held-out section measures.
    pub held_out: Option<HeldOut>,
}

/// Rows of variants; printed as a plain aligned text table, then the
/// ratio of each measure to the first row's.
///
/// ```
/// let t = terrane::demo::truth::TruthTable::default();
/// assert!(t.to_string().contains("variant"));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TruthTable {
    /// The rows, the reference first.
    pub rows: Vec<TruthRow>,
}

/// Column headings and units.
const HEADINGS: [&str; 12] = [
    "misclass %",
    "contact med m",
    "p90 m",
    "max m",
    "air med m",
    "spurious",
    "spur km2",
    "regions",
    "shape!=truth",
    "V-E+F-C",
    "LOSO miscl %",
    "LOSO med m",
];
const WORST: &str = "LOSO worst p90 m";

impl TruthRow {
    /// The numbers of the row, in heading order (`None`: not measured).
    fn values(&self) -> Vec<Option<f64>> {
        let s = &self.score;
        let spurious = s.spurious();
        let h = self.held_out.as_ref();
        vec![
            Some(100.0 * s.misclassified),
            s.contacts.map(|c| c.median),
            s.contacts.map(|c| c.p90),
            s.contacts.map(|c| c.max),
            s.air_contacts.map(|c| c.median),
            Some(spurious.len() as f64),
            // `+ 0.0`: an empty float sum is −0.
            Some(spurious.iter().map(|x| x.1).sum::<f64>() + 0.0),
            Some(s.shapes.iter().map(|f| f.regions()).sum::<usize>() as f64),
            Some(s.shapes.iter().filter(|f| !f.matches_truth()).count() as f64),
            Some(s.euler as f64),
            h.map(|h| 100.0 * h.mean_misclassified()),
            h.and_then(HeldOut::mean_median),
            h.and_then(HeldOut::worst_p90),
        ]
    }
}

fn cell(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(x) if x == x.round() && x.abs() < 1e6 => format!("{x:.0}"),
        Some(x) if x.abs() >= 100.0 => format!("{x:.0}"),
        Some(x) if x.abs() >= 1.0 => format!("{x:.2}"),
        Some(x) => format!("{x:.4}"),
    }
}

impl fmt::Display for TruthTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut heads: Vec<&str> = vec!["variant"];
        heads.extend(HEADINGS);
        heads.push(WORST);
        let mut body: Vec<Vec<String>> = Vec::new();
        for r in &self.rows {
            let mut line = vec![r.name.clone()];
            line.extend(r.values().into_iter().map(cell));
            body.push(line);
        }
        if let Some(first) = self.rows.first() {
            let base = first.values();
            for r in &self.rows[1..] {
                let mut line = vec![format!("  ratio {} / {}", r.name, first.name)];
                for (v, b) in r.values().into_iter().zip(&base) {
                    line.push(match (v, b) {
                        (Some(v), Some(b)) if *b != 0.0 => format!("{:.3}", v / b),
                        _ => "-".into(),
                    });
                }
                body.push(line);
            }
        }
        let widths: Vec<usize> = (0..heads.len())
            .map(|c| {
                body.iter()
                    .map(|l| l[c].chars().count())
                    .chain(std::iter::once(heads[c].chars().count()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let write_line = |f: &mut fmt::Formatter<'_>, l: &[String]| -> fmt::Result {
            for (c, s) in l.iter().enumerate() {
                if c == 0 {
                    write!(f, "{s:<w$}", w = widths[0])?;
                } else {
                    write!(f, "  {s:>w$}", w = widths[c])?;
                }
            }
            writeln!(f)
        };
        let h: Vec<String> = heads.iter().map(|s| s.to_string()).collect();
        write_line(f, &h)?;
        for l in &body {
            write_line(f, l)?;
        }
        // Shapes per formation: model regions (genus of each) against the
        // truth lattice's components and genus.
        if let Some(first) = self.rows.first() {
            writeln!(f)?;
            write!(f, "{:<32} {:>12}", "formation", "truth c/g")?;
            // c/g: regions (components) / total genus.
            for r in &self.rows {
                write!(f, "  {:>24}", r.name)?;
            }
            writeln!(f)?;
            for (k, shape) in first.score.shapes.iter().enumerate() {
                write!(
                    f,
                    "{:<32} {:>12}",
                    shape.name,
                    format!("{}/{}", shape.truth.components, shape.truth.genus())
                )?;
                for r in &self.rows {
                    let text = r.score.shapes.get(k).map_or("-".to_string(), |s| {
                        let odd = s
                            .model_regions
                            .iter()
                            .filter(|x| *x != &vec![Some(0)])
                            .count();
                        format!("{} regions, {} not g0", s.regions(), odd)
                    });
                    write!(f, "  {text:>24}")?;
                }
                writeln!(f)?;
            }
        }
        Ok(())
    }
}
