//! Measured time histories for `frfsweep estimate`, and atomic writers for
//! numeric tables.
//!
//! # Accepted files
//!
//! * **CSV** (`.csv`): the first row is a header naming the columns; every
//!   further row holds one sample of every column. Fields are separated by
//!   commas; surrounding whitespace is trimmed; blank lines are skipped.
//!   Every cell must parse as a finite `f64` (`1`, `-2.5`, `3e-4`; `nan` and
//!   `inf` are rejected with their line). Units are whatever the file's
//!   columns hold; `frfsweep` takes them as SI (s, m, m/s², N, …).
//! * **NumPy** (`.npy`): a 2-D array of shape `[samples, columns]` (C or
//!   Fortran order) whose columns are named by their index, `"0"`, `"1"`, …;
//!   or a 1-D array of shape `[samples]`, a single column `"0"`. The dtype
//!   may be `f8`, `f4`, `i8` or `i4` (either byte order); values are
//!   converted to `f64` and must be finite.
//! * **MATLAB** (`.mat`, Level 5 / v7 as `save` writes by default, compressed or not): every
//!   real numeric vector variable (`n x 1` or `1 x n`) is a column named by the variable; an
//!   `n x k` matrix `data` gives columns `data_1` .. `data_k` (MATLAB's column numbers); 1 x 1
//!   variables (a saved `fs`) are not columns. Values are converted to `f64` and must be
//!   finite. v7.3 files (HDF5) are not read: `save -v7` writes one this reads.
//!
//! Line numbers in errors are 1-based lines of the file (the header is line
//! 1); `.npy` positions are 0-based sample (row) indices.
//!
//! # Writing
//!
//! [`write_csv_atomic`], [`write_npy_1d_atomic`] and [`write_npy_2d_atomic`]
//! write to `<name>.tmp` in the destination's directory, `fsync` it, and
//! rename it over `<name>`, so a reader never sees a half-written file.

use std::fmt;
use std::fs::{self, File};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Why a time history could not be read or a table written.
#[derive(Debug, thiserror::Error)]
pub enum TimeseriesError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file extension is none of `.csv`, `.npy`, `.mat`.
    #[error("{}: unsupported file type (expected a .csv, .npy or .mat file)", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file holds nothing, not even a header.
    #[error("{}: the file is empty (expected a header row naming the columns)", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// There is a header but no sample.
    #[error("{}: no data rows (0 samples)", path.display())]
    NoData {
        /// The file.
        path: PathBuf,
    },
    /// A column was asked for that the file does not have.
    #[error(
        "{source_name}: no column named {name:?}; available columns: {}",
        ListNames(available)
    )]
    MissingColumn {
        /// The file (or other source) name.
        source_name: String,
        /// The requested column.
        name: String,
        /// The columns there are.
        available: Vec<String>,
    },
    /// Two header cells have the same name.
    #[error("{}: duplicate column name {name:?} in the header", path.display())]
    DuplicateColumn {
        /// The file.
        path: PathBuf,
        /// The repeated name.
        name: String,
    },
    /// A cell is not a number.
    #[error("{}: line {line}, column {column:?}: {value:?} is not a number", path.display())]
    NonNumeric {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file.
        line: u64,
        /// Column name.
        column: String,
        /// The cell text.
        value: String,
    },
    /// A cell is NaN or infinite.
    #[error("{}: line {line}, column {column:?}: non-finite value {value:?}", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file.
        line: u64,
        /// Column name.
        column: String,
        /// The cell text.
        value: String,
    },
    /// A `.npy` element is NaN or infinite.
    #[error(
        "{}: sample (row) {row}, column {column:?}: non-finite value {value}",
        path.display()
    )]
    NonFiniteNpy {
        /// The file.
        path: PathBuf,
        /// 0-based sample index.
        row: usize,
        /// Column name (its index).
        column: String,
        /// The value.
        value: f64,
    },
    /// A CSV row has more or fewer cells than the header: the columns would
    /// have unequal lengths.
    #[error(
        "{}: line {line} has {found} fields but the header has {expected}: \
         columns of unequal length",
        path.display()
    )]
    RaggedRow {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file.
        line: u64,
        /// Number of header fields.
        expected: usize,
        /// Number of fields on this line.
        found: usize,
    },
    /// Columns handed to a constructor or writer differ in length.
    #[error(
        "columns of unequal length: column {name:?} has {len} samples, column {first:?} has {expected}"
    )]
    UnequalLengths {
        /// The first column's name.
        first: String,
        /// Its length.
        expected: usize,
        /// The differing column.
        name: String,
        /// Its length.
        len: usize,
    },
    /// The number of names does not match the number of columns.
    #[error("{names} column names for {columns} columns")]
    NameCount {
        /// Names given.
        names: usize,
        /// Columns given.
        columns: usize,
    },
    /// The CSV could not be parsed (e.g. invalid UTF-8, bad quoting).
    #[error("{}: line {line}: CSV error: {message}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line, 0 if unknown.
        line: u64,
        /// What the CSV reader said.
        message: String,
    },
    /// The `.mat` file or one of its variables is not usable.
    #[error("{}: unusable .mat file: {message}", path.display())]
    Mat {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The `.npy` header, shape or dtype is not usable.
    #[error("{}: unusable .npy file: {message}", path.display())]
    Npy {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

struct ListNames<'a>(&'a [String]);

impl fmt::Display for ListNames<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("(none)");
        }
        for (i, n) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{n:?}")?;
        }
        Ok(())
    }
}

/// Named columns of equal length (samples).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    source: String,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// Columns with their names; all columns must have the same length.
    /// `source` names where they came from, for error messages.
    pub fn new(
        source: impl Into<String>,
        names: Vec<String>,
        columns: Vec<Vec<f64>>,
    ) -> Result<Self, TimeseriesError> {
        check_columns(&names, &columns)?;
        Ok(Self {
            source: source.into(),
            names,
            columns,
        })
    }

    /// Where the data came from (the file path).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The column names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of columns.
    pub fn n_columns(&self) -> usize {
        self.columns.len()
    }

    /// Number of samples (rows).
    pub fn n_samples(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// All columns, in file order.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }

    /// The column called `name`, or [`TimeseriesError::MissingColumn`]
    /// listing the available ones.
    pub fn column(&self, name: &str) -> Result<&[f64], TimeseriesError> {
        match self.names.iter().position(|n| n == name) {
            Some(i) => Ok(&self.columns[i]),
            None => Err(TimeseriesError::MissingColumn {
                source_name: self.source.clone(),
                name: name.to_string(),
                available: self.names.clone(),
            }),
        }
    }
}

fn check_columns<N: AsRef<str>, C: AsRef<[f64]>>(
    names: &[N],
    columns: &[C],
) -> Result<(), TimeseriesError> {
    if names.len() != columns.len() {
        return Err(TimeseriesError::NameCount {
            names: names.len(),
            columns: columns.len(),
        });
    }
    if let Some(first) = columns.first() {
        let expected = first.as_ref().len();
        for (n, c) in names.iter().zip(columns).skip(1) {
            if c.as_ref().len() != expected {
                return Err(TimeseriesError::UnequalLengths {
                    first: names[0].as_ref().to_string(),
                    expected,
                    name: n.as_ref().to_string(),
                    len: c.as_ref().len(),
                });
            }
        }
    }
    Ok(())
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> TimeseriesError + '_ {
    move |source| TimeseriesError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Load a `.csv` or `.npy` time history (chosen by extension; see the module
/// docs for the formats).
pub fn load(path: impl AsRef<Path>) -> Result<TimeSeries, TimeseriesError> {
    load_counted(path, &mut |_| {})
}

/// [`load`], calling `parsed(bytes)` as a CSV file's text is parsed, with the bytes parsed
/// since the last call (about every [`COUNT_BYTES`]; the calls sum to the file's size). Binary
/// formats are read in one go and report nothing.
pub fn load_counted(
    path: impl AsRef<Path>,
    parsed: &mut dyn FnMut(u64),
) -> Result<TimeSeries, TimeseriesError> {
    let path = path.as_ref();
    match extension(path).as_deref() {
        Some("csv") => {
            let file = File::open(path).map_err(io_err(path))?;
            read_csv_counted(BufReader::new(file), path, parsed)
        }
        Some("npy") => load_npy(path),
        Some("mat") => load_mat(path),
        _ => Err(TimeseriesError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Load a CSV file with a header row.
pub fn load_csv(path: impl AsRef<Path>) -> Result<TimeSeries, TimeseriesError> {
    let path = path.as_ref();
    let file = File::open(path).map_err(io_err(path))?;
    read_csv(BufReader::new(file), path)
}

/// Read CSV text with a header row from `reader`; `path` names it in errors.
pub fn read_csv<R: Read>(reader: R, path: impl AsRef<Path>) -> Result<TimeSeries, TimeseriesError> {
    read_csv_counted(reader, path, &mut |_| {})
}

/// Bytes of CSV text parsed between two calls of a [`load_counted`] callback.
pub const COUNT_BYTES: u64 = 1 << 20;

/// [`read_csv`], calling `parsed(bytes)` as the text is parsed (see [`load_counted`]).
pub fn read_csv_counted<R: Read>(
    mut reader: R,
    path: impl AsRef<Path>,
    parsed: &mut dyn FnMut(u64),
) -> Result<TimeSeries, TimeseriesError> {
    let path = path.as_ref();
    let mut text = Vec::new();
    reader.read_to_end(&mut text).map_err(io_err(path))?;
    // 1-based file line of a byte offset. (The csv reader's own line count
    // skips blank lines, so it is derived from the record's byte offset.)
    let newlines: Vec<usize> = text
        .iter()
        .enumerate()
        .filter_map(|(i, &b)| (b == b'\n').then_some(i))
        .collect();
    // A record's offset can point at blank lines the reader skipped before it.
    let line_of = |byte: u64| {
        let mut b = byte as usize;
        while b < text.len() && (text[b] == b'\n' || text[b] == b'\r') {
            b += 1;
        }
        newlines.partition_point(|&i| i < b) as u64 + 1
    };
    let csv_err = |e: csv::Error| {
        let line = e.position().map_or(0, |p| line_of(p.byte()));
        match e.into_kind() {
            csv::ErrorKind::Io(source) => TimeseriesError::Io {
                path: path.to_path_buf(),
                source,
            },
            kind => TimeseriesError::Csv {
                path: path.to_path_buf(),
                line,
                message: csv_kind_message(&kind),
            },
        }
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_slice());
    let header = rdr.headers().map_err(csv_err)?.clone();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(TimeseriesError::Empty {
            path: path.to_path_buf(),
        });
    }
    let names: Vec<String> = header.iter().map(str::to_string).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(TimeseriesError::DuplicateColumn {
                path: path.to_path_buf(),
                name: n.clone(),
            });
        }
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut record = csv::StringRecord::new();
    let mut reported = 0u64;
    while rdr.read_record(&mut record).map_err(csv_err)? {
        let byte = record.position().map_or(0, |p| p.byte());
        if byte >= reported + COUNT_BYTES {
            parsed(byte - reported);
            reported = byte;
        }
        let line = record.position().map_or(0, |p| line_of(p.byte()));
        if record.len() != names.len() {
            return Err(TimeseriesError::RaggedRow {
                path: path.to_path_buf(),
                line,
                expected: names.len(),
                found: record.len(),
            });
        }
        for ((cell, name), col) in record.iter().zip(&names).zip(&mut columns) {
            let v: f64 = cell.parse().map_err(|_| TimeseriesError::NonNumeric {
                path: path.to_path_buf(),
                line,
                column: name.clone(),
                value: cell.to_string(),
            })?;
            if !v.is_finite() {
                return Err(TimeseriesError::NonFinite {
                    path: path.to_path_buf(),
                    line,
                    column: name.clone(),
                    value: cell.to_string(),
                });
            }
            col.push(v);
        }
    }
    parsed((text.len() as u64).saturating_sub(reported));
    if columns[0].is_empty() {
        return Err(TimeseriesError::NoData {
            path: path.to_path_buf(),
        });
    }
    TimeSeries::new(path.display().to_string(), names, columns)
}

fn csv_kind_message(kind: &csv::ErrorKind) -> String {
    match kind {
        csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8: {err}"),
        other => format!("{other:?}"),
    }
}

/// Load a MATLAB `.mat` file (Level 5, compressed or not): see the module docs.
pub fn load_mat(path: impl AsRef<Path>) -> Result<TimeSeries, TimeseriesError> {
    use matfile::NumericData as D;
    let path = path.as_ref();
    let mat_err = |message: String| TimeseriesError::Mat {
        path: path.to_path_buf(),
        message,
    };
    let bytes = fs::read(path).map_err(io_err(path))?;
    if bytes.is_empty() {
        return Err(TimeseriesError::Empty {
            path: path.to_path_buf(),
        });
    }
    if bytes.get(512..520) == Some(&b"\x89HDF\r\n\x1a\n"[..]) {
        return Err(mat_err(
            "a v7.3 (HDF5) MAT-file; save it with `save(..., '-v7')`".into(),
        ));
    }
    let m = matfile::MatFile::parse(&bytes[..]).map_err(|e| {
        mat_err(format!(
            "not readable as a Level 5 MAT-file ({e:?}); the matfile crate (0.5) cannot \
                 parse int32 variables: save the columns as double (`x = double(x)` in MATLAB, \
                 `x.astype(float)` in numpy)"
        ))
    })?;
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for a in m.arrays() {
        let name = a.name().to_string();
        let size = a.size().clone();
        let real: Vec<f64> = match a.data() {
            D::Double { real, imag: None } => real.clone(),
            D::Single { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::Int8 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::UInt8 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::Int16 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::UInt16 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::Int32 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::UInt32 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::Int64 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            D::UInt64 { real, imag: None } => real.iter().map(|&v| v as f64).collect(),
            _ => {
                return Err(mat_err(format!(
                    "variable {name:?} is complex: give real columns"
                )))
            }
        };
        if real.len() <= 1 {
            continue;
        }
        let (rows, cols) = match size.as_slice() {
            [r, c] if *r == 1 || *c == 1 => (real.len(), 1),
            [r, c] => (*r, *c),
            s => {
                return Err(mat_err(format!(
                    "variable {name:?} has {} dimensions {s:?}: give vectors or a [samples, columns] matrix",
                    s.len()
                )))
            }
        };
        for c in 0..cols {
            // MATLAB stores column-major: column c is one run of `rows` values.
            let col = real[c * rows..(c + 1) * rows].to_vec();
            if let Some(r) = col.iter().position(|v| !v.is_finite()) {
                return Err(TimeseriesError::NonFiniteNpy {
                    path: path.to_path_buf(),
                    row: r,
                    column: name.clone(),
                    value: col[r],
                });
            }
            names.push(if cols == 1 {
                name.clone()
            } else {
                format!("{name}_{}", c + 1)
            });
            columns.push(col);
        }
    }
    if columns.is_empty() {
        return Err(TimeseriesError::NoData {
            path: path.to_path_buf(),
        });
    }
    TimeSeries::new(path.display().to_string(), names, columns)
}

/// Load a `.npy` file: 2-D `[samples, columns]` or 1-D `[samples]`.
pub fn load_npy(path: impl AsRef<Path>) -> Result<TimeSeries, TimeseriesError> {
    let path = path.as_ref();
    let npy_err = |message: String| TimeseriesError::Npy {
        path: path.to_path_buf(),
        message,
    };
    let meta = fs::metadata(path).map_err(io_err(path))?;
    if meta.len() == 0 {
        return Err(TimeseriesError::Empty {
            path: path.to_path_buf(),
        });
    }
    let file = File::open(path).map_err(io_err(path))?;
    let npy = npyz::NpyFile::new(BufReader::new(file))
        .map_err(|e| npy_err(format!("bad header: {e}")))?;
    let shape = npy.shape().to_vec();
    let order = npy.order();
    let dtype = npy.dtype();
    let (rows, cols) = match shape.as_slice() {
        [n] => (*n as usize, 1usize),
        [n, m] => (*n as usize, *m as usize),
        s => {
            return Err(npy_err(format!(
                "shape {s:?}: expected a 1-D [samples] or 2-D [samples, columns] array"
            )))
        }
    };
    let flat = read_npy_as_f64(npy).map_err(|m| npy_err(format!("{m} (dtype {dtype:?})")))?;
    if rows == 0 || cols == 0 {
        return Err(TimeseriesError::NoData {
            path: path.to_path_buf(),
        });
    }
    if flat.len() != rows * cols {
        return Err(npy_err(format!(
            "holds {} values, shape {shape:?} needs {}",
            flat.len(),
            rows * cols
        )));
    }
    let fortran = order == npyz::Order::Fortran && shape.len() == 2;
    let mut columns = vec![Vec::with_capacity(rows); cols];
    for (c, col) in columns.iter_mut().enumerate() {
        for r in 0..rows {
            let v = if fortran {
                flat[c * rows + r]
            } else {
                flat[r * cols + c]
            };
            if !v.is_finite() {
                return Err(TimeseriesError::NonFiniteNpy {
                    path: path.to_path_buf(),
                    row: r,
                    column: c.to_string(),
                    value: v,
                });
            }
            col.push(v);
        }
    }
    let names = (0..cols).map(|c| c.to_string()).collect();
    TimeSeries::new(path.display().to_string(), names, columns)
}

fn read_npy_as_f64<R: Read>(npy: npyz::NpyFile<R>) -> Result<Vec<f64>, String> {
    fn collect<T, R: Read>(r: npyz::NpyReader<T, R>, f: fn(T) -> f64) -> Result<Vec<f64>, String>
    where
        T: npyz::Deserialize,
    {
        r.map(|v| v.map(f))
            .collect::<std::io::Result<Vec<f64>>>()
            .map_err(|e| format!("cannot read data: {e}"))
    }
    let npy = match npy.try_data::<f64>() {
        Ok(r) => return collect(r, |v| v),
        Err(n) => n,
    };
    let npy = match npy.try_data::<f32>() {
        Ok(r) => return collect(r, f64::from),
        Err(n) => n,
    };
    let npy = match npy.try_data::<i64>() {
        Ok(r) => return collect(r, |v| v as f64),
        Err(n) => n,
    };
    match npy.try_data::<i32>() {
        Ok(r) => collect(r, f64::from),
        Err(_) => Err("unsupported dtype: expected f8, f4, i8 or i4".to_string()),
    }
}

/// Write through `<path>.tmp` in the same directory, fsync, rename.
fn write_atomic(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), TimeseriesError> {
    let file_name = path.file_name().ok_or_else(|| TimeseriesError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"),
    })?;
    let mut tmp_name = file_name.to_os_string();
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    let result = (|| -> std::io::Result<()> {
        let mut w = BufWriter::new(File::create(&tmp)?);
        body(&mut w)?;
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)?;
        // Make the rename durable; not every platform lets a directory be
        // opened and synced, so this is best effort.
        if let Some(dir) = path.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    })();
    if let Err(source) = result {
        let _ = fs::remove_file(&tmp);
        return Err(TimeseriesError::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    Ok(())
}

/// Shortest text that parses back to exactly `v`: plain decimal for
/// moderate magnitudes, scientific otherwise.
fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-5..1e16).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Write named columns (equal lengths) as CSV with a header row, atomically
/// (see the module docs). Numbers are written so they read back exactly.
pub fn write_csv_atomic<N: AsRef<str>, C: AsRef<[f64]>>(
    path: impl AsRef<Path>,
    names: &[N],
    columns: &[C],
) -> Result<(), TimeseriesError> {
    let path = path.as_ref();
    check_columns(names, columns)?;
    let rows = columns.first().map_or(0, |c| c.as_ref().len());
    write_atomic(path, |w| {
        let mut cw = csv::Writer::from_writer(w);
        cw.write_record(names.iter().map(|n| n.as_ref()))?;
        let mut rec: Vec<String> = Vec::with_capacity(columns.len());
        for r in 0..rows {
            rec.clear();
            rec.extend(columns.iter().map(|c| fmt_f64(c.as_ref()[r])));
            cw.write_record(&rec)?;
        }
        cw.flush()?;
        Ok(())
    })
}

/// Write a 1-D `f64` `.npy` array (`<f8`, shape `[len]`) atomically.
pub fn write_npy_1d_atomic(path: impl AsRef<Path>, data: &[f64]) -> Result<(), TimeseriesError> {
    use npyz::WriterBuilder;
    write_atomic(path.as_ref(), |w| {
        let mut npy = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[data.len() as u64])
            .writer(w)
            .begin_nd()?;
        npy.extend(data.iter().copied())?;
        npy.finish()
    })
}

/// Write columns (equal lengths) as a 2-D `f64` `.npy` array of shape
/// `[samples, columns]`, C order, atomically: the layout [`load_npy`] reads.
pub fn write_npy_2d_atomic<C: AsRef<[f64]>>(
    path: impl AsRef<Path>,
    columns: &[C],
) -> Result<(), TimeseriesError> {
    use npyz::WriterBuilder;
    let names: Vec<String> = (0..columns.len()).map(|c| c.to_string()).collect();
    check_columns(&names, columns)?;
    let rows = columns.first().map_or(0, |c| c.as_ref().len());
    write_atomic(path.as_ref(), |w| {
        let mut npy = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[rows as u64, columns.len() as u64])
            .writer(w)
            .begin_nd()?;
        for r in 0..rows {
            npy.extend(columns.iter().map(|c| c.as_ref()[r]))?;
        }
        npy.finish()
    })
}
