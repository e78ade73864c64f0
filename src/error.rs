//! The library's error type and the process exit codes the CLI documents.

use crate::circuit::module::ModuleError;
use crate::kicad::cli::CliError;
use crate::mesh::MeshError;
use crate::rules::RulesError;
use crate::support::SupportError;
use crate::unfold::UnfoldError;

/// Why a run failed. New stages add variants, so a match needs a `_` arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    Unfold(#[from] UnfoldError),
    #[error(transparent)]
    Support(#[from] SupportError),
    #[error(transparent)]
    Write(#[from] crate::output::OutputError),
    #[error(transparent)]
    Kicad(#[from] CliError),
    #[error(transparent)]
    Circuit(#[from] crate::circuit::solve::SolveError),
    #[error(transparent)]
    Panel(#[from] crate::panel::PanelError),
    #[error(transparent)]
    Rules(#[from] crate::rules::RulesError),
    #[error(transparent)]
    Feeds(#[from] crate::feeds::FeedError),
    /// A `--module FILE` that cannot be read or parsed (exit 3) or describes a module that
    /// cannot be (exit 2).
    #[error("--module {name}: {source}")]
    Module {
        name: String,
        source: crate::circuit::module::ModuleError,
    },
    #[error("the fold-back check failed: {0}")]
    FoldBack(String),
    #[error(
        "DRC found {violations} violations and {unconnected} unconnected items (report: {report})"
    )]
    DrcFailed {
        violations: usize,
        unconnected: usize,
        report: String,
    },
    /// A bad option value or combination (exit 2).
    #[error("{0}")]
    Options(String),
    /// A bug: something the code itself guarantees did not hold (exit 1).
    #[error("internal error: {0} (a bug: please report)")]
    Internal(String),
}

/// Process exit codes of `pcbend` and `pcbend light` (also in the README).
pub mod exit {
    pub const OK: i32 = 0;
    /// Bug or unexpected failure.
    pub const INTERNAL: i32 = 1;
    /// Bad command line (clap's own code) or option value.
    pub const USAGE: i32 = 2;
    /// Input file missing, unreadable, unknown format or unparsable (`pcbend light`: the LED
    /// map or the shader file).
    pub const INPUT: i32 = 3;
    /// The mesh is invalid (degenerate, non-manifold, ...).
    pub const MESH: i32 = 4;
    /// The mesh is valid but cannot become a board: too small for its hinges (scale
    /// suggested), the connector does not fit, or too large for any panel.
    pub const INCOMPATIBLE: i32 = 5;
    /// An output file could not be written (`pcbend light`: or a device could not be sent to).
    pub const OUTPUT: i32 = 6;
    /// KiCad is needed (--drc, --fab) but not installed, or kicad-cli failed.
    pub const KICAD: i32 = 7;
    /// DRC ran and reported violations or unconnected items.
    pub const DRC: i32 = 8;
    /// `pcbend light`: the shader has a syntax or runtime error (batch and preview modes; live
    /// mode keeps the last good shader running).
    pub const SHADER: i32 = 9;

    /// Prints a command-line parse error, or the help or version it stands for, and gives
    /// its code: USAGE for an error, OK for `--help` and `--version`.
    #[cfg(feature = "cli")]
    pub fn of_clap(e: &clap::Error) -> i32 {
        let _ = e.print();
        if e.use_stderr() { USAGE } else { OK }
    }
}

impl Error {
    /// The line the command line prints for this error on stderr; the web page shows the
    /// same line (its test compares them word for word).
    pub fn line(&self) -> String {
        format!("pcbend: error: {self}")
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Mesh(m) => match m {
                MeshError::Io { .. }
                | MeshError::UnknownFormat { .. }
                | MeshError::Parse { .. } => exit::INPUT,
                MeshError::BadScale { .. } => exit::USAGE,
                MeshError::FacesTooClose { .. } => exit::INCOMPATIBLE,
                _ => exit::MESH,
            },
            Error::Unfold(u) => match u {
                UnfoldError::BadOption { .. } | UnfoldError::NoSuchFace { .. } => exit::USAGE,
                UnfoldError::FoldedBack { .. } => exit::MESH,
                UnfoldError::Internal(_) => exit::INTERNAL,
                UnfoldError::HingeTooShort { .. }
                | UnfoldError::FaceTooSmall { .. }
                | UnfoldError::FaceTooLargeForBoard { .. }
                | UnfoldError::TooLarge { .. } => exit::INCOMPATIBLE,
            },
            Error::Support(SupportError::ShellOnOpenMesh | SupportError::BadOption(_)) => {
                exit::USAGE
            }
            Error::Support(_) => exit::INCOMPATIBLE,
            Error::Circuit(_) => exit::INCOMPATIBLE,
            Error::Panel(_) => exit::INCOMPATIBLE,
            Error::Feeds(crate::feeds::FeedError::Unreachable { .. }) => exit::INCOMPATIBLE,
            Error::Feeds(_) => exit::USAGE,
            Error::Rules(RulesError::Read { .. } | RulesError::Parse { .. }) => exit::INPUT,
            Error::Rules(_) => exit::USAGE,
            Error::Module { source, .. } => match source {
                ModuleError::Io { .. } | ModuleError::Json { .. } => exit::INPUT,
                ModuleError::Invalid { .. } => exit::USAGE,
            },
            Error::Write(_) => exit::OUTPUT,
            Error::Kicad(_) => exit::KICAD,
            Error::FoldBack(_) => exit::INTERNAL,
            Error::DrcFailed { .. } => exit::DRC,
            Error::Options(_) => exit::USAGE,
            Error::Internal(_) => exit::INTERNAL,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn internal_and_too_large_have_their_documented_codes() {
        assert_eq!(Error::Internal("x".into()).exit_code(), exit::INTERNAL);
        let e: Error = UnfoldError::TooLarge {
            size: 1e11,
            max: crate::unfold::MAX_PANEL_MM,
        }
        .into();
        assert_eq!(e.exit_code(), exit::INCOMPATIBLE);
    }
}
