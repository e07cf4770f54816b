//! What every subcommand shares: the global flags, the error type that
//! decides the exit code, and the rayon pool set from `--threads`.

use std::fmt;

/// Flags accepted by every subcommand (before or after its name).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GlobalArgs {
    /// Print nothing but errors (no progress bars, no reports).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// More detail (repeat for even more).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Worker threads for parallel steps (default: one per core).
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
}

/// What a subcommand sees of the global flags.
#[derive(Clone, Copy, Debug, Default)]
pub struct Context {
    /// `--quiet`.
    pub quiet: bool,
    /// `-v` count.
    pub verbose: u8,
}

impl Context {
    /// The context of the parsed global flags.
    pub fn new(g: &GlobalArgs) -> Context {
        Context {
            quiet: g.quiet,
            verbose: g.verbose,
        }
    }

    /// Prints a report line on stdout unless `--quiet`.
    pub fn say(&self, text: impl fmt::Display) {
        if !self.quiet {
            println!("{text}");
        }
    }
}

/// The native format a command writing a model next to `model` keeps:
/// JSON when the input is a `.json` file or a directory holding
/// `model.json` (and no `model.bin`), binary (the default) otherwise.
pub fn input_format(model: &std::path::Path) -> terrane::model_file::NativeFormat {
    use terrane::model_file::{model_path, NativeFormat};
    if NativeFormat::from_path(model) == Some(NativeFormat::Json)
        || (model_path(model, NativeFormat::Json).is_file()
            && !model_path(model, NativeFormat::Binary).is_file())
    {
        NativeFormat::Json
    } else {
        NativeFormat::Binary
    }
}

/// Sets up the global rayon pool for `--threads`.
pub fn init_threads(threads: Option<usize>) -> Result<(), CliError> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(CliError::user("--threads: must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| CliError::internal(format!("cannot start {n} threads: {e}")))?;
    }
    Ok(())
}

/// Whose fault a failure is: it picks the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Bad input, a missing file, a full disk: exit 1.
    User,
    /// A bug in terrane (an invariant broken on valid input): exit 2.
    Internal,
}

/// A subcommand's failure: one line for stderr, and an exit code.
#[derive(Debug)]
pub struct CliError {
    /// User or internal.
    pub fault: Fault,
    /// The message (names the file and line where there is one).
    pub message: String,
}

impl CliError {
    /// A user error (exit 1).
    pub fn user(message: impl fmt::Display) -> CliError {
        CliError {
            fault: Fault::User,
            message: message.to_string(),
        }
    }

    /// An internal error (exit 2).
    pub fn internal(message: impl fmt::Display) -> CliError {
        CliError {
            fault: Fault::Internal,
            message: message.to_string(),
        }
    }

    /// The process exit code: 1 for user errors, 2 for internal ones.
    pub fn exit_code(&self) -> u8 {
        match self.fault {
            Fault::User => 1,
            Fault::Internal => 2,
        }
    }

    /// The message on one line (error chains of several lines are joined).
    pub fn one_line(&self) -> String {
        let joined: Vec<&str> = self
            .message
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        joined.join("; ")
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.one_line())
    }
}

/// Library errors the user can fix convert to user errors.
macro_rules! user_errors {
    ($($t:ty),*) => {$(
        impl From<$t> for CliError {
            fn from(e: $t) -> CliError {
                CliError::user(e)
            }
        }
    )*};
}
user_errors!(
    terrane::model_file::NativeError,
    terrane::io::export::ExportError,
    terrane::io::ReadError,
    terrane::gravity::GravityError
);

/// The back end named on the command line, or a user error listing the
/// available ones.
pub fn backend(name: &str) -> Result<terrane::delaunay::Backend, CliError> {
    use terrane::delaunay::Backend;
    Backend::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Backend::all().iter().map(|b| b.name()).collect();
        CliError::user(format!(
            "unknown back end `{name}`; this build has: {}",
            names.join(", ")
        ))
    })
}

/// The pipeline's errors: the user's data or options (exit 1) unless it
/// is a broken invariant or a guarantee the code failed to keep (exit 2).
impl From<terrane::Error> for CliError {
    fn from(e: terrane::Error) -> CliError {
        use terrane::reconstruct::ReconstructError as R;
        use terrane::smooth::SmoothError;
        use terrane::Error as E;
        match &e {
            E::Invalid(_) | E::SmoothingRefused { .. } => CliError::internal(e),
            E::Reconstruct(R::Edit(_) | R::Invalid(_) | R::Internal(_)) => CliError::internal(e),
            E::Smooth(SmoothError::Config(_)) => CliError::user(e),
            E::Smooth(_) => CliError::internal(e),
            _ => CliError::user(e),
        }
    }
}

/// Creates the output directory `dir` (and its parents), or says why not.
pub fn create_out_dir(dir: &std::path::Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::user(format!(
            "{}: cannot create the output directory: {e}",
            dir.display()
        ))
    })
}
