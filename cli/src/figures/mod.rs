//! The paper's PD-controller figures, built from core results with [`crate::plot`].

pub mod beyond;
pub mod fig4;
pub mod fig5;
pub mod learning;
pub mod terrain;

use crate::error::CliError;
use crate::plot::PlotError;

/// A plotting failure as a runtime error.
pub(crate) fn plot_error(e: PlotError) -> CliError {
    CliError::Runtime(e.to_string())
}
