//! `terrane info`: read a project and print its formations and
//! observation counts.

use std::path::PathBuf;

use super::common::{CliError, Context};

/// Arguments of `terrane info`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  terrane info project.toml")]
pub struct Args {
    /// The project file (TOML; see docs/project-file.md).
    pub project: PathBuf,
}

/// Runs `terrane info`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let p = terrane::io::read_project(&args.project)?;
    if !ctx.quiet {
        print!("{}", info_report(&p));
    }
    Ok(())
}

/// The `info` summary: a formation table, then observation counts.
fn info_report(p: &terrane::io::Project) -> String {
    use std::fmt::Write as _;
    let d = &p.data;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "project: {}",
        if p.name.is_empty() {
            "(unnamed)"
        } else {
            &p.name
        }
    );
    let _ = writeln!(
        out,
        "crs: {}   units: {}",
        p.crs.as_deref().unwrap_or("(none)"),
        p.units.symbol()
    );
    match &d.extent {
        Some(e) => {
            let (a, b) = (e.bounds.min, e.bounds.max);
            let _ = writeln!(
                out,
                "extent: x {} .. {}, y {} .. {}, z {} .. {}",
                a.x, b.x, a.y, b.y, a.z, b.z
            );
        }
        None => {
            let _ = writeln!(out, "extent: (no data)");
        }
    }
    let _ = writeln!(out, "sources: {}", d.sources.len());
    let _ = writeln!(out);
    let per = d.counts_per_formation();
    let width = d
        .formations
        .formations()
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(9);
    let _ = writeln!(
        out,
        "{:>3}  {:<width$}  {:<12}  {:>4}  {:<7}  {:>9}  {:>6}  {:>12}",
        "id", "formation", "kind", "age", "colour", "density", "points", "orientations"
    );
    for (id, f) in d.formations.iter() {
        let (pts, ors) = per[id.index()];
        let _ = writeln!(
            out,
            "{:>3}  {:<width$}  {:<12}  {:>4}  {:<7}  {:>9}  {:>6}  {:>12}",
            id.0,
            f.name,
            f.kind.to_string(),
            f.age,
            f.color.to_hex(),
            f.density
                .map(|x| x.to_string())
                .unwrap_or_else(|| "-".into()),
            pts,
            ors
        );
    }
    let c = d.counts();
    let _ = writeln!(out);
    let _ = writeln!(out, "{:<20}  {:>6}", "observations", "count");
    for (k, n) in [
        ("points inside", c.points_inside),
        ("contact points", c.points_contact),
        ("fault points", c.points_fault),
        ("orientations", c.orientations),
        ("tangents", c.tangents),
        ("drill holes", c.drill_holes),
        ("intervals", c.intervals),
        ("contact traces", c.contact_traces),
        ("fault traces", c.fault_traces),
        ("interface surfaces", c.interface_surfaces),
        ("fault surfaces", c.fault_surfaces),
        ("topography", c.topography),
    ] {
        let _ = writeln!(out, "{k:<20}  {n:>6}");
    }
    out
}
