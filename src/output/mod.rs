//! Writing results: run directories with `.npy` arrays, CSV tables and `manifest.json`, each file
//! written atomically, the manifest last (a directory without `manifest.json` saying
//! `"status": "complete"` is not a finished run).

pub mod atomic;
pub mod mat;
pub mod npy;
pub mod table;

pub use atomic::{write_atomic, write_string};
pub use table::{write_csv, write_csv_typed};
