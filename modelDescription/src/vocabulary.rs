//! The terms of the FMI standard every crate of ours speaks: the FMI version, a variable's
//! causality, variability and initial attribute, and the base types with their values. Each
//! attribute reads and writes the spelling of the standard (`as_str`, `FromStr`).

use std::fmt;
use std::str::FromStr;

/// The FMI version of a model description, an archive or an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    pub const ALL: [FmiVersion; 2] = [FmiVersion::Fmi2, FmiVersion::Fmi3];

    /// The `fmiVersion` attribute's value.
    pub fn as_str(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "2.0",
            FmiVersion::Fmi3 => "3.0",
        }
    }

    /// The prefix of the version's C functions (`fmi2`, `fmi3`).
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }

    /// The version of an `fmiVersion` attribute (`2.0`, `2.0.4`, `3.0-beta`, ...).
    pub fn from_attribute(s: &str) -> Option<FmiVersion> {
        if s.starts_with("2.") {
            Some(FmiVersion::Fmi2)
        } else if s.starts_with("3.") {
            Some(FmiVersion::Fmi3)
        } else {
            None
        }
    }
}

impl fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "FMI {}", self.as_str())
    }
}

/// An attribute value that is not one of the standard's names for it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    pub attribute: &'static str,
    pub value: String,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "'{}' is not a {} of FMI", self.value, self.attribute)
    }
}

impl std::error::Error for UnknownName {}

/// An enum of attribute values with the standard's spellings.
macro_rules! attribute {
    ($(#[$m:meta])* $name:ident, $attr:literal { $($(#[$vm:meta])* $variant:ident = $text:literal,)* }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$vm])* $variant,)*
        }

        impl $name {
            /// The standard's spelling.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)*
                }
            }
        }

        impl FromStr for $name {
            type Err = UnknownName;
            fn from_str(s: &str) -> Result<Self, UnknownName> {
                match s {
                    $($text => Ok($name::$variant),)*
                    _ => Err(UnknownName {
                        attribute: $attr,
                        value: s.to_string(),
                    }),
                }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

attribute!(
    /// `causality` of a variable.
    Causality, "causality" {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        /// FMI 3.0 only; never in a table of ours (no configuration mode).
        StructuralParameter = "structuralParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        /// The independent variable (time); FMI 3.0's writer adds it after the table.
        Independent = "independent",
    }
);

attribute!(
    /// `variability` of a variable.
    Variability, "variability" {
        Constant = "constant", Fixed = "fixed", Tunable = "tunable",
        Discrete = "discrete", Continuous = "continuous",
    }
);

attribute!(
    /// `initial` of a variable.
    Initial, "initial" { Exact = "exact", Approx = "approx", Calculated = "calculated", }
);

/// The base types our tables have: FMI 2.0's Real, Integer, Boolean and String, which FMI
/// 3.0 calls Float64, Int32, Boolean and String.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    /// The type's element name in an FMI 2.0 model description (and SSP's connector type).
    pub fn fmi2_name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }

    /// The type's element name in an FMI 3.0 model description.
    pub fn fmi3_name(self) -> &'static str {
        match self {
            BaseType::Real => "Float64",
            BaseType::Integer => "Int32",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }

    /// The name `version` gives the type.
    pub fn name(self, version: FmiVersion) -> &'static str {
        match version {
            FmiVersion::Fmi2 => self.fmi2_name(),
            FmiVersion::Fmi3 => self.fmi3_name(),
        }
    }
}

impl fmt::Display for BaseType {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.fmi2_name())
    }
}

/// A value of one of the base types (start values, stored values).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}

impl From<i32> for Value {
    fn from(x: i32) -> Self {
        Value::Integer(x)
    }
}

impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Boolean(x)
    }
}

impl Value {
    pub fn base_type(&self) -> BaseType {
        match self {
            Value::Real(_) => BaseType::Real,
            Value::Integer(_) => BaseType::Integer,
            Value::Boolean(_) => BaseType::Boolean,
            Value::String(_) => BaseType::String,
        }
    }
    /// The zero of a base type, used for variables without a start value.
    pub fn zero(t: BaseType) -> Value {
        match t {
            BaseType::Real => Value::Real(0.0),
            BaseType::Integer => Value::Integer(0),
            BaseType::Boolean => Value::Boolean(false),
            BaseType::String => Value::String(String::new()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_round_trip_the_standards_spelling() {
        for c in [
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::StructuralParameter,
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Independent,
        ] {
            assert_eq!(c.as_str().parse::<Causality>(), Ok(c));
        }
        for v in [
            Variability::Constant,
            Variability::Fixed,
            Variability::Tunable,
            Variability::Discrete,
            Variability::Continuous,
        ] {
            assert_eq!(v.as_str().parse::<Variability>(), Ok(v));
        }
        let e = "Input".parse::<Causality>().unwrap_err();
        assert_eq!(e.to_string(), "'Input' is not a causality of FMI");
        assert_eq!(FmiVersion::from_attribute("2.0.4"), Some(FmiVersion::Fmi2));
        assert_eq!(
            FmiVersion::from_attribute("3.0-rc.2"),
            Some(FmiVersion::Fmi3)
        );
        assert_eq!(FmiVersion::from_attribute("1.0"), None);
    }
}
