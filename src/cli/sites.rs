//! `terrane sites`: discretise a project's observations into coloured
//! Voronoi sites.

use std::path::PathBuf;

use terrane::Project;

use super::common::{CliError, Context};

/// Arguments of `terrane sites`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  terrane sites project.toml -o sites.csv")]
pub struct Args {
    /// The project file (TOML; see docs/project-file.md).
    pub project: PathBuf,
    /// The CSV file to write.
    #[arg(
        short,
        long = "out",
        visible_alias = "output",
        default_value = "sites.csv"
    )]
    pub out: PathBuf,
}

/// Runs `terrane sites`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let d = Project::open(&args.project)?.sites()?;
    terrane::discretize::write_sites_csv(&args.out, &d.sites, &d.formations)
        .map_err(CliError::user)?;
    if !ctx.quiet {
        print!(
            "{} sites written to {}\n{}\n{}",
            d.sites.len(),
            args.out.display(),
            d.report.display_with(&d.formations, &d.sites),
            d.interpolation.display(&d.formations)
        );
    }
    Ok(())
}
