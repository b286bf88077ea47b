//! The figure set of the reproduction (filled in once `figures` lands).

use crate::StudyError;
use crate::reproduce::Cell;
use std::path::{Path, PathBuf};

pub(crate) fn write_study_figures(
    _cells: &[Cell],
    _dir: &Path,
    _written: &mut Vec<PathBuf>,
) -> Result<Vec<(String, String)>, StudyError> {
    Ok(Vec::new())
}
