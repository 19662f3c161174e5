//! Error types of the library. Every error caused by user input names what was wrong and where.

use std::fmt;

/// Where a model description came from: a file path or a built-in name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A model file given by the user.
    File(String),
    /// A model of the built-in catalogue.
    BuiltIn(String),
    /// A model given as a string (tests, library callers).
    Text,
    /// A reference given on the command line that names no model.
    Argument,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File(path) => write!(f, "{path}"),
            Origin::BuiltIn(name) => write!(f, "built-in model '{name}'"),
            Origin::Text => write!(f, "model text"),
            Origin::Argument => write!(f, "command line"),
        }
    }
}

/// An invalid vehicle model: the message names the origin, the item and the reason.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ModelError {
    /// The TOML could not be parsed or does not match the model format.
    #[error("{origin}: {message}")]
    Parse {
        /// Where the model came from.
        origin: Origin,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A semantic error in one item of the model.
    #[error("{origin}: {item}: {reason}")]
    Invalid {
        /// Where the model came from.
        origin: Origin,
        /// The offending item, e.g. `element 'front_left_tyre'`.
        item: String,
        /// What is wrong with it and, where useful, what to do.
        reason: String,
    },
}

/// Errors of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An invalid vehicle model.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Invalid input data (a measurement or profile file): the message names the file, line and
    /// column.
    #[error("{0}")]
    Data(String),
    /// A request that cannot be carried out as asked (speed ≤ 0, unknown parameter set, …).
    #[error("{0}")]
    InvalidRequest(String),
    /// A numerical failure that is not the user's fault (e.g. an eigen-decomposition that did not
    /// converge).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Reading or writing a file or stream failed; `what` names it (a path, "standard output").
    #[error("{what}: {source}")]
    Io {
        /// The file or stream.
        what: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

impl Error {
    /// True when the error was caused by the caller's input (the CLI exits with code 2).
    pub fn is_bad_input(&self) -> bool {
        use std::io::ErrorKind as K;
        match self {
            Error::Model(_) | Error::InvalidRequest(_) | Error::Data(_) => true,
            Error::Numerical(_) => false,
            // A path that cannot be used is the caller's to fix; a full disk or a failing device
            // is not.
            Error::Io { source, .. } => matches!(
                source.kind(),
                K::NotFound
                    | K::PermissionDenied
                    | K::IsADirectory
                    | K::NotADirectory
                    | K::AlreadyExists
                    | K::InvalidInput
                    | K::InvalidFilename
                    | K::ReadOnlyFilesystem
            ),
        }
    }

    /// An I/O error on `what` (a path or a stream name).
    pub fn io(what: impl std::fmt::Display, source: std::io::Error) -> Self {
        Error::Io {
            what: what.to_string(),
            source,
        }
    }
}
