//! The `terrane` command.
//!
//! # Adding a subcommand
//!
//! Each subcommand is one module `src/cli/<name>.rs` holding
//!
//! * `pub struct Args` — `#[derive(clap::Args)]`, its doc comments are the
//!   `--help` text; put examples in `#[command(after_help = "...")]`;
//! * `pub fn run(args: Args, ctx: &Context) -> Result<(), CliError>`.
//!
//! Then add `pub mod <name>;` to the `cli` list below, a variant
//! `Name(cli::<name>::Args)` to [`Command`] (its doc comment is the
//! one-line summary in `terrane --help`) and one arm in [`dispatch`].
//!
//! Conventions, so that every subcommand feels the same:
//!
//! * flags: `-o/--out` for the output path, `--backend` where a back end
//!   is chosen (`Backend::from_name`); `-q/--quiet`, `-v` and `--threads`
//!   are global ([`cli::common::GlobalArgs`]) and already applied;
//! * models are read with `terrane::model_file::load_model_dir` (a model
//!   directory or file) and written with `save_model_dir`;
//! * steps longer than a second show a [`cli::progress::Progress`] bar
//!   (hidden with `--quiet` or when stderr is not a terminal);
//! * errors: return `CliError::user` (exit 1) for anything the user can
//!   fix — the message is one line naming the file, line and field; the
//!   library's error types convert with `?` — and `CliError::internal`
//!   (exit 2) for a broken invariant on valid input. A panic is caught and
//!   reported as an internal error.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli {
    pub mod build;
    pub mod common;
    pub mod demo;
    pub mod ensemble;
    pub mod export;
    pub mod gravity;
    pub mod grid;
    pub mod info;
    pub mod invert;
    pub mod locate;
    pub mod mesh;
    pub mod op;
    pub mod section;
    // The API for the long-running subcommands (build, smooth, mesh,
    // gravity); not every helper has a caller yet.
    #[allow(dead_code)]
    pub mod progress;
    pub mod remesh;
    pub mod sites;
    pub mod smooth;
    pub mod validate;
}

use cli::common::{init_threads, CliError, Context, GlobalArgs};

/// 3D geological modelling from sparse field data.
#[derive(Parser)]
#[command(
    name = "terrane",
    version,
    about,
    after_help = "\
Examples:
  terrane demo                                  the whole pipeline on the built-in data (demo-out/)
  terrane info project.toml                     formations and observations of a project
  terrane sites project.toml -o sites.csv       discretise observations into sites
  terrane build project.toml -o run1/           sites -> model (model.bin, boundary.vtu)
  terrane build project.toml -o run1/ --smooth  ... with smoothed boundaries
  terrane validate run1/                        check a saved model
  terrane export run1/ --format vtu -o m.vtu    open it in ParaView
  terrane gravity run1/ --stations grid:41,25   gravity anomaly map (gravity/gz.png)
  terrane locate run1/ wells.csv                formation at each point
  terrane grid run1/ --cells 200,120,60 -o g.vti   voxel grid (vti/vtr/voxet/csv/npy)
  terrane ensemble project.toml -n 100 --cells 100,100,50 -o ens/   probability and entropy voxets
  terrane invert project.toml --observed obs.csv --sigma 0.5 -o inv/   gravity inversion (MCMC)
  terrane mesh run1/ --quality 1.4 -o mesh/     tetrahedral mesh (mesh.vtu, mesh.so)
  terrane section run1/ --plane y=5410000       cross-section PNG (section.png)
  terrane op faults run1/                       fault blocks and the fault tree (see `terrane op --help`)

Exit codes: 0 success, 1 user error (message names the file and line),
2 internal error (please report it)."
)]
struct Cli {
    #[command(flatten)]
    global: GlobalArgs,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read a project file and every source it names, and print its
    /// formations and observation counts.
    Info(cli::info::Args),
    /// Discretise every observation of a project into coloured Voronoi
    /// sites, write them as CSV (x,y,z,formation,rule,observation) and
    /// print the quality report (adjacency, conflicts, thin units).
    Sites(cli::sites::Args),
    /// Run the whole pipeline on the built-in Cadomian-style data set
    /// (sites, model, gravity, exports, pictures) into demo-out/.
    Demo(cli::demo::Args),
    /// Build the model of a project: discretise its observations into
    /// sites, reconstruct the formations (Voronoi cells merged into Radial
    /// Edge regions) and write the model directory.
    Build(cli::build::Args),
    /// Load a saved model, check every topological invariant and print
    /// the Euler-Poincare summary and the region volumes.
    Validate(cli::validate::Args),
    /// Write a saved model as VTK (vtu/vtp/vtm/pvd/vtk), GOCAD, OBJ, VRML,
    /// PLG, STL or the native format.
    Export(cli::export::Args),
    /// Compute the gravity anomaly of a saved model (exact polyhedral
    /// formula) at stations, its misfit against an observed anomaly, and
    /// PNG maps.
    Gravity(cli::gravity::Args),
    /// Label a regular or rectilinear grid of a saved model (formation,
    /// region, volume fractions, density; masks) and write it as VTK
    /// ImageData/RectilinearGrid, GOCAD Voxet, CSV or NumPy.
    Grid(cli::grid::Args),
    /// Many models from the data's uncertainties: per-cell formation
    /// probability, entropy, cardinality and mode (VTI, Voxet), gravity
    /// mean and standard deviation, optionally across MPI ranks.
    Ensemble(cli::ensemble::Args),
    /// Walk the geological hypotheses the data allow (uncertain contacts,
    /// densities) by Markov chain Monte Carlo toward models whose gravity
    /// fits an observed anomaly: misfit trace, posterior, MAP model.
    Invert(cli::invert::Args),
    /// Give the formation and region at points read from a CSV (x,y,z),
    /// with the distance to and the provenance of the nearest site.
    Locate(cli::locate::Args),
    /// Mesh every region of a saved model with conforming tetrahedra
    /// (TetGen or the pure-Rust mesher), report their quality, and write
    /// VTU, GOCAD TSolid and the model with the mesh attached.
    Mesh(cli::mesh::Args),
    /// Geological operators on a saved model: insert a surface, pave
    /// holes, regularize, extract an interface, merge regions, aggregate
    /// small regions, layers, blocks, the fault tree, fault activation.
    Op(cli::op::Args),
    /// Draw a cross-section, a horizontal slice or the geological map of a
    /// saved model as a PNG, coloured by formation, with legend and axes.
    Section(cli::section::Args),
    /// Smooth the formation boundaries of a saved model inside the
    /// Delaunay balls, keeping every site on its side and the topology.
    Smooth(cli::smooth::Args),
    /// Remesh every face of a saved model to a target edge length,
    /// keeping its topology, curves and corners.
    Remesh(cli::remesh::Args),
}

fn dispatch(command: Command, ctx: &Context) -> Result<(), CliError> {
    match command {
        Command::Info(a) => cli::info::run(a, ctx),
        Command::Sites(a) => cli::sites::run(a, ctx),
        Command::Demo(a) => cli::demo::run(a, ctx),
        Command::Build(a) => cli::build::run(a, ctx),
        Command::Validate(a) => cli::validate::run(a, ctx),
        Command::Export(a) => cli::export::run(a, ctx),
        Command::Gravity(a) => cli::gravity::run(a, ctx),
        Command::Grid(a) => cli::grid::run(a, ctx),
        Command::Ensemble(a) => cli::ensemble::run(a, ctx),
        Command::Invert(a) => cli::invert::run(a, ctx),
        Command::Locate(a) => cli::locate::run(a, ctx),
        Command::Mesh(a) => cli::mesh::run(a, ctx),
        Command::Op(a) => cli::op::run(a, ctx),
        Command::Section(a) => cli::section::run(a, ctx),
        Command::Smooth(a) => cli::smooth::run(a, ctx),
        Command::Remesh(a) => cli::remesh::run(a, ctx),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // A usage error is the user's: exit 1 with clap's message on
            // one line (its first paragraph names the argument), without
            // the usage block.
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let first = first.join(" ");
            let first = first.strip_prefix("error: ").unwrap_or(&first);
            eprintln!("error: {first} (see `terrane --help`)");
            return ExitCode::from(1);
        }
    };
    let ctx = Context::new(&cli.global);
    if cli.global.verbose == 0 {
        // The caught panic is reported on one line below; `-v` keeps the
        // default hook's location and backtrace.
        std::panic::set_hook(Box::new(|_| {}));
    }
    let result = init_threads(cli.global.threads).and_then(|()| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli.command, &ctx)))
            .unwrap_or_else(|p| {
                let what = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "panic".into());
                Err(CliError::internal(format!(
                    "{what} (this is a bug in terrane; please report it)"
                )))
            })
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let label = match e.fault {
                cli::common::Fault::User => "error",
                cli::common::Fault::Internal => "internal error",
            };
            eprintln!("{label}: {}", e.one_line());
            ExitCode::from(e.exit_code())
        }
    }
}
