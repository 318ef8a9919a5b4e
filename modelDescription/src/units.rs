//! SI decomposition of the units an FMU may use (FMI `BaseUnit`): a built-in table of
//! mechanical and electrical units; a model may define more (`ModelDescription::define_unit`).

/// Exponents of the SI base units (and rad), as in the `BaseUnit` element of FMI 2.0 and 3.0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    /// Ampere.
    pub a: i32,
    pub rad: i32,
}

const fn bu(kg: i32, m: i32, s: i32, rad: i32) -> BaseUnit {
    BaseUnit {
        kg,
        m,
        s,
        a: 0,
        rad,
    }
}

/// An electrical unit: `bu` with an ampere exponent.
const fn el(kg: i32, m: i32, s: i32, a: i32, rad: i32) -> BaseUnit {
    BaseUnit { kg, m, s, a, rad }
}

/// The base-unit decomposition of a unit name, or `None` if the unit is unknown.
pub fn unit_definition(name: &str) -> Option<BaseUnit> {
    Some(match name {
        "1" => bu(0, 0, 0, 0),
        "rad" => bu(0, 0, 0, 1),
        "rad/s" => bu(0, 0, -1, 1),
        "rad/s2" => bu(0, 0, -2, 1),
        "m" => bu(0, 1, 0, 0),
        "m/s" => bu(0, 1, -1, 0),
        "m/s2" => bu(0, 1, -2, 0),
        "s" => bu(0, 0, 1, 0),
        "1/s" | "Hz" => bu(0, 0, -1, 0),
        "1/s2" => bu(0, 0, -2, 0),
        "kg" => bu(1, 0, 0, 0),
        "kg/m" => bu(1, -1, 0, 0),
        "kg.m2" => bu(1, 2, 0, 0),
        "N.m" => bu(1, 2, -2, 0),
        "N.m2" => bu(1, 3, -2, 0),
        "N.m/rad" => bu(1, 2, -2, -1),
        "N.m.s/rad" => bu(1, 2, -1, -1),
        "rad/(m.s)" => bu(0, -1, -1, 1),
        "J" => bu(1, 2, -2, 0),
        "W" => bu(1, 2, -3, 0),
        "A" => el(0, 0, 0, 1, 0),
        "A/s" => el(0, 0, -1, 1, 0),
        "V" => el(1, 2, -3, -1, 0),
        "Ohm" => el(1, 2, -3, -2, 0),
        "H" => el(1, 2, -2, -2, 0),
        "N.m/A" => el(1, 2, -2, -1, 0),
        "V.s/rad" => el(1, 2, -2, -1, -1),
        _ => return None,
    })
}

/// The display unit tools like OMEdit and Dymola show a unit in, with its factor
/// (`display = factor * value`): degrees for angles and their rates. The values stay SI.
pub fn display_unit(name: &str) -> Option<(&'static str, f64)> {
    let deg = 180.0 / std::f64::consts::PI;
    match name {
        "rad" => Some(("deg", deg)),
        "rad/s" => Some(("deg/s", deg)),
        "rad/s2" => Some(("deg/s2", deg)),
        _ => None,
    }
}
