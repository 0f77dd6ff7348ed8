//! Library side of the smaller commands: each takes an options struct, does its work and
//! writes its directory; `main.rs` only parses flags.

pub mod analytic;
pub mod compare;
pub mod estimate;
pub mod merge;

use crate::plot::Format;

/// Plot formats from format names (`png`, `svg`).
pub fn plot_formats(names: &[String]) -> Vec<Format> {
    let mut f = Vec::new();
    if names.iter().any(|n| n == "png") {
        f.push(Format::Png);
    }
    if names.iter().any(|n| n == "svg") {
        f.push(Format::Svg);
    }
    f
}
