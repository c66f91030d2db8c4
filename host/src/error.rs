//! Errors of the command line: bad input (exit code 2) or internal failure (exit code 1).

use std::fmt;

/// A failure the CLI reports on stderr before exiting.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CliError {
    /// The user's input is wrong: names the file (or line) and field. Exit code 2.
    Input(String),
    /// fixel itself failed (numerical failure, I/O on output). Exit code 1.
    Internal(String),
    /// Stopped by SIGINT, SIGTERM or SIGHUP after cleaning up. Exit code 130.
    Interrupted(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Internal(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
    /// Prefixes the message with a location (file, line).
    pub fn at(self, place: &str) -> Self {
        match self {
            CliError::Input(m) => CliError::Input(format!("{place}: {m}")),
            CliError::Internal(m) => CliError::Internal(format!("{place}: {m}")),
            CliError::Interrupted(m) => CliError::Interrupted(format!("{place}: {m}")),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => write!(f, "bad input: {m}"),
            CliError::Internal(m) => write!(f, "internal error: {m}"),
            CliError::Interrupted(m) => write!(f, "interrupted: {m}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<crate::geom::PolygonError> for CliError {
    fn from(e: crate::geom::PolygonError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<crate::rigid::grasp::GraspError> for CliError {
    fn from(e: crate::rigid::grasp::GraspError) -> Self {
        use crate::rigid::grasp::GraspError as E;
        match &e {
            E::Invalid(m) => CliError::Input(m.clone()),
            E::Numerical(_) => CliError::Internal(e.to_string()),
        }
    }
}

impl From<crate::service::ServiceError> for CliError {
    fn from(e: crate::service::ServiceError) -> Self {
        match e {
            crate::service::ServiceError::Domain(_)
            | crate::service::ServiceError::AlreadyServing(_) => CliError::Input(e.to_string()),
            crate::service::ServiceError::Ipc(_) => CliError::Internal(e.to_string()),
        }
    }
}

impl From<crate::fem::FemError> for CliError {
    fn from(e: crate::fem::FemError) -> Self {
        CliError::Internal(e.to_string())
    }
}

impl From<crate::fem::mesh::MeshError> for CliError {
    fn from(e: crate::fem::mesh::MeshError) -> Self {
        match e {
            crate::fem::mesh::MeshError::RefinementIncomplete => CliError::Internal(e.to_string()),
            e => CliError::Input(e.to_string()),
        }
    }
}

impl From<crate::sheet::SheetError> for CliError {
    fn from(e: crate::sheet::SheetError) -> Self {
        use crate::sheet::SheetError as E;
        match e {
            E::Invalid { .. } | E::Polygon(_) | E::Material(_) | E::TooLarge { .. } => {
                CliError::Input(e.to_string())
            }
            E::Mesh(m) => m.into(),
            E::Fem(f) => f.into(),
            E::NoPrimaryModelled => CliError::Internal(e.to_string()),
        }
    }
}

impl From<crate::deform::DeformError> for CliError {
    fn from(e: crate::deform::DeformError) -> Self {
        use crate::deform::DeformError as E;
        match e {
            E::Material(p) => p.into(),
            E::Mesh(m) => m.into(),
            E::Fem(f) => f.into(),
            E::PadWidth(_)
            | E::StrainRadius(_)
            | E::PadLongerThanBoundary { .. }
            | E::NotAdmissible(..)
            | E::NoPositivePair
            | E::OffBoundary { .. }
            | E::TooLarge { .. }
            | E::ConvergeTooLarge { .. }
            | E::NoMeshSize => CliError::Input(e.to_string()),
        }
    }
}

impl From<crate::part::PartError> for CliError {
    fn from(e: crate::part::PartError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<crate::elastic::analysis::ElasticError> for CliError {
    fn from(e: crate::elastic::analysis::ElasticError) -> Self {
        use crate::elastic::analysis::ElasticError as E;
        match e {
            E::Invalid(m) => CliError::Input(m),
            e => CliError::Internal(e.to_string()),
        }
    }
}

impl From<crate::regions::report::RegionsError> for CliError {
    fn from(e: crate::regions::report::RegionsError) -> Self {
        use crate::regions::report::RegionsError as E;
        match e {
            E::NothingCertified => CliError::Internal(e.to_string()),
            e => CliError::Input(e.to_string()),
        }
    }
}

/// Shorthand for an input error.
pub fn input_err(msg: impl Into<String>) -> CliError {
    CliError::Input(msg.into())
}
