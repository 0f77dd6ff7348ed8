//! Engine selection in a build without the `gpu` feature: `--engine gpu` is an error that
//! names the feature, `auto` is the CPU engine, `frfsweep devices` says the GPU is absent.

use super::cpu;
use crate::engine::job::Precision;
use crate::engine::Engine;
use crate::{Error, Result};

/// `--engine gpu`: refused, naming the missing feature.
pub(super) fn gpu(_precision: Precision) -> Result<(Box<dyn Engine>, String)> {
    Err(Error::FeatureMissing {
        what: "--engine gpu".into(),
        feature: "gpu",
    })
}

/// `--engine auto`: the CPU engine, with a notice saying why.
pub(super) fn auto(precision: Precision) -> Result<(Box<dyn Engine>, String)> {
    let c = cpu(precision)?;
    let n = format!(
        "engine: {} (auto: built without the `gpu` feature)",
        c.name()
    );
    Ok((c, n))
}

/// The GPU lines of `frfsweep devices`.
pub(super) fn devices() -> String {
    "GPU: none looked for: this frfsweep was built without the `gpu` feature (the CPU engine \
     will be used; rebuild with default features for the GPU engine)\n"
        .into()
}
