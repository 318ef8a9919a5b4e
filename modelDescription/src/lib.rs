//! The FMI vocabulary (versions, causality, variability, initial, base types), the variable
//! table of one FMU and the FMI 2.0 / 3.0 `modelDescription.xml` derived from it, and (feature
//! `read`) a tolerant reader of any vendor's FMI 2.0 / 3.0 model descriptions.
//!
//! One table per FMU is the single source of truth: the XML, the get/set dispatch of the
//! export layer (`fmu-export`), the generated documentation and the tests all read it.

#![forbid(unsafe_code)]

#[cfg(feature = "read")]
pub mod read;
mod units;
mod vocabulary;
mod xml;
mod xml3;

pub use units::{display_unit, unit_definition, BaseUnit};
pub use vocabulary::{BaseType, Causality, FmiVersion, Initial, UnknownName, Value, Variability};

/// One row of the variable table.
#[derive(Clone, Debug)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub base_type: BaseType,
    pub start: Option<Value>,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// For outputs and state derivatives: the value references of the inputs and continuous
    /// states it depends on (FMI's knowns; an input among them is direct feedthrough).
    /// `Some(vec![])` means no dependency. A state output depends on its state, which
    /// [`ModelDescription::dependencies`] adds.
    pub depends_on: Option<Vec<u32>>,
    /// Those of `depends_on` that enter with a constant factor (`dependenciesKind="constant"`:
    /// the partial derivative is the same at every point); the others are `dependent`.
    pub constant_in: Vec<u32>,
    /// For a state derivative: the value reference of its continuous state (Model Exchange).
    pub derivative_of: Option<u32>,
    /// An event indicator of Model Exchange (its sign changes are state events).
    pub event_indicator: bool,
}

impl ScalarVariable {
    fn new(name: &str, description: &str, base_type: BaseType) -> Self {
        ScalarVariable {
            name: name.to_string(),
            value_reference: 0,
            description: description.to_string(),
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: None,
            base_type,
            start: None,
            unit: None,
            min: None,
            max: None,
            depends_on: None,
            constant_in: Vec::new(),
            derivative_of: None,
            event_indicator: false,
        }
    }
    pub fn real(name: &str, description: &str) -> Self {
        Self::new(name, description, BaseType::Real)
    }
    pub fn integer(name: &str, description: &str) -> Self {
        let mut v = Self::new(name, description, BaseType::Integer);
        v.variability = Variability::Discrete;
        v
    }
    pub fn boolean(name: &str, description: &str) -> Self {
        let mut v = Self::new(name, description, BaseType::Boolean);
        v.variability = Variability::Discrete;
        v
    }
    /// A continuous input with a start value.
    pub fn input(mut self, start: impl Into<Value>) -> Self {
        let start = start.into();
        self.causality = Causality::Input;
        if self.base_type != BaseType::Real {
            self.variability = Variability::Discrete;
        }
        self.start = Some(start);
        self
    }
    /// An output whose initial value is its start value (`initial="exact"`): the state.
    pub fn state_output(self, start: f64) -> Self {
        Self {
            start: Some(Value::Real(start)),
            depends_on: Some(vec![]),
            ..self.kind(Causality::Output, Variability::Continuous, Initial::Exact)
        }
    }
    /// An output computed by the model (`initial="calculated"`), depending on the given inputs
    /// and states.
    pub fn output(mut self, depends_on: Vec<u32>) -> Self {
        self.causality = Causality::Output;
        self.initial = Some(Initial::Calculated);
        self.depends_on = Some(depends_on);
        self
    }
    /// The time derivative of the continuous state `state` (Model Exchange), computed by the
    /// model from the states and inputs in `depends_on`: a local, calculated variable whose
    /// `derivative` attribute names the state.
    pub fn derivative_of(self, state: u32, depends_on: Vec<u32>) -> Self {
        Self {
            derivative_of: Some(state),
            depends_on: Some(depends_on),
            ..self.kind(
                Causality::Local,
                Variability::Continuous,
                Initial::Calculated,
            )
        }
    }
    /// An event indicator of Model Exchange: a local, calculated Real whose sign changes are
    /// state events (FMI 2.0 counts them in `numberOfEventIndicators`, in the order of their
    /// value references; FMI 3.0 lists them in ModelStructure).
    pub fn event_indicator(self) -> Self {
        Self {
            event_indicator: true,
            ..self.kind(
                Causality::Local,
                Variability::Continuous,
                Initial::Calculated,
            )
        }
    }
    /// A parameter set before initialisation (`variability="fixed"`).
    pub fn fixed(self, start: impl Into<Value>) -> Self {
        Self {
            start: Some(start.into()),
            ..self.kind(Causality::Parameter, Variability::Fixed, Initial::Exact)
        }
    }
    /// A parameter that may change between communication steps (`variability="tunable"`).
    pub fn tunable(self, start: impl Into<Value>) -> Self {
        Self {
            start: Some(start.into()),
            ..self.kind(Causality::Parameter, Variability::Tunable, Initial::Exact)
        }
    }
    /// A parameter computed from the others at initialisation.
    pub fn calculated_parameter(self) -> Self {
        self.kind(
            Causality::CalculatedParameter,
            Variability::Fixed,
            Initial::Calculated,
        )
    }
    /// The causality, variability and initial of a builder above.
    fn kind(self, causality: Causality, variability: Variability, initial: Initial) -> Self {
        Self {
            causality,
            variability,
            initial: Some(initial),
            ..self
        }
    }
    /// Marks dependencies that enter with a constant factor (`dependenciesKind="constant"`,
    /// e.g. `der(q) = q'`); each must be among the declared dependencies.
    pub fn constant_in(mut self, knowns: Vec<u32>) -> Self {
        self.constant_in = knowns;
        self
    }
    pub fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    /// A value that must be > 0. FMI's `min` is inclusive, so the declared bound is the
    /// smallest positive normal double: what the XML says is exactly what a set accepts.
    pub fn positive(self) -> Self {
        self.min(f64::MIN_POSITIVE)
    }
    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    /// Whether the importer may set this variable in the given phase (FMI 2.0, section 3.2.3 and
    /// the CS state table): `None` when allowed, else the reason.
    pub fn settable(&self, phase: SetPhase) -> Result<(), &'static str> {
        if self.variability == Variability::Constant {
            return Err("it is a constant");
        }
        let has_start = matches!(self.initial, Some(Initial::Exact | Initial::Approx));
        match (phase, self.causality) {
            (SetPhase::ContinuousTime, Causality::Input)
                if self.variability != Variability::Continuous =>
            {
                Err("it is a discrete input, settable in event mode only")
            }
            (_, Causality::Input) => Ok(()),
            (SetPhase::ContinuousTime, _) => {
                Err("in continuous-time mode only continuous inputs can be set")
            }
            (SetPhase::Instantiated | SetPhase::Initialization, _) if has_start => Ok(()),
            (SetPhase::Stepping, Causality::Parameter)
                if self.variability == Variability::Tunable =>
            {
                Ok(())
            }
            (SetPhase::Stepping, Causality::Parameter) => {
                Err("it is a fixed parameter, settable only before fmi2ExitInitializationMode")
            }
            (_, Causality::Output) if has_start => {
                Err("it is an output, settable only before fmi2ExitInitializationMode")
            }
            _ => Err("its causality and initial attribute do not allow setting it"),
        }
    }
}

/// The phase of a slave in which a set call happens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetPhase {
    Instantiated,
    Initialization,
    /// Co-Simulation step complete, or Model Exchange event mode: inputs and tunable
    /// parameters.
    Stepping,
    /// Model Exchange continuous-time mode: continuous inputs only.
    ContinuousTime,
}

/// The `DefaultExperiment` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: Option<f64>,
}

/// Capability flags we declare (docs/fmi.md). Only flags that the export layer
/// implements truthfully are offered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// Declare `<ModelExchange>` beside `<CoSimulation>` (one binary serves both).
    pub model_exchange: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    /// The model computes exact partial derivatives of its ModelStructure's unknowns with
    /// respect to states and inputs (FMI 2.0 `providesDirectionalDerivative`, FMI 3.0
    /// `providesDirectionalDerivatives` and `providesAdjointDerivatives`).
    pub provides_directional_derivatives: bool,
}

impl Default for Capabilities {
    fn default() -> Self {
        Capabilities {
            model_exchange: true,
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivatives: false,
        }
    }
}

/// Log categories every flexarm FMU offers (names from the FMI 2.0 standard, section 2.2.4).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Messages of status fmi2Warning"),
    ("logStatusDiscard", "Messages of status fmi2Discard"),
    ("logStatusError", "Messages of status fmi2Error"),
    ("logStatusFatal", "Messages of status fmi2Fatal"),
    (
        "logAll",
        "All messages, including informational ones (fmi2OK)",
    ),
];

/// Everything `modelDescription.xml` says about one FMU.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub model_name: String,
    pub model_identifier: String,
    pub description: String,
    pub version: String,
    pub generation_tool: String,
    pub capabilities: Capabilities,
    pub default_experiment: Option<DefaultExperiment>,
    variables: Vec<ScalarVariable>,
    /// Units beyond the built-in table ([`unit_definition`]), defined by the model.
    units: Vec<(&'static str, BaseUnit)>,
}

impl ModelDescription {
    pub fn new(model_name: &str, model_identifier: &str, description: &str) -> Self {
        ModelDescription {
            model_name: model_name.to_string(),
            model_identifier: model_identifier.to_string(),
            description: description.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            generation_tool: format!("flexarm {}", env!("CARGO_PKG_VERSION")),
            capabilities: Capabilities::default(),
            default_experiment: None,
            variables: Vec::new(),
            units: Vec::new(),
        }
    }

    /// Defines a unit the built-in table lacks (e.g. `"rpm"` or `"degC"`), by its SI
    /// decomposition; variables may then use it.
    pub fn define_unit(&mut self, name: &'static str, base: BaseUnit) {
        self.units.retain(|(n, _)| *n != name);
        self.units.push((name, base));
    }

    /// The SI decomposition of `name`: a unit this model defined, or the built-in table's.
    pub fn base_unit(&self, name: &str) -> Option<BaseUnit> {
        self.units
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, b)| *b)
            .or_else(|| unit_definition(name))
    }

    /// Appends a variable, assigns it the next value reference and returns that reference.
    /// Value references are dense (`0..n`) and unique across all base types, so that the
    /// slave ABI resolves them by indexing.
    pub fn add(&mut self, mut var: ScalarVariable) -> u32 {
        let vr = self.variables.len() as u32;
        var.value_reference = vr;
        self.variables.push(var);
        vr
    }

    /// Adds dependencies to the output or derivative `vr` (knowns declared after it, such as
    /// states that come later in the table).
    pub fn depends_also(&mut self, vr: u32, knowns: &[u32]) {
        if let Some(v) = self.variables.get_mut(vr as usize) {
            v.depends_on.get_or_insert_with(Vec::new).extend(knowns);
        }
    }

    pub fn variables(&self) -> &[ScalarVariable] {
        &self.variables
    }

    /// The variable with this value reference.
    pub fn variable(&self, vr: u32) -> Option<&ScalarVariable> {
        self.variables.get(vr as usize)
    }

    pub fn by_name(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The continuous states and their derivatives, `(state, derivative)` value references,
    /// in the order of the state vector of Model Exchange (the order of the derivatives).
    /// The knowns an output or a derivative depends on, in value-reference order, each with
    /// whether it enters with a constant factor: the declared ones, and for a state output the
    /// state itself (constant). `None`: not declared, so it may depend on every known.
    pub fn dependencies(&self, v: &ScalarVariable) -> Option<Vec<(u32, bool)>> {
        let mut deps: Vec<(u32, bool)> = v
            .depends_on
            .as_ref()?
            .iter()
            .map(|d| (*d, v.constant_in.contains(d)))
            .collect();
        let vr = v.value_reference;
        let is_state = self.variables.iter().any(|w| w.derivative_of == Some(vr));
        if v.causality == Causality::Output && is_state && !deps.iter().any(|(d, _)| *d == vr) {
            deps.push((vr, true));
        }
        deps.sort_unstable();
        deps.dedup();
        Some(deps)
    }

    /// The event indicators, in value-reference order (the order of `fmi2GetEventIndicators`).
    pub fn event_indicators(&self) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| v.event_indicator)
            .map(|v| v.value_reference)
            .collect()
    }

    pub fn states(&self) -> Vec<(u32, u32)> {
        self.variables
            .iter()
            .filter_map(|v| v.derivative_of.map(|s| (s, v.value_reference)))
            .collect()
    }

    /// Checks the rules of FMI 2.0 section 2.2.7 that a table can break: unique names,
    /// start values where `initial` requires one and none where it forbids one, valid
    /// combinations of causality, variability and initial, known units, dependencies on inputs.
    pub fn validate(&self) -> Result<(), String> {
        let mut names = std::collections::HashSet::new();
        for v in &self.variables {
            let ctx = |m: &str| format!("variable '{}': {m}", v.name);
            if !names.insert(v.name.as_str()) {
                return Err(ctx("duplicate name"));
            }
            if matches!(
                v.causality,
                Causality::Independent | Causality::StructuralParameter
            ) {
                return Err(ctx(
                    "a table has no independent variable (FMI 3.0's writer adds time) and no \
                     structural parameters (no configuration mode)",
                ));
            }
            if let Some(s) = &v.start {
                if s.base_type() != v.base_type {
                    return Err(ctx("start value has the wrong type"));
                }
                if let Value::Real(x) = s {
                    if !x.is_finite() {
                        return Err(ctx("start value is not finite"));
                    }
                    if v.min.is_some_and(|m| *x < m) || v.max.is_some_and(|m| *x > m) {
                        let bound =
                            |b: Option<f64>, none: &str| b.map_or(none.into(), |b| format!("{b}"));
                        return Err(ctx(&format!(
                            "start value {x} outside [{}, {}]",
                            bound(v.min, "-inf"),
                            bound(v.max, "inf")
                        )));
                    }
                }
            }
            match (v.causality, v.initial) {
                (Causality::Input, None) if v.start.is_none() => {
                    return Err(ctx("an input needs a start value"))
                }
                (Causality::Input, Some(_)) => return Err(ctx("an input has no initial")),
                (Causality::Parameter, Some(Initial::Exact)) if v.start.is_none() => {
                    return Err(ctx("a parameter needs a start value"))
                }
                (Causality::Parameter, Some(Initial::Exact)) => {}
                (Causality::Parameter, _) => return Err(ctx("a parameter has initial=exact")),
                (Causality::CalculatedParameter, Some(Initial::Calculated | Initial::Approx)) => {}
                (Causality::CalculatedParameter, _) => {
                    return Err(ctx(
                        "a calculated parameter has initial=calculated or approx",
                    ))
                }
                (_, Some(Initial::Calculated)) if v.start.is_some() => {
                    return Err(ctx("initial=calculated forbids a start value"))
                }
                (_, Some(Initial::Exact | Initial::Approx)) if v.start.is_none() => {
                    return Err(ctx("initial=exact/approx needs a start value"))
                }
                _ => {}
            }
            let param = matches!(
                v.causality,
                Causality::Parameter | Causality::CalculatedParameter
            );
            let fixed_or_tunable =
                matches!(v.variability, Variability::Fixed | Variability::Tunable);
            if param != fixed_or_tunable {
                return Err(ctx("parameters, and only they, are fixed or tunable"));
            }
            if v.base_type != BaseType::Real && v.variability == Variability::Continuous {
                return Err(ctx("only Real variables can be continuous"));
            }
            if let Some(u) = v.unit {
                if self.base_unit(u).is_none() {
                    return Err(ctx(&format!("unit '{u}' has no definition")));
                }
            }
            let is_state = |vr: u32| self.variables.iter().any(|w| w.derivative_of == Some(vr));
            if let Some(state) = v.derivative_of {
                match self.variable(state) {
                    Some(s)
                        if s.base_type == BaseType::Real
                            && s.variability == Variability::Continuous
                            && matches!(s.initial, Some(Initial::Exact | Initial::Approx)) => {}
                    _ => {
                        return Err(ctx(
                            "a derivative's state is a continuous Real with a start value",
                        ))
                    }
                }
                if self
                    .variables
                    .iter()
                    .filter(|w| w.derivative_of == Some(state))
                    .count()
                    > 1
                {
                    return Err(ctx("a state has two derivatives"));
                }
                if v.base_type != BaseType::Real || v.initial != Some(Initial::Calculated) {
                    return Err(ctx("a derivative is a calculated Real"));
                }
            }
            if let Some(deps) = &v.depends_on {
                let derivative = v.derivative_of.is_some();
                if v.causality != Causality::Output && !derivative {
                    return Err(ctx("only outputs and derivatives declare dependencies"));
                }
                for d in deps {
                    match self.variable(*d) {
                        Some(i) if i.causality == Causality::Input => {}
                        Some(_) if is_state(*d) => {}
                        _ => {
                            return Err(ctx("depends on something that is not an input or a state"))
                        }
                    }
                }
                if v.constant_in.iter().any(|c| !deps.contains(c)) {
                    return Err(ctx("a constant dependency is not among its dependencies"));
                }
            }
        }
        if let Some(e) = &self.default_experiment {
            let positive = |x: f64| x.is_finite() && x > 0.0;
            if !(e.start_time.is_finite()
                && e.stop_time.is_finite()
                && e.stop_time > e.start_time
                && positive(e.step_size))
            {
                return Err(format!(
                    "DefaultExperiment needs a finite startTime < stopTime and a stepSize > 0, got {}, {} and {}",
                    e.start_time, e.stop_time, e.step_size
                ));
            }
        }
        Ok(())
    }

    /// The GUID: a name-based (v5) UUID of the description itself, so that it changes
    /// whenever anything in the XML changes and two different FMUs never share one.
    pub fn guid(&self) -> String {
        let body = xml::write(self, "");
        let ns = uuid::Uuid::NAMESPACE_OID;
        format!("{{{}}}", uuid::Uuid::new_v5(&ns, body.as_bytes()))
    }

    /// The complete `modelDescription.xml`.
    pub fn to_xml(&self) -> String {
        xml::write(self, &self.guid())
    }

    /// The FMI 3.0 `modelDescription.xml` of the same table. Its `instantiationToken` is the
    /// FMI 2.0 GUID: both identify the variable table the binary serves.
    pub fn to_xml3(&self) -> String {
        xml3::write(self, &self.guid())
    }

    /// The `modelDescription.xml` of `version`.
    pub fn to_xml_of(&self, version: FmiVersion) -> String {
        match version {
            FmiVersion::Fmi2 => self.to_xml(),
            FmiVersion::Fmi3 => self.to_xml3(),
        }
    }

    /// The value reference of FMI 3.0's independent variable `time`: the first after the
    /// table's (so that every other reference is the same in both versions).
    pub fn independent_reference(&self) -> u32 {
        self.variables().len() as u32
    }

    /// Human documentation (`documentation/index.html`) generated from the same table.
    pub fn to_html(&self) -> String {
        xml::html(self)
    }
}
