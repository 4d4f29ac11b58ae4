//! What can be wrong with a `.daa` file.

use crate::units::Dimension;

/// A reason a `.daa` text cannot be read. Every variant carries the 1-based
/// number of the line at fault (for [`DaaError::Empty`], the last line of the
/// text, or 1 when there is none).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DaaError {
    /// No header line: the text is empty or holds only blank and comment lines.
    #[error("line {line}: empty file: no header line naming the columns")]
    Empty {
        /// Last line of the text (1 when it has none).
        line: usize,
    },
    /// A header (and units line) but no data row.
    #[error("line {line}: empty file: a header but no data rows")]
    NoData {
        /// Last line of the text.
        line: usize,
    },
    /// The header lacks a column (or group of columns) that is required.
    #[error("line {line}: missing required column: {what}")]
    MissingColumn {
        /// Line of the header.
        line: usize,
        /// Which column or columns are needed.
        what: String,
    },
    /// A unit on the units line is not known.
    #[error("line {line}: unknown unit `{unit}` for column `{column}`")]
    UnknownUnit {
        /// Line of the units line.
        line: usize,
        /// Column the unit belongs to.
        column: String,
        /// The unit as written.
        unit: String,
    },
    /// A unit on the units line measures the wrong thing for its column.
    #[error("line {line}: unit `{unit}` is {found} but column `{column}` needs {expected}")]
    WrongUnitKind {
        /// Line of the units line.
        line: usize,
        /// Column the unit belongs to.
        column: String,
        /// The unit as written.
        unit: String,
        /// What the unit measures.
        found: Dimension,
        /// What the column needs.
        expected: Dimension,
    },
    /// The units line gives more units than there are columns.
    #[error(
        "line {line}: the units line has {units} units but the header names {columns} columns"
    )]
    TooManyUnits {
        /// Line of the units line.
        line: usize,
        /// Number of units given.
        units: usize,
        /// Number of columns in the header.
        columns: usize,
    },
    /// A data row has fewer fields than the header has columns.
    #[error("line {line}: short row: {found} fields where the header names {expected} columns")]
    ShortRow {
        /// Line of the row.
        line: usize,
        /// Fields found.
        found: usize,
        /// Columns expected.
        expected: usize,
    },
    /// A field that must be a number is not one (or is not finite, or
    /// overflows once converted to SI).
    #[error("line {line}: column `{column}`: `{text}` is not a finite number")]
    BadNumber {
        /// Line of the row.
        line: usize,
        /// Column of the field.
        column: String,
        /// The field as written.
        text: String,
    },
    /// A `"` (same as the previous row) stands for the aircraft name on the
    /// first data row, where there is no previous name.
    #[error("line {line}: unknown aircraft: `\"` repeats the previous row's name but this is the first row")]
    UnknownAircraft {
        /// Line of the row.
        line: usize,
    },
    /// A `"` stands for a value on the first data row, where there is no
    /// previous value.
    #[error("line {line}: column `{column}`: `\"` repeats the previous row's value but this is the first row")]
    NothingToRepeat {
        /// Line of the row.
        line: usize,
        /// Column of the field.
        column: String,
    },
    /// The aircraft name field is empty.
    #[error("line {line}: empty aircraft name")]
    EmptyName {
        /// Line of the row.
        line: usize,
    },
    /// An aircraft has two rows at the same time.
    #[error("line {line}: aircraft `{aircraft}` already has a state at time {time_s} s")]
    DuplicateTime {
        /// Line of the second row.
        line: usize,
        /// Aircraft name.
        aircraft: String,
        /// The repeated time, s.
        time_s: f64,
    },
}

impl DaaError {
    /// The 1-based line number the error refers to.
    pub fn line(&self) -> usize {
        match self {
            DaaError::Empty { line }
            | DaaError::NoData { line }
            | DaaError::MissingColumn { line, .. }
            | DaaError::UnknownUnit { line, .. }
            | DaaError::WrongUnitKind { line, .. }
            | DaaError::TooManyUnits { line, .. }
            | DaaError::ShortRow { line, .. }
            | DaaError::BadNumber { line, .. }
            | DaaError::UnknownAircraft { line }
            | DaaError::NothingToRepeat { line, .. }
            | DaaError::EmptyName { line }
            | DaaError::DuplicateTime { line, .. } => *line,
        }
    }
}

/// A failure to read a `.daa` file from disk: the file could not be read, or
/// its text is not a valid `.daa` text.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The text is not a valid `.daa` text.
    #[error("{path}: {source}")]
    Parse {
        /// The path as given.
        path: String,
        /// What is wrong, with its line.
        source: DaaError,
    },
}
