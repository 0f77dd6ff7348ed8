//! Library side of the smaller commands: each takes an options struct, does its work and
//! writes its directory; `main.rs` only parses flags.

pub mod analytic;
pub mod compare;
pub mod design_excitation;
pub mod design_pilot;
pub mod estimate;
pub mod merge;

use crate::plot::Format;

/// Plot formats from format names (`png`, `svg`).
/// The figure formats of a `--formats` flag (`png`, `svg`, `none`); an unknown name is an
/// error naming the flag.
pub fn parse_formats(names: &[String]) -> crate::Result<Vec<Format>> {
    let mut f = Vec::new();
    for n in names {
        match n.trim() {
            "png" => f.push(Format::Png),
            "svg" => f.push(Format::Svg),
            "none" | "" => {}
            other => {
                return Err(crate::Error::InvalidOption {
                    option: "--formats".into(),
                    reason: format!("unknown format \"{other}\"; known: png, svg, none"),
                })
            }
        }
    }
    Ok(f)
}

/// The figure formats among `names` (`png`, `svg`; anything else is not a figure format).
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
