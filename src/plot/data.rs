//! What a figure shows: plain data structs, the same with and without the `plot` feature, so
//! that the code choosing figures compiles in both builds.

/// Default image size in pixels (width, height).
pub const DEFAULT_SIZE: (u32, u32) = (1000, 700);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum LineStyle {
    /// Continuous line.
    #[default]
    Solid,
    /// Dashed line (e.g. the analytic reference).
    Dashed,
    /// Markers only, no connecting line (e.g. estimated points).
    Markers,
}

/// One frequency response in a [`BodePlot`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Frequencies in Hz (positive; others are skipped).
    pub freq_hz: Vec<f64>,
    /// Gain (magnitude) at each frequency, same length as `freq_hz`.
    pub gain: Vec<f64>,
    /// Phase in radians at each frequency, drawn in degrees in a second
    /// panel; same length as `freq_hz`.
    pub phase_rad: Option<Vec<f64>>,
    /// Line style.
    pub style: LineStyle,
    /// Shaded bands about the gain, drawn under the curve in its colour (the first lightest).
    pub bands: Vec<Band>,
}

/// A shaded band about a [`Series`]' gain, e.g. `|G| (1 ± ε)` for a relative error `ε`: its
/// lower and upper gain at each of the series' frequencies, in the gain's unit.
///
/// A NaN bound leaves a gap; on a logarithmic gain axis a non-positive lower bound is drawn at
/// the axis' lower end, and bounds beyond the axis (which the curves set, the bands widening
/// it by at most a factor of 2) are drawn at its ends.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Band {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Lower gain at each frequency, same length as the series' `freq_hz`.
    pub lower: Vec<f64>,
    /// Upper gain at each frequency, same length as the series' `freq_hz`.
    pub upper: Vec<f64>,
}

impl Band {
    /// The band `gain · (1 ± rel)` of a relative error `rel` (1) at each point.
    pub fn relative(label: impl Into<String>, gain: &[f64], rel: &[f64]) -> Self {
        Band {
            label: label.into(),
            lower: gain.iter().zip(rel).map(|(g, e)| g * (1.0 - e)).collect(),
            upper: gain.iter().zip(rel).map(|(g, e)| g * (1.0 + e)).collect(),
        }
    }
}

impl Series {
    /// Gain-only solid series.
    pub fn new(label: impl Into<String>, freq_hz: Vec<f64>, gain: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            freq_hz,
            gain,
            phase_rad: None,
            style: LineStyle::Solid,
            bands: Vec::new(),
        }
    }

    /// Adds a shaded band about the gain.
    pub fn band(mut self, band: Band) -> Self {
        self.bands.push(band);
        self
    }

    /// Adds the phase (radians).
    pub fn phase(mut self, phase_rad: Vec<f64>) -> Self {
        self.phase_rad = Some(phase_rad);
        self
    }

    /// Sets the line style.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Gain (and phase) over a logarithmic frequency axis, e.g. estimated vs
/// analytic FRF, or FRF overlays of selected excitation amplitudes.
///
/// The gain panel carries the legend; when any series has a phase, a phase
/// panel in degrees is drawn below it on the same frequency axis (each run
/// of finite phase values unwrapped, so ±180° crossings stay continuous). Frequency
/// ticks are decades labelled in Hz (1-2-5 ticks on spans under a decade).
#[derive(Debug, Clone, PartialEq)]
pub struct BodePlot {
    /// Title above the plot (empty: none).
    pub title: String,
    /// Frequency axis label, e.g. `Frequency [Hz]`.
    pub x_label: String,
    /// Gain axis label with units, e.g. `|z_s / z_r| [-]`.
    pub gain_label: String,
    /// Curves to draw, coloured in order from the plot palette (`PALETTE`).
    pub series: Vec<Series>,
    /// Logarithmic gain axis.
    pub log_gain: bool,
}

impl Default for BodePlot {
    fn default() -> Self {
        BodePlot {
            title: String::new(),
            x_label: "Frequency [Hz]".to_string(),
            gain_label: "Gain [-]".to_string(),
            series: Vec::new(),
            log_gain: false,
        }
    }
}

impl BodePlot {
    /// A frequency response over frequency in Hz with a logarithmic gain axis: `title`, the
    /// gain axis label with units, the curves.
    pub fn frf(title: String, gain_label: String, series: Vec<Series>) -> Self {
        BodePlot {
            title,
            gain_label,
            series,
            log_gain: true,
            ..Default::default()
        }
    }
}

/// A value `z` on a grid of `x` × `y` axis values.
///
/// Each cell is a rectangle centred on its axis values and reaching to the
/// midpoints between neighbours: geometric midpoints on logarithmic axes,
/// arithmetic ones on linear axes (outer cells extend symmetrically).
/// Colours follow viridis over `z` (logarithmically when `log_z`); NaN cells
/// (and non-positive ones when `log_z`) are left blank.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Title above the plot (empty: none).
    pub title: String,
    /// Column axis values, strictly increasing (e.g. frequencies in Hz).
    pub x: Vec<f64>,
    /// Row axis values, strictly increasing (e.g. excitation amplitudes).
    pub y: Vec<f64>,
    /// Row-major values, `z[iy * x.len() + ix]`, length `x.len() * y.len()`.
    pub z: Vec<f64>,
    /// Column axis label, e.g. `Frequency [Hz]`.
    pub x_label: String,
    /// Row axis label, e.g. `Road amplitude [mm]`.
    pub y_label: String,
    /// Colour bar label with units, e.g. `Gain [-]`.
    pub z_label: String,
    /// Logarithmic column axis.
    pub log_x: bool,
    /// Logarithmic row axis.
    pub log_y: bool,
    /// Logarithmic colour scale.
    pub log_z: bool,
    /// Regions outlined on top of the cells (lift-off, bump-stop contact), with a legend.
    pub outlines: Vec<Outline>,
}

/// A region of cells drawn as its outline: the edges between a cell in the region and one
/// outside it (or the map's border).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// Legend entry, e.g. `wheel lift-off`.
    pub label: String,
    /// Row-major like [`HeatMap::z`]: whether the cell is in the region.
    pub cells: Vec<bool>,
    /// Line colour (RGB).
    pub rgb: (u8, u8, u8),
}

impl Default for HeatMap {
    fn default() -> Self {
        HeatMap {
            title: String::new(),
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            x_label: "Frequency [Hz]".to_string(),
            y_label: String::new(),
            z_label: String::new(),
            log_x: true,
            log_y: false,
            log_z: false,
            outlines: vec![],
        }
    }
}

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct XySeries {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values, same length as `x`.
    pub y: Vec<f64>,
    /// Line style.
    pub style: LineStyle,
}

impl XySeries {
    /// Solid series.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        XySeries {
            label: label.into(),
            x,
            y,
            style: LineStyle::Solid,
        }
    }

    /// Sets the line style.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Curves over a common x axis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinePlot {
    /// Title above the plot (empty: none).
    pub title: String,
    /// x axis label with units.
    pub x_label: String,
    /// y axis label with units.
    pub y_label: String,
    /// Curves, coloured in order from the plot palette (`PALETTE`).
    pub series: Vec<XySeries>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Horizontal bands shaded under the curves (rating classes), each in the legend; the y
    /// axis covers their finite edges.
    pub bands: Vec<YBand>,
}

/// One band of y values `[from, to)` of a [`LinePlot`], in the y axis's unit (an infinite end
/// reaches the axis's edge), shaded in `rgb` and named in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct YBand {
    /// Legend text, e.g. `good (EU >= 40 %)`.
    pub label: String,
    /// Lower edge (y unit; `-inf`: the axis's bottom).
    pub from: f64,
    /// Upper edge (y unit; `inf`: the axis's top).
    pub to: f64,
    /// Shading colour (drawn at 18 % opacity under the curves).
    pub rgb: (u8, u8, u8),
}

impl YBand {
    /// A band `[from, to)` named `label`, shaded in `rgb`.
    pub fn new(label: impl Into<String>, from: f64, to: f64, rgb: (u8, u8, u8)) -> Self {
        Self {
            label: label.into(),
            from,
            to,
            rgb,
        }
    }
}

/// Points with a highlighted subset drawn on top, e.g. all design variants
/// with their Pareto front.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScatterPlot {
    /// Title above the plot (empty: none).
    pub title: String,
    /// x axis label with units.
    pub x_label: String,
    /// y axis label with units.
    pub y_label: String,
    /// x of every point.
    pub x: Vec<f64>,
    /// y of every point, same length as `x`.
    pub y: Vec<f64>,
    /// Legend text for all points (empty: no legend entry).
    pub label: String,
    /// Indices into `x`/`y` of the highlighted points.
    pub highlight: Vec<usize>,
    /// Legend text for the highlighted points.
    pub highlight_label: String,
    /// Join the highlighted points with a line, in order of increasing x.
    pub connect_highlight: bool,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}
