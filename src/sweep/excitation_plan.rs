//! The `[excitation]` table of a sweep file, checked and planned: which keys each kind reads,
//! and per kind its road input, simulated duration and measurement window. Every error names
//! its field and, where the file has it, its line.

use super::budget;
use super::build::{unused_keys, Checker};
use super::spec::{ExcitationKind, ExcitationSpec};
use crate::error::Result;
use crate::excitation::{
    ChirpSegment, CompositeChirp, Excitation, LineGrid, Multisine, Profile, RandomRoad, RoadClass,
    Sine,
};

/// An excitation as planned: the road input, the simulated duration (s), the start of the
/// measurement window (s), and for a stepped sine its frequency (Hz) and fitted harmonics.
pub(super) type ExcitationPlan = (Excitation, f64, f64, Option<(f64, usize)>);

/// The name of a kind in sweep files.
fn kind_name(k: ExcitationKind) -> &'static str {
    match k {
        ExcitationKind::SteppedSine => "stepped-sine",
        ExcitationKind::Chirp => "chirp",
        ExcitationKind::CompositeChirp => "composite-chirp",
        ExcitationKind::PaperChirp => "paper-chirp",
        ExcitationKind::Eusama => "eusama",
        ExcitationKind::Iso8608 => "iso8608",
        ExcitationKind::Multisine => "multisine",
    }
}

/// The `[excitation]` table of a file: its keys checked against its kind, then planned.
pub(super) fn excitation(e: &ExcitationSpec, c: &Checker) -> Result<ExcitationPlan> {
    let k = kind_name(e.kind);
    read_keys(e, k, c)?;
    let measure_start =
        c.non_negative("excitation.measure_start", e.measure_start.unwrap_or(0.0))?;
    let tail = c.non_negative("excitation.tail", e.tail.unwrap_or(0.0))?;
    let chirp = |chirp: CompositeChirp| {
        let d = chirp.duration();
        (Excitation::Chirp(chirp), d + tail, measure_start, None)
    };
    Ok(match e.kind {
        ExcitationKind::SteppedSine => stepped_sine(e, c, k)?,
        ExcitationKind::Chirp => chirp(linear_chirp(e, c, k)?),
        ExcitationKind::CompositeChirp => chirp(composite_chirp(e, c)?),
        ExcitationKind::PaperChirp => chirp(paper_chirp(e, c, k)?),
        ExcitationKind::Eusama => chirp(eusama(e, c, k)?),
        ExcitationKind::Iso8608 => {
            let (road, d) = iso8608(e, c, k)?;
            (Excitation::Random(road), d, measure_start, None)
        }
        ExcitationKind::Multisine => multisine(e, c, k)?,
    })
}

/// A key the kind `k` ignores is an error: each key with the kinds that read it.
fn read_keys(e: &ExcitationSpec, k: &str, c: &Checker) -> Result<()> {
    unused_keys(
        "excitation",
        k,
        &[
            (
                "amplitude",
                e.amplitude.is_some(),
                &[
                    "stepped-sine",
                    "chirp",
                    "paper-chirp",
                    "eusama",
                    "multisine",
                ],
            ),
            ("frequency", e.frequency.is_some(), &["stepped-sine"]),
            (
                "settle_cycles",
                e.settle_cycles.is_some(),
                &["stepped-sine"],
            ),
            (
                "measure_cycles",
                e.measure_cycles.is_some(),
                &["stepped-sine"],
            ),
            ("settle_time", e.settle_time.is_some(), &["stepped-sine"]),
            ("measure_time", e.measure_time.is_some(), &["stepped-sine"]),
            ("harmonics", e.harmonics.is_some(), &["stepped-sine"]),
            ("start_frequency", e.start_frequency.is_some(), &["chirp"]),
            ("end_frequency", e.end_frequency.is_some(), &["chirp"]),
            (
                "duration",
                e.duration.is_some(),
                &["chirp", "eusama", "iso8608"],
            ),
            ("taper", e.taper.is_some(), &["chirp"]),
            ("segments", e.segments.is_some(), &["composite-chirp"]),
            (
                "tail",
                e.tail.is_some(),
                &["chirp", "composite-chirp", "paper-chirp", "eusama"],
            ),
            ("time_scale", e.time_scale.is_some(), &["paper-chirp"]),
            ("sequential", e.sequential.is_some(), &["paper-chirp"]),
            ("run_down", e.run_down.is_some(), &["eusama"]),
            ("class", e.class.is_some(), &["iso8608"]),
            ("speed", e.speed.is_some(), &["iso8608"]),
            ("seed", e.seed.is_some(), &["iso8608", "multisine"]),
            ("band", e.band.is_some(), &["multisine"]),
            ("resolution", e.resolution.is_some(), &["multisine"]),
            ("periods", e.periods.is_some(), &["multisine"]),
            (
                "transient_periods",
                e.transient_periods.is_some(),
                &["multisine"],
            ),
            ("realizations", e.realizations.is_some(), &["multisine"]),
            ("realization", e.realization.is_some(), &["multisine"]),
            ("profile", e.profile.is_some(), &["multisine"]),
            ("lines", e.lines.is_some(), &["multisine"]),
            ("road_harmonics", e.road_harmonics.is_some(), &["iso8608"]),
            (
                "min_spatial_frequency",
                e.min_spatial_frequency.is_some(),
                &["iso8608"],
            ),
            (
                "max_spatial_frequency",
                e.max_spatial_frequency.is_some(),
                &["iso8608"],
            ),
            (
                "measure_start",
                e.measure_start.is_some(),
                &[
                    "chirp",
                    "composite-chirp",
                    "paper-chirp",
                    "eusama",
                    "iso8608",
                ],
            ),
        ],
        c,
    )
}

/// `excitation.amplitude` (m), or `default` when the file gives none; required (and
/// positive) for kind `k` otherwise.
fn amplitude(e: &ExcitationSpec, c: &Checker, k: &str, default: Option<f64>) -> Result<f64> {
    let a = match (e.amplitude, default) {
        (Some(a), _) => a,
        (None, Some(d)) => d,
        (None, None) => {
            return Err(c.err(
                "excitation.amplitude",
                format!("is required for kind = \"{k}\""),
            ))
        }
    };
    c.positive("excitation.amplitude", a)
}

/// `kind = "stepped-sine"`: a sine of `amplitude` (m) at `frequency` (Hz), settled for the
/// longer of `settle_cycles` and `settle_time` (s), fitted over the longer of `measure_cycles`
/// and `measure_time` (s) with `harmonics` harmonics.
fn stepped_sine(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<ExcitationPlan> {
    let a = amplitude(e, c, k, None)?;
    let f = c.positive(
        "excitation.frequency",
        c.required("excitation.frequency", e.frequency, k)?,
    )?;
    let period = 1.0 / f;
    // Each window is the longer of its cycle count and its time, so a map can settle for
    // a fixed minimum time at high frequencies and a fixed number of periods at low ones.
    let settle = (period
        * c.non_negative("excitation.settle_cycles", e.settle_cycles.unwrap_or(20.0))?)
    .max(c.non_negative("excitation.settle_time", e.settle_time.unwrap_or(0.0))?);
    let measure = (period
        * c.non_negative(
            "excitation.measure_cycles",
            e.measure_cycles.unwrap_or(10.0),
        )?)
    .max(c.non_negative("excitation.measure_time", e.measure_time.unwrap_or(0.0))?);
    if measure <= 0.0 {
        return Err(c.err(
            "excitation.measure_cycles",
            "the measurement window is empty (measure_cycles and measure_time are both 0)",
        ));
    }
    let harmonics = e.harmonics.unwrap_or(5);
    if harmonics == 0 {
        return Err(c.err("excitation.harmonics", "must be at least 1"));
    }
    if harmonics > budget::MAX_HARMONICS {
        return Err(c.err(
                "excitation.harmonics",
                format!(
                    "{harmonics} harmonics are beyond the limit of {} (the fit costs (2K + 1)^2 per sample)",
                    budget::MAX_HARMONICS
                ),
            ));
    }
    Ok((
        Excitation::Sine(Sine {
            amplitude: a,
            frequency: f,
            phase: 0.0,
        }),
        settle + measure,
        settle,
        Some((f, harmonics)),
    ))
}

/// `kind = "chirp"`: a linear sweep of `amplitude` (m) from `start_frequency` to
/// `end_frequency` (Hz) over `duration` (s), with cosine tapers of `taper` (s).
fn linear_chirp(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<CompositeChirp> {
    let a = amplitude(e, c, k, None)?;
    let f0 = c.non_negative(
        "excitation.start_frequency",
        c.required("excitation.start_frequency", e.start_frequency, k)?,
    )?;
    let f1 = c.non_negative(
        "excitation.end_frequency",
        c.required("excitation.end_frequency", e.end_frequency, k)?,
    )?;
    let d = c.positive(
        "excitation.duration",
        c.required("excitation.duration", e.duration, k)?,
    )?;
    let mut chirp = CompositeChirp::linear(a, f0, f1, d);
    chirp.segments[0].taper = c.non_negative("excitation.taper", e.taper.unwrap_or(0.0))?;
    Ok(chirp)
}

/// `kind = "composite-chirp"`: the `[[excitation.segments]]`, each checked.
fn composite_chirp(e: &ExcitationSpec, c: &Checker) -> Result<CompositeChirp> {
    let segs = e.segments.as_ref().ok_or_else(|| {
        c.err(
            "excitation.segments",
            "is required for kind = \"composite-chirp\"",
        )
    })?;
    if segs.is_empty() {
        return Err(c.err("excitation.segments", "needs at least one segment"));
    }
    let mut out = Vec::new();
    for (i, s) in segs.iter().enumerate() {
        let f = |n: &str| format!("excitation.segments[{i}].{n}");
        let start_time = c.non_negative(&f("start_time"), s.start_time)?;
        let end_time = c.finite(&f("end_time"), s.end_time)?;
        if end_time <= start_time {
            return Err(c.err(
                &f("end_time"),
                format!("must be after start_time ({start_time} s)"),
            ));
        }
        let taper = c.non_negative(&f("taper"), s.taper)?;
        if 2.0 * taper > end_time - start_time {
            return Err(c.err(&f("taper"), "two tapers do not fit in the segment"));
        }
        out.push(ChirpSegment {
            amplitude: c.positive(&f("amplitude"), s.amplitude)?,
            start_time,
            end_time,
            start_frequency: c.non_negative(&f("start_frequency"), s.start_frequency)?,
            end_frequency: c.non_negative(&f("end_frequency"), s.end_frequency)?,
            taper,
        });
    }
    Ok(CompositeChirp { segments: out })
}

/// `kind = "paper-chirp"`: the paper's three-part chirp, scaled in time by `time_scale`, its
/// parts overlapping as in the paper or one after another (`sequential`).
fn paper_chirp(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<CompositeChirp> {
    let scale = c.positive("excitation.time_scale", e.time_scale.unwrap_or(1.0))?;
    Ok(if e.sequential.unwrap_or(false) {
        CompositeChirp::paper_sequential(amplitude(e, c, k, None)?, scale)
    } else {
        CompositeChirp::paper(amplitude(e, c, k, None)?, scale)
    })
}

/// `kind = "eusama"`: the EUSAMA test sweep (3 mm, 25 Hz down to 0 over `duration` (s), or up
/// with `run_down = false`).
fn eusama(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<CompositeChirp> {
    let d = c.positive("excitation.duration", e.duration.unwrap_or(25.0))?;
    Ok(CompositeChirp::eusama(
        amplitude(e, c, k, Some(0.003))?,
        d,
        e.run_down.unwrap_or(false),
    ))
}

/// `kind = "iso8608"`: a random road of ISO 8608 `class` driven at `speed` (m/s) for
/// `duration` (s), a sum of `road_harmonics` sines between the spatial frequencies (cycles/m).
/// Returns the road and the duration (s).
fn iso8608(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<(RandomRoad, f64)> {
    let letter = e.class.as_deref().ok_or_else(|| {
        c.err(
            "excitation.class",
            "is required for kind = \"iso8608\" (A..H)",
        )
    })?;
    let class = RoadClass::from_letter(letter).ok_or_else(|| {
        c.err(
            "excitation.class",
            format!("unknown ISO 8608 class \"{letter}\" (A..H)"),
        )
    })?;
    let speed = c.positive(
        "excitation.speed",
        c.required("excitation.speed", e.speed, k)?,
    )?;
    let d = c.positive(
        "excitation.duration",
        c.required("excitation.duration", e.duration, k)?,
    )?;
    let n_min = c.positive(
        "excitation.min_spatial_frequency",
        e.min_spatial_frequency.unwrap_or(0.011),
    )?;
    let n_max = c.positive(
        "excitation.max_spatial_frequency",
        e.max_spatial_frequency.unwrap_or(2.83),
    )?;
    if n_max <= n_min {
        return Err(c.err(
            "excitation.max_spatial_frequency",
            format!("must exceed min_spatial_frequency ({n_min} cycles/m)"),
        ));
    }
    let harmonics = e.road_harmonics.unwrap_or(300);
    if harmonics == 0 {
        return Err(c.err("excitation.road_harmonics", "must be at least 1"));
    }
    if harmonics > budget::MAX_ROAD_HARMONICS {
        return Err(c.err(
            "excitation.road_harmonics",
            format!(
                "{harmonics} harmonics are beyond the limit of {}",
                budget::MAX_ROAD_HARMONICS
            ),
        ));
    }
    let road = RandomRoad::new(class, speed, n_min, n_max, harmonics, e.seed.unwrap_or(1));
    Ok((road, d))
}

/// `kind = "multisine"`: a random-phase multisine of `amplitude` RMS (m) over `band` (Hz) at
/// `resolution` (Hz), `transient_periods` discarded and `periods` measured.
fn multisine(e: &ExcitationSpec, c: &Checker, k: &str) -> Result<ExcitationPlan> {
    let rms = amplitude(e, c, k, None)?;
    let [lo, hi] = c.required("excitation.band", e.band, k)?;
    c.non_negative("excitation.band", lo)?;
    if !(hi > lo && hi.is_finite()) {
        return Err(c.err(
            "excitation.band",
            format!("needs 0 <= lo < hi in Hz (got [{lo}, {hi}])"),
        ));
    }
    let df = c.positive(
        "excitation.resolution",
        c.required("excitation.resolution", e.resolution, k)?,
    )?;
    let periods = e.periods.unwrap_or(2);
    if periods == 0 {
        return Err(c.err("excitation.periods", "must be at least 1"));
    }
    let transient = e.transient_periods.unwrap_or(1);
    let realizations = e.realizations.unwrap_or(1).max(1) as u64;
    let realization = e.realization.unwrap_or(0);
    if realization >= realizations {
        return Err(c.err(
            "excitation.realization",
            format!("{realization} is not below realizations = {realizations}"),
        ));
    }
    let profile = match e.profile.as_deref() {
        None => Profile::Flat,
        Some(n) => Profile::from_name(n).ok_or_else(|| {
            c.err(
                "excitation.profile",
                format!("unknown profile \"{n}\" (flat, road)"),
            )
        })?,
    };
    let grid = match e.lines.as_deref() {
        None => LineGrid::All,
        Some(n) => LineGrid::from_name(n).ok_or_else(|| {
            c.err(
                "excitation.lines",
                format!("unknown line grid \"{n}\" (all, odd, even, random-odd)"),
            )
        })?,
    };
    let m = Multisine::new(
        rms,
        (lo, hi),
        df,
        grid,
        profile,
        e.seed.unwrap_or(1),
        realization,
    );
    if m.lines.is_empty() {
        return Err(c.err(
            "excitation.band",
            format!("holds no line of the grid at {df} Hz resolution"),
        ));
    }
    if m.lines.len() > budget::MAX_ROAD_HARMONICS {
        return Err(c.err(
            "excitation.resolution",
            format!(
                "{} lines are beyond the limit of {} sines in a road",
                m.lines.len(),
                budget::MAX_ROAD_HARMONICS
            ),
        ));
    }
    let period = m.period();
    let total = (transient + periods) as f64 * period;
    Ok((
        Excitation::Multisine(m),
        total,
        transient as f64 * period,
        None,
    ))
}
