//! The two shapes of a system's check errors: about the SSD at `path` in general, or about one
//! of its connections (named `a.x -> b.u`).

use std::path::Path;

use crate::error::MasterError;

pub(crate) fn ssd_error(path: &Path, message: impl Into<String>) -> MasterError {
    MasterError::Ssd {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

pub(crate) fn connection_error(path: &Path, connection: String, message: String) -> MasterError {
    MasterError::BadConnection {
        path: path.to_path_buf(),
        connection,
        message,
    }
}
