//! What the damper fits' writers and searches share: the reference's one-variant check and
//! resonance bands, and the Bode figures of the reference against fitted dampers.

use super::frf::{Bands, FrfSet};
use super::output::StudyDir;
use crate::error::{Error, Result};
use crate::model::Response;
use crate::plot::{self, BodePlot, LineStyle, Series};
use crate::sweep::SweepFile;

/// Refuses a reference file of more than one variant.
pub fn check_one_variant(file: &SweepFile) -> Result<()> {
    if file.len() != 1 {
        return Err(Error::Other(format!(
            "{}: the reference must be one variant ({} here); pick one with --variant",
            file.source.name,
            file.len()
        )));
    }
    Ok(())
}

/// The resonance bands (Hz) of the reference's car within its Welch band, `band_ratio` (1)
/// either side of each natural frequency.
pub fn reference_bands(file: &SweepFile, band_ratio: f64) -> Result<(crate::sweep::Plan, Bands)> {
    let plan = file.plan(0)?;
    let whole = plan.spectral.as_ref().map(|s| s.band).ok_or_else(|| {
        Error::Other(format!(
            "{}: the sweep file needs a [spectral] table (Welch FRFs of the responses)",
            file.source.name
        ))
    })?;
    let bands = Bands::of_car(&plan.car, whole, band_ratio)?;
    Ok((plan, bands))
}

/// The gain of response `k` of the reference, the first curve of a fit's figure.
pub fn reference_series(reference: &FrfSet, k: usize) -> Series {
    Series::new(
        reference.label.clone(),
        reference.freqs.clone(),
        reference.gain[k].clone(),
    )
}

/// The gain of `resp` in a fitted damper's FRF set, when the set has it.
pub fn fitted_series(
    set: &FrfSet,
    resp: Response,
    label: String,
    style: LineStyle,
) -> Option<Series> {
    let kc = set.index(resp)?;
    Some(Series::new(label, set.freqs.clone(), set.gain[kc].clone()).style(style))
}

/// `<stem>`: the Bode figure of `resp`, the reference against fitted dampers, titled
/// `<title>: <response>`.
pub fn plot_fit(
    d: &mut StudyDir,
    stem: &str,
    title: &str,
    resp: Response,
    series: Vec<Series>,
) -> Result<()> {
    d.plot(stem, |out| {
        plot::bode(
            out,
            &BodePlot::frf(
                format!("{title}: {}", resp.name()),
                format!("|H| [{}]", resp.frf_unit()),
                series,
            ),
        )
    })
}
