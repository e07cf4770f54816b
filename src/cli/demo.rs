//! `terrane demo`: triangulate the built-in demo sites with every back end
//! (or one), check the results exactly and print their statistics.

use terrane::delaunay::Backend;

use super::common::{CliError, Context};

/// Arguments of `terrane demo`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  terrane demo\n  terrane demo --sites 20000 --backend pure")]
pub struct Args {
    /// Number of demo sites.
    #[arg(long, default_value_t = 200_000)]
    pub sites: usize,
    /// Back end: `all`, `pure`, `pure-par` or `cgal` (native builds).
    #[arg(long, default_value = "all")]
    pub backend: String,
}

/// Runs `terrane demo`.
pub fn run(args: Args, _ctx: &Context) -> Result<(), CliError> {
    let backends = if args.backend == "all" {
        Backend::all()
    } else if let Some(b) = Backend::from_name(&args.backend) {
        vec![b]
    } else {
        let names: Vec<&str> = Backend::all().iter().map(|b| b.name()).collect();
        return Err(CliError::user(format!(
            "unknown back end `{}`; this build has: all, {}",
            args.backend,
            names.join(", ")
        )));
    };
    let report = terrane::demo::run(&terrane::demo::demo_sites(args.sites), &backends)
        .map_err(CliError::user)?;
    // The report is the demo's output: printed even with --quiet, which
    // only hides progress.
    print!("{report}");
    if report.agree {
        Ok(())
    } else {
        Err(CliError::internal("the back ends disagree"))
    }
}
