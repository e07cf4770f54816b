//! The `terrane` command.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// 3D geological modelling from sparse field data.
#[derive(Parser)]
#[command(name = "terrane", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read a project file and every source it names, and print its
    /// formations and observation counts.
    Info {
        /// The project file (TOML; see docs/project-file.md).
        project: PathBuf,
    },
    /// Discretise every observation of a project into coloured Voronoi
    /// sites, write them as CSV (x,y,z,formation,rule,observation) and
    /// print the quality report (adjacency, conflicts, thin units).
    Sites {
        /// The project file (TOML; see docs/project-file.md).
        project: PathBuf,
        /// The CSV file to write.
        #[arg(short, long, default_value = "sites.csv")]
        output: PathBuf,
    },
    /// Triangulate the built-in demo sites with every back end (or one),
    /// check the results exactly and print their statistics.
    Demo {
        /// Number of demo sites.
        #[arg(long, default_value_t = 200_000)]
        sites: usize,
        /// Back end: `all`, `pure` or `cgal` (native builds).
        #[arg(long, default_value = "all")]
        backend: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Demo { sites, backend } => {
            let backends = if backend == "all" {
                terrane::delaunay::Backend::all()
            } else if let Some(b) = terrane::delaunay::Backend::from_name(&backend) {
                vec![b]
            } else {
                let names: Vec<&str> = terrane::delaunay::Backend::all()
                    .iter()
                    .map(|b| b.name())
                    .collect();
                eprintln!(
                    "error: unknown back end `{backend}`; this build has: all, {}",
                    names.join(", ")
                );
                return ExitCode::FAILURE;
            };
            match terrane::demo::run(&terrane::demo::demo_sites(sites), &backends) {
                Ok(report) if report.agree => {
                    print!("{report}");
                    ExitCode::SUCCESS
                }
                Ok(report) => {
                    print!("{report}");
                    eprintln!("error: the back ends disagree");
                    ExitCode::FAILURE
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Sites { project, output } => {
            match terrane::discretize::run_sites(&project, &output) {
                Ok(report) => {
                    print!("{report}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Info { project } => match terrane::io::read_project(&project) {
            Ok(p) => {
                print!("{}", info_report(&p));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
    }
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
