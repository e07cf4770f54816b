//! `terrane validate`: load a model, check every Radial Edge invariant,
//! print the Euler–Poincaré summary and the volume of every region.

use std::fmt::Write as _;
use std::path::PathBuf;

use terrane::model_file::{self, ModelFile};

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane validate`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Exit code 0 when the model is valid, 1 when it is not (the message names the
file and the first broken invariant).

Examples:
  terrane validate run1/
  terrane validate run1/model.bin")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
}

/// Runs `terrane validate`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let spin = Progress::spinner(ctx, "validating");
    // Loading checks the version, the topology (Model::validate) and the
    // cross-references; any failure is the file's, so exit 1.
    let file = model_file::load_model_dir(&args.model)?;
    spin.finish("valid");
    if !ctx.quiet {
        print!("{}", report(&args.model.display().to_string(), &file));
    }
    Ok(())
}

/// The validation report: counts, Euler–Poincaré, volumes per region and
/// per formation.
pub fn report(path: &str, file: &ModelFile) -> String {
    let m = &file.model();
    let t = &m.topology();
    let s = t.euler_summary();
    let mut out = String::new();
    let _ = writeln!(out, "{path}: valid (format version {})", file.version());
    let _ = writeln!(
        out,
        "model: {}   crs: {}   units: {}",
        if file.name().is_empty() {
            "(unnamed)"
        } else {
            &file.name()
        },
        file.crs().unwrap_or("(none)"),
        file.units().symbol()
    );
    let _ = writeln!(
        out,
        "V {}  E {}  F {}  H {}  C {}  shells {}  dangling faces {}  lamina edges {}  sites {}",
        s.vertices,
        s.edges,
        s.faces,
        s.holes,
        s.regions,
        s.shells,
        s.dangling_faces,
        s.lamina_edges,
        file.sites().len()
    );
    let _ = writeln!(
        out,
        "Euler-Poincare: V - E + F - H - C = {} (1 + extra shells {} - pinches {})",
        s.box_characteristic(),
        s.extra_shells(),
        s.vertex_pinches
    );
    let _ = writeln!(out);
    let name = |f: Option<terrane::data::FormationId>| {
        f.and_then(|f| file.formations().get(f))
            .map(|x| x.name.clone())
            .unwrap_or_else(|| "-".into())
    };
    let _ = writeln!(
        out,
        "{:>6}  {:<20}  {:>6}  {:>16}",
        "region", "formation", "faces", "volume"
    );
    let mut per_formation: std::collections::BTreeMap<String, f64> = Default::default();
    let mut total = 0.0;
    for r in t
        .regions()
        .filter(|&r| r != terrane::topology::RegionId::EXTERIOR)
    {
        let v = m.region_volume(r).unwrap_or(f64::NAN);
        total += v;
        *per_formation.entry(name(m.formation(r))).or_default() += v;
        let _ = writeln!(
            out,
            "{:>6}  {:<20}  {:>6}  {:>16.3}",
            r.index(),
            name(m.formation(r)),
            t.region_faces(r).len(),
            v
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "{:<20}  {:>16}", "formation", "volume");
    for (f, v) in &per_formation {
        let _ = writeln!(out, "{f:<20}  {v:>16.3}");
    }
    let _ = writeln!(out, "{:<20}  {:>16.3}", "total", total);
    out
}
