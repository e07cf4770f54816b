//! `terrane op <operator>`: the geological operators of `terrane::ops` on
//! a saved model. Editing operators write the edited model to `-o` and
//! print what changed with the Euler–Poincaré check; queries print.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use terrane::model_file::{self, ModelFile};
use terrane::ops::{self, Change};
use terrane::topology::{Model, RegionId};

use super::common::{CliError, Context};

/// Arguments of `terrane op`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Examples:
  terrane op merge run1/ --regions 3,4 -o run2/          merge two regions of one formation
  terrane op aggregate run1/ --min-volume 1e8 -o run2/   absorb small regions into their neighbours
  terrane op extract run1/ --formations Schist,Granite -o contact.ts
  terrane op extract run1/ --fault F1 -o f1.vtp
  terrane op faults run1/                                fault blocks and the fault tree
  terrane op layer run1/ --formations Granite..Schist    the regions of a layer
  terrane op deactivate run1/ --fault F1 -o run2/        F1 no longer separates regions
  terrane op insert run1/ fault.ts --kind fault -o run2/ cut the model along a surface
  terrane op pave run2/ -o run3/                         close the holes of dangling sheets
  terrane op regularize run3/ -o run4/                   remove faces that separate nothing")]
pub struct Args {
    #[command(subcommand)]
    pub op: Op,
}

/// One operator.
#[derive(clap::Subcommand, Debug)]
pub enum Op {
    /// Insert a triangulated surface (GOCAD TSurf or OBJ) into the model:
    /// faces it crosses are split along the exact intersection, regions
    /// it closes off are split, parts that end inside stay dangling.
    Insert(InsertArgs),
    /// Fill the closed rims of lamina edges (holes in dangling sheets)
    /// with faces, splitting the region where that closes a volume off.
    Pave(PaveArgs),
    /// Remove dangling faces that separate nothing (not faults, unless
    /// --faults).
    Regularize(RegularizeArgs),
    /// Write the surface between two formations, two regions, or a fault
    /// (TSurf + boundary PLine, OBJ or VTP).
    Extract(ExtractArgs),
    /// Merge two adjacent regions (one formation, or --force).
    Merge(MergeArgs),
    /// Absorb regions below a volume or thickness into the neighbour they
    /// share the largest area with; list the sites that changed formation.
    Aggregate(AggregateArgs),
    /// Print the regions of a layer (a run of the stratigraphic column).
    Layer(LayerArgs),
    /// Print the fault blocks (regions joined across contacts).
    Block(ModelArg),
    /// Print the fault blocks and the fault tree.
    Faults(ModelArg),
    /// Switch a fault back on.
    Activate(FaultArgs),
    /// Switch a fault off: it keeps its faces but no longer separates
    /// regions of one formation for queries, grids, meshing and gravity.
    Deactivate(FaultArgs),
}

/// A model to read.
#[derive(clap::Args, Debug)]
pub struct ModelArg {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
}

/// Arguments of `terrane op insert`.
#[derive(clap::Args, Debug)]
pub struct InsertArgs {
    /// The model.
    pub model: PathBuf,
    /// The surface: GOCAD TSurf (.ts) or Wavefront OBJ (.obj), world
    /// coordinates; clipped to the model box.
    pub surface: PathBuf,
    /// What the surface is: `fault` or `interface`.
    #[arg(long, default_value = "fault")]
    pub kind: String,
    /// The fault's name (default: the surface object's name).
    #[arg(long)]
    pub name: Option<String>,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op pave`.
#[derive(clap::Args, Debug)]
pub struct PaveArgs {
    /// The model.
    pub model: PathBuf,
    /// Only holes inside this region.
    #[arg(long)]
    pub region: Option<u32>,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op regularize`.
#[derive(clap::Args, Debug)]
pub struct RegularizeArgs {
    /// The model.
    pub model: PathBuf,
    /// Only this region.
    #[arg(long)]
    pub region: Option<u32>,
    /// Remove dangling fault faces too.
    #[arg(long)]
    pub faults: bool,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op extract`.
#[derive(clap::Args, Debug)]
pub struct ExtractArgs {
    /// The model.
    pub model: PathBuf,
    /// Two formation names, `A,B` (oriented from A to B).
    #[arg(long, conflicts_with_all = ["regions", "fault"])]
    pub formations: Option<String>,
    /// Two region numbers, `3,4`.
    #[arg(long, conflicts_with = "fault")]
    pub regions: Option<String>,
    /// A fault's name (see `terrane op faults`).
    #[arg(long)]
    pub fault: Option<String>,
    /// The surface file: .ts, .obj or .vtp.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The model.
    pub model: PathBuf,
    /// The two regions, `3,4` (the first is kept, with its formation).
    #[arg(long)]
    pub regions: String,
    /// Merge regions of different formations.
    #[arg(long)]
    pub force: bool,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op aggregate`.
#[derive(clap::Args, Debug)]
pub struct AggregateArgs {
    /// The model.
    pub model: PathBuf,
    /// Regions of a smaller volume (m³) are absorbed.
    #[arg(long, default_value_t = 0.0, value_name = "M3")]
    pub min_volume: f64,
    /// Regions of a smaller thickness estimate 2V/A (m) are absorbed.
    #[arg(long, default_value_t = 0.0, value_name = "M")]
    pub min_thickness: f64,
    /// Faces of a smaller area (m²) are merged into a neighbouring face of
    /// the same interface (where the result stays convex and planar).
    #[arg(long, default_value_t = 0.0, value_name = "M2")]
    pub min_area: f64,
    /// How far (m) a merged face may be from planar: the most the surface
    /// moves.
    #[arg(long, default_value_t = 0.01, value_name = "M")]
    pub tolerance: f64,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Arguments of `terrane op layer`.
#[derive(clap::Args, Debug)]
pub struct LayerArgs {
    /// The model.
    pub model: PathBuf,
    /// `OLDEST..YOUNGEST` or one formation name.
    #[arg(long)]
    pub formations: String,
}

/// Arguments of `terrane op activate` / `deactivate`.
#[derive(clap::Args, Debug)]
pub struct FaultArgs {
    /// The model.
    pub model: PathBuf,
    /// The fault's name (see `terrane op faults`).
    #[arg(long)]
    pub fault: String,
    /// The edited model's directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

fn load(path: &Path) -> Result<ModelFile, CliError> {
    Ok(model_file::load_model_dir(path)?)
}

fn two_regions(m: &Model, s: &str, what: &str) -> Result<(RegionId, RegionId), CliError> {
    let ids: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b] = ids[..] else {
        return Err(CliError::user(format!(
            "--{what}: give two region numbers, e.g. `3,4`, not `{s}`"
        )));
    };
    let num = |x: &str| {
        x.parse::<u32>()
            .map_err(|_| CliError::user(format!("--{what}: `{x}` is not a region number")))
    };
    Ok((
        ops::region(m, num(a)?).map_err(CliError::user)?,
        ops::region(m, num(b)?).map_err(CliError::user)?,
    ))
}

fn one_region(m: &Model, r: Option<u32>) -> Result<Option<RegionId>, CliError> {
    r.map(|r| ops::region(m, r).map_err(CliError::user))
        .transpose()
}

/// An edit to save: the edited model, the operator's command line, the
/// counts before, and the operator's report.
struct Edit {
    model: Model,
    what: String,
    before: Change,
    report: String,
}

/// Saves the edit of `file` (read from `src`) to `out` and prints what
/// changed.
fn save(
    ctx: &Context,
    src: &Path,
    out: &Path,
    file: ModelFile,
    edit: Edit,
) -> Result<(), CliError> {
    let Edit {
        model,
        what,
        before,
        report,
    } = edit;
    let changed = before.to(&model);
    if !changed.euler_ok {
        return Err(CliError::internal(format!(
            "{what}: the Euler-Poincare formula fails after the edit ({changed}); this is a bug"
        )));
    }
    let file = file
        .edited(model, what.clone())
        .map_err(CliError::internal)?;
    let path = model_file::save_model_dir(out, &file, super::common::input_format(src))?;
    if !ctx.quiet {
        print!("{report}");
        println!("{what}: {changed}");
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Runs `terrane op`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    match args.op {
        Op::Insert(a) => insert(a, ctx),
        Op::Pave(a) => {
            let file = load(&a.model)?;
            let mut m = file.model().clone();
            let before = Change::snapshot(&m);
            let region = one_region(&m, a.region)?;
            let p =
                ops::pave::pave(&mut m, &ops::pave::Options { region }).map_err(CliError::user)?;
            let mut r = String::new();
            for h in &p.paved {
                let _ = writeln!(
                    r,
                    "paved a hole of {} rim vertices in region {}: {} faces, {:.6e} m2",
                    h.rim.len(),
                    h.region.index(),
                    h.faces.len(),
                    h.area
                );
            }
            for (rim, why) in &p.refused {
                let _ = writeln!(r, "left a rim of {} vertices open: {why}", rim.len());
            }
            let _ = writeln!(
                r,
                "{} open chain(s) of lamina edges (fault tips) left as they are; new regions: {:?}",
                p.open_chains,
                p.new_regions.iter().map(|r| r.index()).collect::<Vec<_>>()
            );
            let what = format!(
                "pave{}",
                a.region.map_or(String::new(), |r| format!(" --region {r}"))
            );
            save(
                ctx,
                &a.model,
                &a.out,
                file,
                Edit {
                    model: m,
                    what,
                    before,
                    report: r,
                },
            )
        }
        Op::Regularize(a) => {
            let file = load(&a.model)?;
            let mut m = file.model().clone();
            let before = Change::snapshot(&m);
            let region = one_region(&m, a.region)?;
            let opts = ops::regularize::Options { faults: a.faults };
            let g = ops::regularize::regularize(&mut m, region, &opts).map_err(CliError::user)?;
            let r = format!(
                "removed {} dangling face(s), {} edge(s) and {} vertex(es) with them\n",
                g.faces, g.edges, g.vertices
            );
            save(
                ctx,
                &a.model,
                &a.out,
                file,
                Edit {
                    model: m,
                    what: "regularize".into(),
                    before,
                    report: r,
                },
            )
        }
        Op::Extract(a) => extract(a, ctx),
        Op::Merge(a) => {
            let file = load(&a.model)?;
            let mut m = file.model().clone();
            let before = Change::snapshot(&m);
            let (keep, gone) = two_regions(&m, &a.regions, "regions")?;
            let rule = if a.force {
                ops::merge::Rule::Force
            } else {
                ops::merge::Rule::SameFormation
            };
            let g = ops::merge::merge_regions(&mut m, keep, gone, rule).map_err(CliError::user)?;
            let r = format!(
                "merged region {} into {}: {} face(s) removed, {} fault face(s) kept dangling, volume {:.6e} m3\n",
                gone.index(), keep.index(), g.faces_removed, g.faults_kept, g.volume
            );
            let what = format!(
                "merge --regions {},{}{}",
                keep.index(),
                gone.index(),
                if a.force { " --force" } else { "" }
            );
            save(
                ctx,
                &a.model,
                &a.out,
                file,
                Edit {
                    model: m,
                    what,
                    before,
                    report: r,
                },
            )
        }
        Op::Aggregate(a) => aggregate(a, ctx),
        Op::Layer(a) => {
            let file = load(&a.model)?;
            let (old, young) = a
                .formations
                .split_once("..")
                .unwrap_or((a.formations.as_str(), a.formations.as_str()));
            let l = ops::geologic::layer(file.model(), file.formations(), old.trim(), young.trim())
                .map_err(CliError::user)?;
            if !ctx.quiet {
                let names: Vec<String> = l
                    .formations
                    .iter()
                    .map(|&f| {
                        file.formations()
                            .get(f)
                            .map_or("?".into(), |x| x.name.clone())
                    })
                    .collect();
                let regions: Vec<String> =
                    l.regions.iter().map(|r| r.index().to_string()).collect();
                println!(
                    "layer {}: formations {}; regions {}; volume {:.6e} m3",
                    a.formations,
                    names.join(", "),
                    regions.join(","),
                    l.volume
                );
            }
            Ok(())
        }
        Op::Block(a) | Op::Faults(a) => {
            let file = load(&a.model)?;
            let tree = ops::geologic::fault_tree(file.model());
            if !ctx.quiet {
                print!("{tree}");
            }
            Ok(())
        }
        Op::Activate(a) => switch(a, true, ctx),
        Op::Deactivate(a) => switch(a, false, ctx),
    }
}

fn switch(a: FaultArgs, active: bool, ctx: &Context) -> Result<(), CliError> {
    let file = load(&a.model)?;
    let mut m = file.model().clone();
    let before = Change::snapshot(&m);
    let s = ops::activation::set_active(&mut m, &a.fault, active).map_err(CliError::user)?;
    let view = ops::activation::active_view(&m).map_err(CliError::internal)?;
    let r = format!(
        "fault {} ({} faces): {} -> {}; the queries see {} region(s)\n",
        a.fault,
        s.faces,
        if s.was_active { "active" } else { "inactive" },
        if s.active { "active" } else { "inactive" },
        view.topology().num_regions() - 1
    );
    let what = format!(
        "{} --fault {}",
        if active { "activate" } else { "deactivate" },
        a.fault
    );
    save(
        ctx,
        &a.model,
        &a.out,
        file,
        Edit {
            model: m,
            what,
            before,
            report: r,
        },
    )
}

fn extract(a: ExtractArgs, ctx: &Context) -> Result<(), CliError> {
    use ops::extract::Selection;
    let file = load(&a.model)?;
    let m = file.model();
    let (sel, name) = match (&a.formations, &a.regions, &a.fault) {
        (Some(f), None, None) => {
            let names: Vec<&str> = f.split(',').map(str::trim).collect();
            let [x, y] = names[..] else {
                return Err(CliError::user(format!(
                    "--formations: give two formation names, e.g. `Schist,Granite`, not `{f}`"
                )));
            };
            let t = file.formations();
            let id = |n: &str| t.resolve(n).map_err(CliError::user);
            (Selection::Formations(id(x)?, id(y)?), format!("{x}__{y}"))
        }
        (None, Some(r), None) => {
            let (x, y) = two_regions(m, r, "regions")?;
            (
                Selection::Regions(x, y),
                format!("region{}__region{}", x.index(), y.index()),
            )
        }
        (None, None, Some(f)) => (
            Selection::Fault(ops::activation::fault_by_name(m, f).map_err(CliError::user)?),
            f.clone(),
        ),
        _ => {
            return Err(CliError::user(
                "give one of --formations A,B, --regions R1,R2 or --fault NAME",
            ))
        }
    };
    let s = ops::extract::extract(m, &sel).map_err(CliError::user)?;
    let files = ops::extract::write_surface(&a.out, &name, &s)?;
    if !ctx.quiet {
        println!(
            "{name}: {} faces, {} triangles, {:.6e} m2, {} boundary curve(s)",
            s.faces.len(),
            s.surface.triangles.len(),
            s.surface.area(),
            s.boundary.len()
        );
        for f in files {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}

fn aggregate(a: AggregateArgs, ctx: &Context) -> Result<(), CliError> {
    let file = load(&a.model)?;
    let mut m = file.model().clone();
    let before = Change::snapshot(&m);
    let th = ops::aggregate::Threshold {
        volume: a.min_volume,
        thickness: a.min_thickness,
    };
    let g = ops::aggregate::aggregate(&mut m, &th).map_err(CliError::user)?;
    let names = |f: Option<terrane::data::FormationId>| {
        f.and_then(|f| file.formations().get(f))
            .map_or("none".to_string(), |x| x.name.clone())
    };
    let mut r = String::new();
    for x in &g.absorbed {
        let _ = writeln!(
            r,
            "region {} ({}, {:.6e} m3, thickness ~{:.4} m) -> region {} ({}), shared {:.6e} m2",
            x.region.index(),
            names(x.formation),
            x.volume,
            x.thickness,
            x.into.index(),
            names(x.into_formation),
            x.shared_area
        );
    }
    for (f, dv) in &g.volume_change {
        let _ = writeln!(r, "volume change of {}: {dv:+.6e} m3", names(*f));
    }
    if !g.kept.is_empty() {
        let _ = writeln!(
            r,
            "left below the threshold (no neighbour but the box or faults): regions {:?}",
            g.kept.iter().map(|r| r.index()).collect::<Vec<_>>()
        );
    }
    let sites: Vec<glam::DVec3> = file.sites().iter().map(|s| s.position).collect();
    let moved =
        ops::aggregate::changed_sites(file.model(), file.formations(), &file.bounds(), &sites, &g)
            .map_err(CliError::user)?;
    let _ = writeln!(r, "{} observed site(s) changed formation", moved.len());
    for c in &moved {
        let s = &file.sites()[c.site];
        let _ = writeln!(
            r,
            "  site {} at ({:.3}, {:.3}, {:.3}) from {}: {} -> {}",
            c.site,
            s.position.x,
            s.position.y,
            s.position.z,
            s.observation,
            names(c.from),
            names(c.to)
        );
    }
    if a.min_area > 0.0 || !(a.min_area >= 0.0 && a.tolerance >= 0.0) {
        let f = ops::aggregate::merge_small_faces(&mut m, a.min_area, a.tolerance)
            .map_err(CliError::user)?;
        let _ = writeln!(
            r,
            "merged {} face(s) below {} m2 into neighbours (the surface moved <= {:.3e} m); {} left",
            f.merged, a.min_area, f.max_offset, f.kept
        );
    }
    let what = format!(
        "aggregate --min-volume {} --min-thickness {} --min-area {} --tolerance {}",
        a.min_volume, a.min_thickness, a.min_area, a.tolerance
    );
    save(
        ctx,
        &a.model,
        &a.out,
        file,
        Edit {
            model: m,
            what,
            before,
            report: r,
        },
    )
}

fn insert(a: InsertArgs, ctx: &Context) -> Result<(), CliError> {
    let file = load(&a.model)?;
    let kind = match a.kind.as_str() {
        "fault" => ops::insert::Kind::Fault,
        "interface" => ops::insert::Kind::Interface,
        other => {
            return Err(CliError::user(format!(
                "--kind: `{other}` is not a surface kind; use fault or interface"
            )))
        }
    };
    let (surface, object) = ops::insert::read_surface(&a.surface).map_err(CliError::user)?;
    let name = a.name.clone().unwrap_or(object);
    let mut m = file.model().clone();
    let before = Change::snapshot(&m);
    let g = ops::insert::insert_surface(&mut m, &surface, &file.bounds(), kind, &name)
        .map_err(CliError::user)?;
    let r = format!("{g}\n");
    let what = format!(
        "insert {} --kind {} --name {name}",
        a.surface.display(),
        a.kind
    );
    save(
        ctx,
        &a.model,
        &a.out,
        file,
        Edit {
            model: m,
            what,
            before,
            report: r,
        },
    )
}
