//! Reading and writing time histories and numeric tables.

pub mod timeseries;

pub use timeseries::{
    load, load_counted, load_csv, load_npy, read_csv, read_csv_counted, write_csv_atomic,
    write_npy_1d_atomic, write_npy_2d_atomic, TimeSeries, TimeseriesError,
};
