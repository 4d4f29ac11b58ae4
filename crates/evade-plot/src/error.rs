//! The error type.

use std::fmt;

/// Why a figure could not be rendered or written.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// The requested canvas is empty or too large.
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// The output path has no file name.
    InvalidPath(std::path::PathBuf),
    /// Reading or writing a file failed.
    Io(std::io::Error),
    /// The drawing backend reported an error.
    Draw(String),
    /// PNG encoding failed.
    Encode(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::InvalidSize { width, height } => {
                write!(f, "invalid canvas size {width}x{height}")
            }
            PlotError::InvalidPath(p) => write!(f, "output path {} has no file name", p.display()),
            PlotError::Io(e) => write!(f, "i/o error: {e}"),
            PlotError::Draw(e) => write!(f, "drawing failed: {e}"),
            PlotError::Encode(e) => write!(f, "png encoding failed: {e}"),
        }
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PlotError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for PlotError {
    fn from(e: std::io::Error) -> Self {
        PlotError::Io(e)
    }
}

/// Converts any backend error into [`PlotError::Draw`].
pub(crate) fn draw_err<E: fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}
