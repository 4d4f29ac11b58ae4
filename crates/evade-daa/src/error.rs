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
    /// A data row has more fields than the header has columns (the extra
    /// fields would otherwise be silently dropped, or shift a column).
    #[error("line {line}: long row: {found} fields where the header names {expected} columns")]
    LongRow {
        /// Line of the row.
        line: usize,
        /// Fields found.
        found: usize,
        /// Columns expected.
        expected: usize,
    },
    /// The header names one column twice (case-insensitively, or under two
    /// spellings of one quantity such as `sx` and `east`).
    #[error("line {line}: column `{column}` is given twice (fields {first} and {second})")]
    DuplicateColumn {
        /// Line of the header.
        line: usize,
        /// The column as first written.
        column: String,
        /// 1-based field number of its first occurrence.
        first: usize,
        /// 1-based field number of the second.
        second: usize,
    },
    /// The header gives one quantity in two incompatible forms (geodetic and
    /// Euclidean positions, Cartesian and polar velocities, `sz` and `alt`).
    #[error("line {line}: conflicting columns: {what}")]
    ConflictingColumns {
        /// Line of the header.
        line: usize,
        /// Which columns conflict and why.
        what: String,
    },
    /// A finite number outside the physical-sanity bounds of its column (see
    /// [`crate::limits`]).
    #[error("line {line}, field {field} (`{column}`): `{text}` is out of range: {bound}")]
    OutOfRange {
        /// Line of the row.
        line: usize,
        /// Column of the field.
        column: String,
        /// 1-based field number.
        field: usize,
        /// The field as written.
        text: String,
        /// The bound it breaks, in words.
        bound: String,
    },
    /// The bytes are not UTF-8 text.
    #[error("line {line}, byte {byte}: invalid UTF-8 (the file must be UTF-8 or ASCII text)")]
    InvalidUtf8 {
        /// Line of the first invalid byte.
        line: usize,
        /// 1-based byte offset of it within its line.
        byte: usize,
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
            | DaaError::DuplicateTime { line, .. }
            | DaaError::LongRow { line, .. }
            | DaaError::DuplicateColumn { line, .. }
            | DaaError::ConflictingColumns { line, .. }
            | DaaError::OutOfRange { line, .. }
            | DaaError::InvalidUtf8 { line, .. } => *line,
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

/// Why an encounter cannot be replayed as an ownship against intruders.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EncounterError {
    /// The file names one aircraft only.
    #[error("the file has one aircraft only (`{ownship}`): a replay needs an ownship and at least one intruder")]
    NoIntruder {
        /// The ownship's name.
        ownship: String,
    },
    /// No intruder state can be paired with any ownship state (no common
    /// time, or none within the intruder timing's age limit).
    #[error("no intruder has a state at any of the ownship's times ({ownship}: {first_s} s to {last_s} s){hint}")]
    NoCommonTime {
        /// The ownship's name.
        ownship: String,
        /// The ownship's first time, s.
        first_s: f64,
        /// The ownship's last time, s.
        last_s: f64,
        /// A hint at the option that would pair them, or empty.
        hint: String,
    },
}
