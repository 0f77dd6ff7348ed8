//! frfsweep: quarter-car suspension variants simulated in bulk and turned into
//! frequency response functions.

pub mod io;
pub mod spectral;
