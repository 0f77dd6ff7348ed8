//! NumPy `.npy` arrays (little-endian f64, C order), loadable with `numpy.load`.

use super::atomic::write_atomic;
use crate::error::Result;
use npyz::WriterBuilder;
use std::path::Path;

/// Writes `data` with `shape` (C order, last axis fastest) to `path` atomically.
pub fn write_f64(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    debug_assert_eq!(shape.iter().product::<usize>(), data.len());
    let shape: Vec<u64> = shape.iter().map(|&n| n as u64).collect();
    write_atomic(path, |w| encode_into(w, &shape, data))
}

fn encode_into<W: std::io::Write>(w: W, shape: &[u64], data: &[f64]) -> std::io::Result<()> {
    let mut out = npyz::WriteOptions::<f64>::new()
        .default_dtype()
        .shape(shape)
        .writer(w)
        .begin_nd()?;
    out.extend(data.iter().copied())?;
    out.finish()
}

/// The bytes of the `.npy` file [`write_f64`] writes for `data` with `shape`.
pub fn encode_f64(shape: &[usize], data: &[f64]) -> Result<Vec<u8>> {
    debug_assert_eq!(shape.iter().product::<usize>(), data.len());
    let shape: Vec<u64> = shape.iter().map(|&n| n as u64).collect();
    let mut bytes = Vec::with_capacity(128 + 8 * data.len());
    encode_into(&mut bytes, &shape, data).map_err(|e| crate::Error::Other(e.to_string()))?;
    Ok(bytes)
}

/// Reads a `.npy` of f64 (any shape): its shape and data in C order.
pub fn read_f64(path: &Path) -> Result<(Vec<usize>, Vec<f64>)> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::io(path, e))?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| crate::Error::io(path, e))?;
    let shape = npy.shape().iter().map(|&n| n as usize).collect();
    let data = npy
        .into_vec::<f64>()
        .map_err(|e| crate::Error::io(path, e))?;
    Ok((shape, data))
}
