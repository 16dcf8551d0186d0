//! The one error type of the crate.
//!
//! A variant's message says what went wrong in one line; where another error caused it, that
//! error is its [`source`](std::error::Error::source), not repeated in the message (error
//! reports that follow the chain, such as `anyhow`'s `{:#}`, print both).

use std::path::PathBuf;

/// Everything that can go wrong with a campaign, its files or its samples.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The campaign text is not TOML of the campaign format (syntax, an unknown key, a type).
    #[error("invalid campaign file")]
    Toml(#[from] toml::de::Error),
    /// The campaign breaks a rule of the format (the message names it).
    #[error("{0}")]
    Invalid(String),
    /// An error about one file of the campaign (the campaign file, a results directory).
    #[error("in {}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What went wrong in it.
        source: Box<CampaignError>,
    },
    /// A file or directory could not be read, written, listed or removed.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// `read`, `create`, `write`, `sync`, `rename into place`, `list` or `remove`.
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// A file does not hold what it should (JSON that does not parse as its record).
    #[error("{} is not {what}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What it should be (`a campaign manifest`, `a state file`, …).
        what: &'static str,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// A directory read as campaign results has no manifest.
    #[error("{} has no {manifest}: not a campaign results directory", dir.display())]
    NotResults {
        /// The directory.
        dir: PathBuf,
        /// The manifest's file name.
        manifest: &'static str,
    },
    /// A results directory holds results of an incompatible campaign (the message says how
    /// they differ and what to do).
    #[error("{0}")]
    Incompatible(String),
    /// A record could not be serialised.
    #[error("cannot serialise a record")]
    Serialise(#[from] serde_json::Error),
    /// A default table could not be turned into TOML.
    #[error("cannot serialise a default table")]
    TomlSerialise(#[from] toml::ser::Error),
    /// The physics refused a value (criterion, solver settings, thresholds) or a run failed.
    #[error(transparent)]
    Fracture(#[from] fracture::FractureError),
    /// The lattice refused a size or sides name.
    #[error(transparent)]
    Lattice(#[from] lattice::LatticeError),
    /// The beam constants are invalid.
    #[error(transparent)]
    Fem(#[from] beam_fem::FemError),
    /// A sample's run stopped before the cube split (it has no result).
    #[error("the run stopped before the cube split")]
    NotSplit,
    /// A worker thread's pool could not be built.
    #[error("cannot build a worker thread pool")]
    Pool(#[from] rayon::ThreadPoolBuildError),
}

impl CampaignError {
    /// An [`CampaignError::Io`] error.
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        Self::Io {
            action,
            path: path.into(),
            source,
        }
    }

    /// This error, about `path`.
    pub(crate) fn in_file(self, path: impl Into<PathBuf>) -> Self {
        Self::InFile {
            path: path.into(),
            source: Box::new(self),
        }
    }

    /// The message and those of its sources, `: `-separated, in one line (what a warning or
    /// a failed sample's report shows; `anyhow`'s `{:#}` prints the same).
    pub fn chain(&self) -> String {
        let mut out = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(s) = source {
            out.push_str(": ");
            out.push_str(&s.to_string());
            source = s.source();
        }
        out
    }
}

/// A [`CampaignError::Invalid`] unless `cond` holds.
macro_rules! ensure {
    ($cond:expr, $($arg:tt)+) => {
        if !$cond {
            return Err($crate::CampaignError::Invalid(format!($($arg)+)));
        }
    };
}
pub(crate) use ensure;

/// The crate's result type.
pub type Result<T, E = CampaignError> = std::result::Result<T, E>;
