//! The SI unit of each numeric sweep-file key, as its doc comment in [`super::spec`] names it:
//! what the manifest writes next to each axis and each parameter column of `variants.csv`.

/// The unit of the dotted sweep-file key `parameter` (`excitation.frequency` → `Hz`; a segment
/// index such as `excitation.segments[1].amplitude` is ignored); `"1"` for a dimensionless key,
/// `None` for a key this table does not know.
pub fn parameter_unit(parameter: &str) -> Option<&'static str> {
    let mut key = String::with_capacity(parameter.len());
    let mut depth = 0;
    for c in parameter.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            c if depth == 0 => key.push(c),
            _ => {}
        }
    }
    Some(match key.as_str() {
        "vehicle.sprung_mass" | "vehicle.unsprung_mass" => "kg",
        "vehicle.gravity" => "m/s^2",
        "spring.rate" | "spring.bump_stop.stiffness" | "spring.hard_limit.stiffness" => "N/m",
        "spring.rebound_stop.stiffness" | "tire.stiffness" => "N/m",
        "spring.bump_stop.progression" => "N/m^3",
        "spring.bump_stop.gap" | "spring.hard_limit.compression" => "m",
        "spring.rebound_stop.compression" => "m",
        "spring.scale" | "damper.scale" | "excitation.time_scale" => "1",
        "damper.control.initial" | "damper.control.command" => "1",
        "damper.coefficient" | "damper.c_low" | "damper.c_high" | "tire.damping" => "N s/m",
        "damper.knee_velocity" | "damper.friction.smoothing_velocity" => "m/s",
        "damper.friction.force" => "N",
        "damper.hysteresis.time_constant" => "s",
        "damper.control.step_time" | "damper.control.response_time" => "s",
        "excitation.amplitude" | "excitation.segments.amplitude" => "m",
        "excitation.frequency" | "excitation.start_frequency" | "excitation.end_frequency" => "Hz",
        "excitation.segments.start_frequency" | "excitation.segments.end_frequency" => "Hz",
        "excitation.settle_cycles" | "excitation.measure_cycles" | "excitation.harmonics" => "1",
        "excitation.seed" | "excitation.road_harmonics" => "1",
        "excitation.settle_time" | "excitation.measure_time" | "excitation.duration" => "s",
        "excitation.taper" | "excitation.measure_start" | "excitation.tail" => "s",
        "excitation.segments.start_time" | "excitation.segments.end_time" => "s",
        "excitation.segments.taper" => "s",
        "excitation.speed" => "m/s",
        "excitation.min_spatial_frequency" | "excitation.max_spatial_frequency" => "cycles/m",
        "integration.dt" => "s",
        "integration.output_rate" | "spectral.resolution" => "Hz",
        "spectral.segment_length" | "spectral.nfft" => "samples",
        "spectral.overlap" => "1",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_of_common_axes() {
        assert_eq!(parameter_unit("excitation.frequency"), Some("Hz"));
        assert_eq!(parameter_unit("excitation.amplitude"), Some("m"));
        assert_eq!(parameter_unit("damper.scale"), Some("1"));
        assert_eq!(parameter_unit("excitation.segments[2].end_time"), Some("s"));
        assert_eq!(parameter_unit("vehicle.sprung_mass"), Some("kg"));
        assert_eq!(parameter_unit("no.such.key"), None);
    }
}
