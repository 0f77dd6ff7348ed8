//! Human names and units of sweep parameters, for figure axes, legends and reports: a dotted
//! key such as `damper.c_low` becomes "Damping below the knee" in N s/m, and a value is shown
//! in the unit an engineer reads it in (`excitation.amplitude = 0.003641` m as `3.6 mm`).

/// A parameter's name, the unit it is shown in, and the factor from SI to that unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Human name ("Road amplitude").
    pub name: String,
    /// Display unit ("mm"; empty for a pure number).
    pub unit: &'static str,
    /// Display value = SI value x `scale`.
    pub scale: f64,
}

/// The name and display unit of the dotted sweep key `p`; an unknown key keeps its own name.
pub fn quantity(p: &str) -> Quantity {
    let q = |name: &str, unit, scale| Quantity {
        name: name.into(),
        unit,
        scale,
    };
    match p {
        "excitation.frequency" => q("Frequency", "Hz", 1.0),
        "excitation.amplitude" => q("Road amplitude", "mm", 1e3),
        "excitation.speed" => q("Speed", "m/s", 1.0),
        "excitation.time_scale" => q("Chirp time scale", "", 1.0),
        "excitation.harmonics" => q("Harmonics fitted", "", 1.0),
        "vehicle.sprung_mass" => q("Sprung mass", "kg", 1.0),
        "vehicle.unsprung_mass" => q("Unsprung mass", "kg", 1.0),
        "spring.rate" => q("Spring rate", "kN/m", 1e-3),
        "spring.scale" => q("Spring scale", "", 1.0),
        "spring.bump_stop.gap" => q("Bump-stop gap", "mm", 1e3),
        "spring.bump_stop.stiffness" => q("Bump-stop stiffness", "kN/m", 1e-3),
        "damper.coefficient" => q("Damping coefficient", "N s/m", 1.0),
        "damper.c_low" => q("Damping below the knee", "N s/m", 1.0),
        "damper.c_high" => q("Damping above the knee", "N s/m", 1.0),
        "damper.knee_velocity" => q("Knee velocity", "m/s", 1.0),
        "damper.scale" => q("Damper scale", "", 1.0),
        "damper.friction.force" => q("Damper friction", "N", 1.0),
        "damper.friction.smoothing_velocity" => q("Friction smoothing velocity", "mm/s", 1e3),
        "damper.hysteresis.time_constant" => q("Damper lag", "ms", 1e3),
        "tire.stiffness" => q("Tire stiffness", "kN/m", 1e-3),
        "tire.damping" => q("Tire damping", "N s/m", 1.0),
        "integration.dt" => q("Time step", "µs", 1e6),
        other => Quantity {
            name: other.to_string(),
            unit: "",
            scale: 1.0,
        },
    }
}

/// Three significant digits, no exponent in the usual range: `3.64`, `1200`, `0.0125`.
pub fn round3(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - mag).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// An axis label: `Road amplitude [mm]`.
pub fn axis_label(p: &str) -> String {
    let q = quantity(p);
    if q.unit.is_empty() {
        q.name
    } else {
        format!("{} [{}]", q.name, q.unit)
    }
}

/// A value with its unit: `3.64 mm`.
pub fn value_text(p: &str, v: f64) -> String {
    let q = quantity(p);
    let x = round3(v * q.scale);
    if q.unit.is_empty() {
        x
    } else {
        format!("{x} {}", q.unit)
    }
}

/// `road amplitude = 3.64 mm`: a legend entry for one parameter value.
pub fn assignment(p: &str, v: f64) -> String {
    format!("{} = {}", quantity(p).name.to_lowercase(), value_text(p, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_rounded_and_carry_their_unit() {
        assert_eq!(value_text("excitation.amplitude", 0.003641), "3.64 mm");
        assert_eq!(
            assignment("excitation.amplitude", 0.003641),
            "road amplitude = 3.64 mm"
        );
        assert_eq!(axis_label("damper.c_low"), "Damping below the knee [N s/m]");
        assert_eq!(round3(1234.6), "1235");
        assert_eq!(round3(0.012345), "0.0123");
        assert_eq!(round3(2.0), "2");
        assert_eq!(value_text("damper.scale", 1.25), "1.25");
    }
}
