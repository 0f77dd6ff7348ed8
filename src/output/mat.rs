//! MATLAB Level 5 MAT-files (`load` in MATLAB and Octave, `scipy.io.loadmat`): real double
//! arrays, uncompressed, little-endian.
//!
//! No crate of crates.io writes this format today (`matfile` 0.5 reads only; `matrw` 0.1 writes
//! v7 through binrw and chrono for what is ~100 lines here), so the writer is this file.
//!
//! # Layout (MathWorks, "MAT-File Format", Level 5)
//!
//! ```text
//! header   116 bytes of text, 8 bytes subsystem offset (0), u16 version 0x0100, "IM"
//! element  tag [u32 type, u32 bytes] + data padded to 8 bytes; a variable is one miMATRIX (14):
//!   array flags  miUINT32 (6), 8 bytes: class mxDOUBLE_CLASS (6), flags 0; then u32 0
//!   dimensions   miINT32 (5), 4 bytes per dimension (at least 2)
//!   name         miINT8 (1), the name's bytes
//!   real part    miDOUBLE (9), 8 bytes per value, column-major (first index fastest)
//! ```
//!
//! A NumPy array of shape `[a, b, c]` (C order) is written with dimensions `[a, b, c]` and its
//! values in Fortran order, so `A(i+1, j+1, k+1)` in MATLAB is `a[i, j, k]` in NumPy; a 1-D array of
//! `n` values is a `1 x n` row, as `scipy.io.savemat` writes one.

use super::atomic::write_atomic;
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MX_DOUBLE_CLASS: u32 = 6;

/// One variable: a name (a MATLAB identifier), a shape (C order) and its values in C order.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Variable name: a letter, then letters, digits or `_`, at most 63 characters.
    pub name: String,
    /// Shape, C order as NumPy's.
    pub shape: Vec<usize>,
    /// Values, C order (last index fastest).
    pub data: Vec<f64>,
}

fn check_name(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 63
        && name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::Other(format!(
            "MAT-file variable \"{name}\": a name must be a letter followed by at most 62 letters, digits or _"
        )))
    }
}

/// Values of a C-order array of `shape` in Fortran order (first index fastest).
fn fortran_order(shape: &[usize], data: &[f64]) -> Vec<f64> {
    if shape.len() < 2 {
        return data.to_vec();
    }
    let n = data.len();
    let mut out = Vec::with_capacity(n);
    // C strides, then walk the indices with the first one fastest.
    let mut strides = vec![1usize; shape.len()];
    for d in (0..shape.len() - 1).rev() {
        strides[d] = strides[d + 1] * shape[d + 1];
    }
    let mut idx = vec![0usize; shape.len()];
    for _ in 0..n {
        out.push(data[idx.iter().zip(&strides).map(|(i, s)| i * s).sum::<usize>()]);
        for d in 0..shape.len() {
            idx[d] += 1;
            if idx[d] < shape[d] {
                break;
            }
            idx[d] = 0;
        }
    }
    out
}

fn padded(n: usize) -> usize {
    n.div_ceil(8) * 8
}

/// The bytes of one miMATRIX element.
fn matrix_element(v: &Variable) -> Result<Vec<u8>> {
    check_name(&v.name)?;
    if v.shape.iter().product::<usize>() != v.data.len() {
        return Err(Error::Other(format!(
            "MAT-file variable \"{}\": shape {:?} does not hold {} values",
            v.name,
            v.shape,
            v.data.len()
        )));
    }
    let dims: Vec<usize> = match v.shape.len() {
        0 => vec![1, 1],
        1 => vec![1, v.shape[0]],
        _ => v.shape.clone(),
    };
    let too_big = || {
        Error::Other(format!(
            "MAT-file variable \"{}\": {} values exceed what a Level 5 MAT-file element holds (2^32 bytes)",
            v.name,
            v.data.len()
        ))
    };
    let mut body: Vec<u8> = Vec::with_capacity(64 + 8 * v.data.len());
    let tag = |b: &mut Vec<u8>, ty: u32, bytes: usize| -> Result<()> {
        b.extend(ty.to_le_bytes());
        b.extend(u32::try_from(bytes).map_err(|_| too_big())?.to_le_bytes());
        Ok(())
    };
    tag(&mut body, MI_UINT32, 8)?;
    body.extend(MX_DOUBLE_CLASS.to_le_bytes());
    body.extend(0u32.to_le_bytes());
    tag(&mut body, MI_INT32, 4 * dims.len())?;
    for &d in &dims {
        body.extend(i32::try_from(d).map_err(|_| too_big())?.to_le_bytes());
    }
    body.resize(padded(body.len()), 0);
    tag(&mut body, MI_INT8, v.name.len())?;
    body.extend(v.name.as_bytes());
    body.resize(padded(body.len()), 0);
    tag(&mut body, MI_DOUBLE, 8 * v.data.len())?;
    for x in fortran_order(&v.shape, &v.data) {
        body.extend(x.to_le_bytes());
    }
    let mut out = Vec::with_capacity(8 + body.len());
    out.extend(MI_MATRIX.to_le_bytes());
    out.extend(
        u32::try_from(body.len())
            .map_err(|_| too_big())?
            .to_le_bytes(),
    );
    out.extend(body);
    Ok(out)
}

/// The 128-byte header.
fn header() -> [u8; 128] {
    let mut h = [b' '; 128];
    let text = format!(
        "MATLAB 5.0 MAT-file, Platform: {}, Created by: frfsweep {}",
        std::env::consts::OS,
        env!("CARGO_PKG_VERSION")
    );
    let n = text.len().min(116);
    h[..n].copy_from_slice(&text.as_bytes()[..n]);
    h[116..124].fill(0);
    h[124..126].copy_from_slice(&0x0100u16.to_le_bytes());
    h[126..128].copy_from_slice(b"IM");
    h
}

/// The bytes of a MAT-file holding `vars`.
pub fn encode(vars: &[Variable]) -> Result<Vec<u8>> {
    let mut seen = std::collections::HashSet::new();
    let mut out = header().to_vec();
    for v in vars {
        if !seen.insert(v.name.as_str()) {
            return Err(Error::Other(format!(
                "MAT-file variable \"{}\" given twice",
                v.name
            )));
        }
        out.extend(matrix_element(v)?);
    }
    Ok(out)
}

/// Writes `vars` to `path` atomically (everything is encoded before the file is opened).
pub fn write(path: &Path, vars: &[Variable]) -> Result<()> {
    let bytes = encode(vars).map_err(|e| match e {
        Error::Other(m) => Error::Other(format!("{}: {m}", path.display())),
        e => e,
    })?;
    write_atomic(path, |w| w.write_all(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_order_of_a_2_by_3() {
        // [[0, 1, 2], [3, 4, 5]] column by column.
        let d = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(
            fortran_order(&[2, 3], &d),
            vec![0.0, 3.0, 1.0, 4.0, 2.0, 5.0]
        );
    }

    #[test]
    fn element_sizes_are_multiples_of_8_and_names_are_checked() {
        let v = Variable {
            name: "gain_tire_force".into(),
            shape: vec![3],
            data: vec![1.0, 2.0, 3.0],
        };
        let b = encode(std::slice::from_ref(&v)).unwrap();
        assert_eq!(&b[126..128], b"IM");
        // tag 8 + flags 16 + dims 8+8 + name 8+16 + data 8+24
        assert_eq!(b.len(), 128 + 8 + 16 + 16 + 24 + 32);
        assert_eq!(
            u32::from_le_bytes(b[132..136].try_into().unwrap()) as usize,
            b.len() - 136
        );
        let bad = Variable {
            name: "1x".into(),
            ..v
        };
        assert!(encode(&[bad]).is_err());
    }
}
