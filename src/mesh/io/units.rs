//! Whether a model's size is plausible in the unit it was read in, and what it would be in the
//! others. Few files say their unit: a bottle modelled in metres and read as millimetres is a
//! fraction of a millimetre across, and a 2 mm play then folds its cover.

use super::{Model, Unit};

/// Every unit a file can be read in, in the order they are offered.
pub const UNITS: [Unit; 4] = [Unit::Mm, Unit::Cm, Unit::M, Unit::In];

/// Sizes (largest dimension, millimetres) of the objects people make covers for: from a
/// charm of a centimetre to a boat of 20 m.
pub const PLAUSIBLE_MM: std::ops::RangeInclusive<f32> = 10.0..=20_000.0;

impl Unit {
    /// The unit's name as `--unit` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Mm => "mm",
            Unit::Cm => "cm",
            Unit::M => "m",
            Unit::In => "in",
        }
    }
}

/// The millimetres a length of `mm` read in `read_in` would be, were its file in `unit`.
pub fn reread(mm: f32, read_in: Unit, unit: Unit) -> f32 {
    mm / read_in.to_mm() * unit.to_mm()
}

/// A one-line warning when `model` was read in a unit nobody chose (none was `asked` for: the
/// format's own, or millimetres) and is implausibly small or large that way. A glTF file is in
/// metres by its specification, but exporters write millimetres into it too.
pub fn unit_warning(model: &Model, asked: Option<Unit>) -> Option<String> {
    if asked.is_some() {
        return None;
    }
    implausible_size(model.bbox().size().max_element(), model.unit)
}

/// For a model `largest_mm` across as read in `read_in`: `None` if that is a plausible size,
/// else a line with its size read as each unit and the `--unit` that makes it plausible.
pub fn implausible_size(largest_mm: f32, read_in: Unit) -> Option<String> {
    if !largest_mm.is_finite() || PLAUSIBLE_MM.contains(&largest_mm) {
        return None;
    }
    let sizes: Vec<String> = UNITS
        .iter()
        .filter(|&&u| u != read_in)
        .map(|&u| format!("{} {}", u.name(), length(reread(largest_mm, read_in, u))))
        .collect();
    let plausible: Vec<String> = UNITS
        .iter()
        .filter(|&&u| PLAUSIBLE_MM.contains(&reread(largest_mm, read_in, u)))
        .map(|u| format!("--unit {}", u.name()))
        .collect();
    let advice = if plausible.is_empty() {
        "no unit makes it 10 mm to 20 m across".to_string()
    } else {
        format!("{} gives a plausible size", plausible.join(" or "))
    };
    Some(format!(
        "read in {}, the model is {} across (in {}): {advice}",
        read_in.name(),
        length(largest_mm),
        sizes.join(", in ")
    ))
}

/// `mm` with three significant digits, in millimetres or, from a metre, in metres.
pub fn length(mm: f32) -> String {
    if mm.abs() >= 1000.0 {
        format!("{} m", three_digits(mm / 1000.0))
    } else {
        format!("{} mm", three_digits(mm))
    }
}

/// `value` with three significant digits (more before the point where it is 1000 or more).
pub fn three_digits(value: f32) -> String {
    let magnitude = if value == 0.0 || !value.is_finite() {
        0
    } else {
        value.abs().log10().floor() as i32
    };
    let decimals = (2 - magnitude).max(0) as usize;
    format!("{value:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_in_metres_read_as_millimetres_is_told_its_unit() {
        let line = implausible_size(0.303, Unit::Mm).expect("0.3 mm is implausible");
        assert!(line.contains("0.303 mm across"), "{line}");
        assert!(line.contains("m 303 mm"), "{line}");
        assert!(line.contains("--unit m gives"), "{line}");
        assert!(!line.contains("--unit cm"), "{line}");
    }

    #[test]
    fn plausible_sizes_get_no_warning_and_huge_ones_say_no_unit_helps() {
        assert_eq!(implausible_size(130.0, Unit::Mm), None);
        assert_eq!(implausible_size(130.0, Unit::M), None);
        let huge = implausible_size(90_000.0, Unit::Mm).expect("90 m is implausible");
        assert!(huge.contains("no unit makes it"), "{huge}");
        // A cow 2.6 units long is plausible in three units: all are offered.
        let cow = implausible_size(2.588, Unit::Mm).expect("2.6 mm is implausible");
        assert!(cow.contains("--unit cm or --unit m or --unit in"), "{cow}");
    }

    #[test]
    fn lengths_read_with_three_digits() {
        assert_eq!(length(0.30312), "0.303 mm");
        assert_eq!(length(25.94), "25.9 mm");
        assert_eq!(length(303.0), "303 mm");
        assert_eq!(length(2588.0), "2.59 m");
        assert_eq!(three_digits(0.000_260_4), "0.000260");
        assert_eq!(three_digits(0.0), "0.00");
    }
}
