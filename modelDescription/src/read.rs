//! A tolerant reader of FMI 2.0 and FMI 3.0 `modelDescription.xml` files from any vendor: what
//! the master and the packager need, in the vocabulary of this crate. Anything the schema
//! allows that they do not use (vendor and per-variable annotations, type definitions, units,
//! ...) is skipped, not rejected. Both versions give the same [`ModelInfo`]; where they differ
//! (FMI 2.0's ModelStructure and `derivative` refer to 1-based variable indices, FMI 3.0's to
//! value references) the reader of that version translates, so that every reference in a
//! [`ModelInfo`] is a position in [`ModelInfo::variables`].

use crate::{BaseType, Causality, FmiVersion, Initial, Variability};
use roxmltree::Node;
use std::collections::HashMap;
use std::fmt;

/// Why a model description cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ReadError {
    /// Not well-formed XML.
    Xml(String),
    /// The root element is not `fmiModelDescription`.
    NotAModelDescription,
    /// `fmiVersion` is neither 2.x nor 3.x.
    Version(String),
    /// A required element or attribute is missing.
    Missing(&'static str),
    /// A model identifier that is not a C identifier: it names the binary, so it must not be a
    /// path.
    ModelIdentifier(String),
    /// A variable's attributes are invalid.
    Variable { variable: String, problem: String },
    /// An array variable (FMI 3.0 `Dimension`): scalars only.
    Array(String),
    /// ModelStructure refers to something that is not there.
    Structure(String),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            ReadError::Xml(e) => write!(f, "modelDescription.xml is not well-formed XML: {e}"),
            ReadError::NotAModelDescription => {
                f.write_str("modelDescription.xml has no fmiModelDescription root")
            }
            ReadError::Version(v) => write!(
                f,
                "fmiVersion is '{v}': FMI 2.0 and FMI 3.0 model descriptions are read"
            ),
            ReadError::Missing(what) => write!(f, "modelDescription.xml has no {what}"),
            ReadError::ModelIdentifier(id) => write!(
                f,
                "modelIdentifier '{id}' is not a C identifier (letters, digits and '_', not \
                 starting with a digit): it names the FMU's binary"
            ),
            ReadError::Variable { variable, problem } => {
                write!(f, "variable '{variable}': {problem}")
            }
            ReadError::Array(name) => write!(
                f,
                "variable '{name}' is an array: only scalar variables are exchanged"
            ),
            ReadError::Structure(e) => write!(f, "ModelStructure: {e}"),
        }
    }
}

impl std::error::Error for ReadError {}

/// One variable of a model description.
#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// The type by which it is exchanged: FMI 2.0 Enumerations are Integers (they are set and
    /// got as such); `None` for types our tables do not have (FMI 3.0 Float32, Int8, ...,
    /// UInt64, Enumeration, Binary, Clock).
    pub base_type: Option<BaseType>,
    /// The type's element name in the file (`Real`, `Enumeration`, `Float64`, `UInt8`, ...).
    pub type_name: String,
    /// For a state derivative: the position of its state in [`ModelInfo::variables`].
    pub derivative_of: Option<usize>,
    /// The `start` attribute, as written.
    pub start: Option<String>,
    /// The `unit` attribute (a unit definition's name), if any.
    pub unit: Option<String>,
    pub description: String,
}

/// What an interface element (`<CoSimulation>`, `<ModelExchange>`) declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Interface {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// Model Exchange: whether `completedIntegratorStep` must be called after each step.
    pub needs_completed_integrator_step: bool,
    /// FMI 3.0 Co-Simulation: whether the FMU has an event mode.
    pub has_event_mode: bool,
}

/// One entry of ModelStructure: a variable and what it depends on (positions). `None`: the
/// dependencies are not declared, so it may depend on every known.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unknown {
    pub variable: usize,
    pub dependencies: Option<Vec<usize>>,
    /// `dependenciesKind`, one per dependency, as written (`dependent`, `constant`, ...).
    pub kinds: Option<Vec<String>>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Experiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub tolerance: Option<f64>,
}

/// What a model description says, read tolerantly.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub fmi_version: FmiVersion,
    /// The GUID (FMI 2.0) or instantiationToken (FMI 3.0).
    pub guid: String,
    pub model_name: String,
    pub co_simulation: Option<Interface>,
    pub model_exchange: Option<Interface>,
    pub variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub event_indicators: usize,
    pub default_experiment: Experiment,
}

/// Whether `s` is a C identifier (what a model identifier must be: it names the binary).
pub fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

fn flag(n: Node, name: &str) -> bool {
    matches!(n.attribute(name), Some("true" | "1"))
}

fn interface(n: Node, version: FmiVersion) -> Result<Interface, ReadError> {
    let id = n.attribute("modelIdentifier").ok_or(ReadError::Missing(
        "modelIdentifier in an interface element",
    ))?;
    if !is_c_identifier(id) {
        return Err(ReadError::ModelIdentifier(id.to_string()));
    }
    Ok(Interface {
        model_identifier: id.to_string(),
        can_handle_variable_communication_step_size: flag(
            n,
            "canHandleVariableCommunicationStepSize",
        ),
        can_get_and_set_fmu_state: flag(n, "canGetAndSetFMUstate")
            || flag(n, "canGetAndSetFMUState"),
        provides_directional_derivative: flag(n, "providesDirectionalDerivative")
            || flag(n, "providesDirectionalDerivatives"),
        needs_completed_integrator_step: match version {
            FmiVersion::Fmi2 => !flag(n, "completedIntegratorStepNotNeeded"),
            FmiVersion::Fmi3 => flag(n, "needsCompletedIntegratorStep"),
        },
        has_event_mode: flag(n, "hasEventMode"),
    })
}

fn attribute<T: std::str::FromStr<Err = crate::UnknownName>>(
    n: Node,
    name: &str,
    default: T,
    variable: &str,
) -> Result<T, ReadError> {
    match n.attribute(name) {
        None => Ok(default),
        Some(s) => s
            .parse()
            .map_err(|e: crate::UnknownName| ReadError::Variable {
                variable: variable.to_string(),
                problem: e.to_string(),
            }),
    }
}

/// A variable's common attributes from its element `v`, its value element `typed` (FMI 2.0's
/// child, FMI 3.0's the element itself) and its type name.
fn variable(v: Node, typed: Node, type_name: &str, k: usize) -> Result<Variable, ReadError> {
    let name = v
        .attribute("name")
        .ok_or_else(|| ReadError::Variable {
            variable: format!("#{}", k + 1),
            problem: "no name".into(),
        })?
        .to_string();
    let bad = |problem: &str| ReadError::Variable {
        variable: name.clone(),
        problem: problem.into(),
    };
    let value_reference = v
        .attribute("valueReference")
        .and_then(|x| x.parse().ok())
        .ok_or_else(|| bad("no valid valueReference"))?;
    let continuous_default = matches!(type_name, "Real" | "Float64" | "Float32");
    let default_variability = if continuous_default {
        Variability::Continuous
    } else {
        Variability::Discrete
    };
    let initial = match v.attribute("initial") {
        None => None,
        Some(_) => Some(attribute(v, "initial", Initial::Exact, &name)?),
    };
    Ok(Variable {
        causality: attribute(v, "causality", Causality::Local, &name)?,
        variability: attribute(v, "variability", default_variability, &name)?,
        initial,
        base_type: None,
        type_name: type_name.to_string(),
        derivative_of: None,
        start: typed.attribute("start").map(str::to_string),
        unit: typed.attribute("unit").map(str::to_string),
        description: v.attribute("description").unwrap_or("").to_string(),
        value_reference,
        name,
    })
}

/// FMI 2.0's `ScalarVariable`s, with their `derivative` attributes (1-based indices) to
/// resolve once all are read.
fn variables2(mv: Node) -> Result<(Vec<Variable>, Vec<Option<String>>), ReadError> {
    let mut variables = Vec::new();
    let mut derivative = Vec::new();
    for (k, sv) in elements(mv)
        .filter(|c| c.tag_name().name() == "ScalarVariable")
        .enumerate()
    {
        let typed = elements(sv)
            .find(|c| {
                matches!(
                    c.tag_name().name(),
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                )
            })
            .ok_or_else(|| ReadError::Variable {
                variable: sv.attribute("name").unwrap_or("?").to_string(),
                problem: "no type element".into(),
            })?;
        let type_name = typed.tag_name().name();
        let mut var = variable(sv, typed, type_name, k)?;
        var.base_type = Some(match type_name {
            "Real" => BaseType::Real,
            "Boolean" => BaseType::Boolean,
            "String" => BaseType::String,
            _ => BaseType::Integer, // Integer, and Enumeration (got and set as Integer)
        });
        derivative.push(typed.attribute("derivative").map(str::to_string));
        variables.push(var);
    }
    Ok((variables, derivative))
}

/// FMI 3.0's typed variable elements (`Float64`, `Int32`, ...), with their `derivative`
/// attributes (value references).
fn variables3(mv: Node) -> Result<(Vec<Variable>, Vec<Option<String>>), ReadError> {
    let mut variables = Vec::new();
    let mut derivative = Vec::new();
    for (k, v) in elements(mv).enumerate() {
        let tag = v.tag_name().name();
        let mut var = variable(v, v, tag, k)?;
        if elements(v).any(|c| c.tag_name().name() == "Dimension") {
            return Err(ReadError::Array(var.name));
        }
        var.base_type = match tag {
            "Float64" => Some(BaseType::Real),
            "Int32" => Some(BaseType::Integer),
            "Boolean" => Some(BaseType::Boolean),
            "String" => Some(BaseType::String),
            _ => None,
        };
        if tag == "String" {
            var.start = child(v, "Start").and_then(|s| s.attribute("value").map(str::to_string));
        }
        derivative.push(v.attribute("derivative").map(str::to_string));
        variables.push(var);
    }
    Ok((variables, derivative))
}

/// Resolves references of one version to positions: FMI 2.0's 1-based indices, FMI 3.0's
/// value references.
struct Resolver {
    version: FmiVersion,
    count: usize,
    by_vr: HashMap<u32, usize>,
}

impl Resolver {
    fn position(&self, text: &str) -> Option<usize> {
        match self.version {
            FmiVersion::Fmi2 => text
                .parse::<usize>()
                .ok()
                .filter(|i| *i >= 1 && *i <= self.count)
                .map(|i| i - 1),
            FmiVersion::Fmi3 => text
                .parse::<u32>()
                .ok()
                .and_then(|r| self.by_vr.get(&r).copied()),
        }
    }

    fn what(&self) -> &'static str {
        match self.version {
            FmiVersion::Fmi2 => "variable indices",
            FmiVersion::Fmi3 => "value references of variables",
        }
    }

    fn unknown(&self, u: Node) -> Result<Unknown, ReadError> {
        let key = match self.version {
            FmiVersion::Fmi2 => "index",
            FmiVersion::Fmi3 => "valueReference",
        };
        let at = u.attribute(key).unwrap_or("");
        let variable = self.position(at).ok_or_else(|| {
            ReadError::Structure(format!(
                "{} refers to {key} '{at}', which no variable has",
                u.tag_name().name()
            ))
        })?;
        let dependencies = match u.attribute("dependencies") {
            None => None,
            Some(d) => Some(
                d.split_whitespace()
                    .map(|x| self.position(x))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| {
                        ReadError::Structure(format!("dependencies '{d}' are not {}", self.what()))
                    })?,
            ),
        };
        let kinds = u
            .attribute("dependenciesKind")
            .map(|k| k.split_whitespace().map(str::to_string).collect());
        Ok(Unknown {
            variable,
            dependencies,
            kinds,
        })
    }

    /// The unknowns of one kind: FMI 2.0's `<group><Unknown/></group>`, FMI 3.0's
    /// `<element/>`s.
    fn unknowns(
        &self,
        ms: Option<Node>,
        fmi2: &str,
        fmi3: &str,
    ) -> Result<Vec<Unknown>, ReadError> {
        let Some(ms) = ms else {
            return Ok(Vec::new());
        };
        let nodes: Vec<Node> = match self.version {
            FmiVersion::Fmi2 => child(ms, fmi2)
                .map(|g| {
                    elements(g)
                        .filter(|c| c.tag_name().name() == "Unknown")
                        .collect()
                })
                .unwrap_or_default(),
            FmiVersion::Fmi3 => elements(ms)
                .filter(|c| c.tag_name().name() == fmi3)
                .collect(),
        };
        nodes.into_iter().map(|u| self.unknown(u)).collect()
    }
}

impl ModelInfo {
    /// Reads a model description of FMI 2.0 or 3.0.
    pub fn parse(xml: &str) -> Result<Self, ReadError> {
        let doc = roxmltree::Document::parse(xml).map_err(|e| ReadError::Xml(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(ReadError::NotAModelDescription);
        }
        let version = root.attribute("fmiVersion").unwrap_or("");
        let fmi_version = FmiVersion::from_attribute(version)
            .ok_or_else(|| ReadError::Version(version.to_string()))?;
        let guid = match fmi_version {
            FmiVersion::Fmi2 => root.attribute("guid").ok_or(ReadError::Missing("guid"))?,
            FmiVersion::Fmi3 => root
                .attribute("instantiationToken")
                .ok_or(ReadError::Missing("instantiationToken"))?,
        }
        .to_string();
        let co_simulation = child(root, "CoSimulation")
            .map(|n| interface(n, fmi_version))
            .transpose()?;
        let model_exchange = child(root, "ModelExchange")
            .map(|n| interface(n, fmi_version))
            .transpose()?;
        let mv = child(root, "ModelVariables").ok_or(ReadError::Missing("ModelVariables"))?;
        let (mut variables, derivative) = match fmi_version {
            FmiVersion::Fmi2 => variables2(mv)?,
            FmiVersion::Fmi3 => variables3(mv)?,
        };
        let resolver = Resolver {
            version: fmi_version,
            count: variables.len(),
            by_vr: variables
                .iter()
                .enumerate()
                .map(|(i, v)| (v.value_reference, i))
                .collect(),
        };
        for (k, d) in derivative.iter().enumerate() {
            if let Some(d) = d {
                let state = resolver.position(d).ok_or_else(|| ReadError::Variable {
                    variable: variables[k].name.clone(),
                    problem: format!("its derivative attribute '{d}' names no variable"),
                })?;
                variables[k].derivative_of = Some(state);
            }
        }
        let ms = child(root, "ModelStructure");
        let outputs = resolver.unknowns(ms, "Outputs", "Output")?;
        let derivatives = resolver.unknowns(ms, "Derivatives", "ContinuousStateDerivative")?;
        let initial_unknowns = resolver.unknowns(ms, "InitialUnknowns", "InitialUnknown")?;
        let event_indicators = match fmi_version {
            FmiVersion::Fmi2 => root
                .attribute("numberOfEventIndicators")
                .and_then(|n| n.parse().ok())
                .unwrap_or(0),
            FmiVersion::Fmi3 => ms.map_or(0, |ms| {
                elements(ms)
                    .filter(|c| c.tag_name().name() == "EventIndicator")
                    .count()
            }),
        };
        let de = child(root, "DefaultExperiment");
        let num = |name: &str| de.and_then(|d| d.attribute(name)?.parse::<f64>().ok());
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(ModelInfo {
            fmi_version,
            guid,
            model_name: root.attribute("modelName").unwrap_or("").to_string(),
            co_simulation,
            model_exchange,
            variables,
            by_name,
            outputs,
            derivatives,
            initial_unknowns,
            event_indicators,
            default_experiment: Experiment {
                start_time: num("startTime"),
                stop_time: num("stopTime"),
                step_size: num("stepSize"),
                tolerance: num("tolerance"),
            },
        })
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|i| &self.variables[*i])
    }

    /// The position of the variable named `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The continuous states: positions of the variables that a derivative names, in the
    /// order of the derivatives (the order of the state vector of Model Exchange).
    pub fn states(&self) -> Vec<usize> {
        self.variables
            .iter()
            .filter_map(|v| v.derivative_of)
            .collect()
    }

    /// Whether the output at position `output` depends directly on the input at `input`.
    pub fn depends(&self, output: usize, input: usize) -> bool {
        match self.outputs.iter().find(|u| u.variable == output) {
            Some(Unknown {
                dependencies: Some(deps),
                ..
            }) => deps.contains(&input),
            // Not listed, or listed without dependencies: it may depend on every input.
            _ => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_valid_extras_are_accepted() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"/>
  <VendorAnnotations><Tool name="T"><Anything/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="input"><Real start="0"/><Annotations><Tool name="T"/></Annotations></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="output"><Enumeration declaredType="E"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let m = ModelInfo::parse(xml).unwrap();
        let u = m.variable("u").unwrap();
        assert_eq!((u.value_reference, u.causality), (1, Causality::Input));
        assert_eq!(
            m.variable("y").unwrap().variability,
            Variability::Continuous
        );
        let e = m.variable("e").unwrap();
        assert_eq!(
            (e.base_type, e.type_name.as_str()),
            (Some(BaseType::Integer), "Enumeration")
        );
        assert!(m.depends(1, 0));
        let cs = m.co_simulation.as_ref().unwrap();
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(matches!(
            ModelInfo::parse(&xml.replace("index=\"2\"", "index=\"7\"")),
            Err(ReadError::Structure(_))
        ));
        assert_eq!(
            ModelInfo::parse(&xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")).unwrap_err(),
            ReadError::Version("1.0".into())
        );
        assert!(
            ModelInfo::parse(&xml.replace("causality=\"input\"", "causality=\"Input\""))
                .unwrap_err()
                .to_string()
                .contains("'Input' is not a causality")
        );
    }

    #[test]
    fn model_identifiers_must_be_c_identifiers() {
        for bad in [
            "../../outside/JointPD",
            "/abs/path",
            "a b",
            "1abc",
            "",
            "x.so",
        ] {
            let xml = format!(
                r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <CoSimulation modelIdentifier="{bad}"/><ModelVariables/></fmiModelDescription>"#
            );
            assert_eq!(
                ModelInfo::parse(&xml).unwrap_err(),
                ReadError::ModelIdentifier(bad.to_string()),
                "{bad}"
            );
        }
        assert!(is_c_identifier("_Joint_PD2"));
    }

    #[test]
    fn fmi3_structure_refers_to_value_references() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <ModelExchange modelIdentifier="M" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="9" causality="independent"/>
    <Float64 name="u" valueReference="4" causality="input" start="0" unit="m"/>
    <Float64 name="x" valueReference="7" causality="output"/>
    <Float64 name="der(x)" valueReference="3" derivative="7"/>
    <UInt8 name="b" valueReference="5" causality="output"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="4"/>
    <Output valueReference="5" dependencies=""/>
    <ContinuousStateDerivative valueReference="3" dependencies="7 4" dependenciesKind="dependent constant"/>
    <EventIndicator valueReference="7"/>
  </ModelStructure>
</fmiModelDescription>"#;
        let m = ModelInfo::parse(xml).unwrap();
        assert_eq!(m.fmi_version, FmiVersion::Fmi3);
        assert_eq!(m.guid, "{t}");
        let (u, x, b) = (
            m.position("u").unwrap(),
            m.position("x").unwrap(),
            m.position("b").unwrap(),
        );
        assert_eq!(m.variables[0].causality, Causality::Independent);
        assert!(m.depends(x, u));
        assert!(!m.depends(b, u));
        assert_eq!(m.variables[b].base_type, None);
        assert_eq!(m.states(), vec![x]);
        assert_eq!(m.derivatives[0].dependencies, Some(vec![x, u]));
        assert_eq!(m.event_indicators, 1);
        let me = m.model_exchange.as_ref().unwrap();
        assert!(me.needs_completed_integrator_step);
        assert!(matches!(
            ModelInfo::parse(&xml.replace("dependencies=\"4\"", "dependencies=\"8\"")),
            Err(ReadError::Structure(_))
        ));
        assert_eq!(
            ModelInfo::parse(&xml.replace(
                "<Float64 name=\"x\" valueReference=\"7\" causality=\"output\"/>",
                "<Float64 name=\"x\" valueReference=\"7\" causality=\"output\"><Dimension start=\"2\"/></Float64>"
            ))
            .unwrap_err(),
            ReadError::Array("x".into())
        );
    }

    /// Every committed model description of ours reads back into the table it came from.
    #[test]
    fn our_own_descriptions_read_back() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut read = 0;
        for sub in ["", "fmi3"] {
            for entry in std::fs::read_dir(dir.join(sub)).unwrap().flatten() {
                let path = entry.path();
                if path.extension().is_some_and(|e| e == "xml") {
                    let text = std::fs::read_to_string(&path).unwrap();
                    let m = ModelInfo::parse(&text)
                        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                    assert!(m.co_simulation.is_some() && m.model_exchange.is_some());
                    assert!(!m.variables.is_empty());
                    read += 1;
                }
            }
        }
        assert!(read >= 16, "{read} files");
    }
}
