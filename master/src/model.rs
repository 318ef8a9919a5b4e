//! What the master needs from an FMU's `modelDescription.xml`, FMI 2.0 or 3.0, read
//! tolerantly: anything the schema allows that we do not use (vendor and per-variable
//! annotations, type definitions, ...) is skipped, not rejected. Both versions give the same
//! [`ModelInfo`]; where they differ (FMI 2.0's ModelStructure refers to 1-based variable
//! indices, FMI 3.0's to value references) the reader of that version translates.

use std::collections::HashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// FMI 2.0 Real, FMI 3.0 Float64.
    Real,
    /// FMI 2.0 Integer, FMI 3.0 Int32.
    Integer,
    Boolean,
    String,
    Enumeration,
    /// An FMI 3.0 type the master does not exchange (Float32, Int8, UInt64, Binary, Clock...).
    Other,
}

/// The FMI version of a model description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: String,
    pub variability: String,
    /// 1-based index in ModelVariables (what FMI 2.0's ModelStructure refers to).
    pub index: usize,
}

#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub fmi_version: FmiVersion,
    /// The GUID (FMI 2.0) or instantiationToken (FMI 3.0).
    pub guid: String,
    pub model_name: String,
    pub model_identifier: String,
    pub variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
    /// For each output (variable position): positions of the inputs it depends on directly.
    /// `None`: dependencies not declared, so it may depend on every input.
    pub output_dependencies: HashMap<usize, Option<Vec<usize>>>,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_step: Option<f64>,
    pub variable_step: bool,
    /// The Model Exchange interface, when the FMU declares one.
    pub model_exchange: Option<ModelExchangeInfo>,
}

/// What the master needs of `<ModelExchange>`.
#[derive(Clone, Debug)]
pub struct ModelExchangeInfo {
    pub model_identifier: String,
    /// Continuous states: the Real variables with a `derivative` attribute.
    pub states: usize,
    pub event_indicators: usize,
    pub completed_integrator_step_not_needed: bool,
}

fn attr<'a>(n: roxmltree::Node<'a, '_>, name: &str) -> Option<&'a str> {
    n.attribute(name)
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// FMI 2.0's `ScalarVariable`s, and the number of derivatives among them.
fn variables2(mv: roxmltree::Node) -> Result<(Vec<Variable>, usize), String> {
    let mut derivatives = 0;
    let mut variables = Vec::new();
    for (k, sv) in mv
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "ScalarVariable")
        .enumerate()
    {
        let name = attr(sv, "name")
            .ok_or(format!("ScalarVariable {} has no name", k + 1))?
            .to_string();
        let vr: u32 = attr(sv, "valueReference")
            .and_then(|v| v.parse().ok())
            .ok_or(format!("variable '{name}' has no valid valueReference"))?;
        derivatives += sv
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "Real")
            .filter(|c| c.attribute("derivative").is_some())
            .count();
        let ty = sv
            .children()
            .filter(|c| c.is_element())
            .find_map(|c| match c.tag_name().name() {
                "Real" => Some(VarType::Real),
                "Integer" => Some(VarType::Integer),
                "Boolean" => Some(VarType::Boolean),
                "String" => Some(VarType::String),
                "Enumeration" => Some(VarType::Enumeration),
                _ => None,
            })
            .ok_or(format!("variable '{name}' has no type element"))?;
        variables.push(Variable {
            name,
            vr,
            ty,
            causality: attr(sv, "causality").unwrap_or("local").to_string(),
            variability: attr(sv, "variability").unwrap_or("continuous").to_string(),
            index: k + 1,
        });
    }
    Ok((variables, derivatives))
}

/// FMI 3.0's typed variable elements (`Float64`, `Int32`, ...), and the number of
/// derivatives among them.
fn variables3(mv: roxmltree::Node) -> Result<(Vec<Variable>, usize), String> {
    let mut derivatives = 0;
    let mut variables = Vec::new();
    for (k, v) in mv.children().filter(|c| c.is_element()).enumerate() {
        let tag = v.tag_name().name();
        let name = attr(v, "name")
            .ok_or(format!("variable {} ({tag}) has no name", k + 1))?
            .to_string();
        let vr: u32 = attr(v, "valueReference")
            .and_then(|x| x.parse().ok())
            .ok_or(format!("variable '{name}' has no valid valueReference"))?;
        if tag == "Float64" && attr(v, "derivative").is_some() {
            derivatives += 1;
        }
        if v.children()
            .any(|c| c.is_element() && c.tag_name().name() == "Dimension")
        {
            return Err(format!(
                "variable '{name}' is an array: this master exchanges scalar variables only"
            ));
        }
        let ty = match tag {
            "Float64" => VarType::Real,
            "Int32" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => VarType::Other,
        };
        let default_variability = if tag.starts_with("Float") {
            "continuous"
        } else {
            "discrete"
        };
        variables.push(Variable {
            name,
            vr,
            ty,
            causality: attr(v, "causality").unwrap_or("local").to_string(),
            variability: attr(v, "variability")
                .unwrap_or(default_variability)
                .to_string(),
            index: k + 1,
        });
    }
    Ok((variables, derivatives))
}

/// FMI 2.0's `Outputs`: 1-based variable indices.
fn dependencies2(
    ms: roxmltree::Node,
    n: usize,
) -> Result<HashMap<usize, Option<Vec<usize>>>, String> {
    let mut out = HashMap::new();
    let Some(outputs) = child(ms, "Outputs") else {
        return Ok(out);
    };
    for u in outputs
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "Unknown")
    {
        let index: usize = attr(u, "index")
            .and_then(|i| i.parse().ok())
            .ok_or("an Outputs/Unknown has no valid index")?;
        if index == 0 || index > n {
            return Err(format!(
                "ModelStructure refers to variable {index}, which does not exist"
            ));
        }
        let deps = match attr(u, "dependencies") {
            None => None,
            Some(d) => Some(
                d.split_whitespace()
                    .map(|x| {
                        x.parse::<usize>()
                            .ok()
                            .filter(|i| *i >= 1 && *i <= n)
                            .map(|i| i - 1)
                    })
                    .collect::<Option<Vec<_>>>()
                    .ok_or(format!(
                        "ModelStructure dependencies '{d}' are not valid indices"
                    ))?,
            ),
        };
        out.insert(index - 1, deps);
    }
    Ok(out)
}

/// FMI 3.0's `Output` elements: value references.
fn dependencies3(
    ms: roxmltree::Node,
    variables: &[Variable],
) -> Result<HashMap<usize, Option<Vec<usize>>>, String> {
    let position: HashMap<u32, usize> = variables
        .iter()
        .enumerate()
        .map(|(i, v)| (v.vr, i))
        .collect();
    let mut out = HashMap::new();
    for u in ms
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "Output")
    {
        let vr: u32 = attr(u, "valueReference")
            .and_then(|i| i.parse().ok())
            .ok_or("an Output has no valid valueReference")?;
        let at = *position.get(&vr).ok_or(format!(
            "ModelStructure refers to value reference {vr}, which no variable has"
        ))?;
        let deps = match attr(u, "dependencies") {
            None => None,
            Some(d) => Some(
                d.split_whitespace()
                    .map(|x| {
                        x.parse::<u32>()
                            .ok()
                            .and_then(|r| position.get(&r).copied())
                    })
                    .collect::<Option<Vec<_>>>()
                    .ok_or(format!(
                        "ModelStructure dependencies '{d}' are not value references of variables"
                    ))?,
            ),
        };
        out.insert(at, deps);
    }
    Ok(out)
}

impl ModelInfo {
    pub fn parse(xml: &str) -> Result<Self, String> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| format!("modelDescription.xml is not well-formed XML: {e}"))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err("modelDescription.xml has no fmiModelDescription root".into());
        }
        let version = attr(root, "fmiVersion").unwrap_or("");
        let fmi_version = if version.starts_with("2.") {
            FmiVersion::Fmi2
        } else if version.starts_with("3.") {
            FmiVersion::Fmi3
        } else {
            return Err(format!(
                "fmiVersion is '{version}': this master runs FMI 2.0 and FMI 3.0 FMUs"
            ));
        };
        let guid = match fmi_version {
            FmiVersion::Fmi2 => attr(root, "guid").ok_or("modelDescription.xml has no guid")?,
            FmiVersion::Fmi3 => attr(root, "instantiationToken")
                .ok_or("modelDescription.xml has no instantiationToken")?,
        }
        .to_string();
        let model_name = attr(root, "modelName").unwrap_or("").to_string();
        let cs = child(root, "CoSimulation").ok_or("the FMU does not support Co-Simulation")?;
        let model_identifier = attr(cs, "modelIdentifier")
            .ok_or("CoSimulation has no modelIdentifier")?
            .to_string();
        let variable_step = attr(cs, "canHandleVariableCommunicationStepSize") == Some("true");
        let mv =
            child(root, "ModelVariables").ok_or("modelDescription.xml has no ModelVariables")?;
        let (variables, derivatives) = match fmi_version {
            FmiVersion::Fmi2 => variables2(mv)?,
            FmiVersion::Fmi3 => variables3(mv)?,
        };
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        let structure = child(root, "ModelStructure");
        let output_dependencies = match (fmi_version, structure) {
            (_, None) => HashMap::new(),
            (FmiVersion::Fmi2, Some(ms)) => dependencies2(ms, variables.len())?,
            (FmiVersion::Fmi3, Some(ms)) => dependencies3(ms, &variables)?,
        };
        let model_exchange = child(root, "ModelExchange").map(|me| ModelExchangeInfo {
            model_identifier: attr(me, "modelIdentifier").unwrap_or("").to_string(),
            states: derivatives,
            event_indicators: match fmi_version {
                FmiVersion::Fmi2 => attr(root, "numberOfEventIndicators")
                    .and_then(|n| n.parse().ok())
                    .unwrap_or(0),
                FmiVersion::Fmi3 => structure.map_or(0, |ms| {
                    ms.children()
                        .filter(|c| c.is_element() && c.tag_name().name() == "EventIndicator")
                        .count()
                }),
            },
            completed_integrator_step_not_needed: match fmi_version {
                FmiVersion::Fmi2 => attr(me, "completedIntegratorStepNotNeeded") == Some("true"),
                FmiVersion::Fmi3 => attr(me, "needsCompletedIntegratorStep") != Some("true"),
            },
        });
        let de = child(root, "DefaultExperiment");
        let num = |name: &str| {
            de.and_then(|d| attr(d, name))
                .and_then(|v| v.parse::<f64>().ok())
        };
        Ok(ModelInfo {
            fmi_version,
            guid,
            model_name,
            model_identifier,
            variables,
            by_name,
            output_dependencies,
            default_start: num("startTime"),
            default_stop: num("stopTime"),
            default_step: num("stepSize"),
            variable_step,
            model_exchange,
        })
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|i| &self.variables[*i])
    }

    pub fn position(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Whether the output at position `output` depends directly on the input at `input`.
    pub fn depends(&self, output: usize, input: usize) -> bool {
        match self.output_dependencies.get(&output) {
            Some(Some(deps)) => deps.contains(&input),
            // Not listed, or listed without dependencies: assume it may depend on all.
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
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let m = ModelInfo::parse(xml).unwrap();
        assert_eq!(m.variable("u").unwrap().vr, 1);
        assert!(m.depends(1, 0));
        assert!(ModelInfo::parse(&xml.replace("index=\"2\"", "index=\"7\"")).is_err());
        assert!(
            ModelInfo::parse(&xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")).is_err()
        );
    }

    #[test]
    fn fmi3_structure_refers_to_value_references() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <ModelExchange modelIdentifier="M"/>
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
    <ContinuousStateDerivative valueReference="3"/>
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
        assert!(m.depends(x, u));
        assert!(!m.depends(b, u));
        assert_eq!(m.variables[b].ty, VarType::Other);
        assert_eq!(m.model_exchange.as_ref().unwrap().states, 1);
        assert!(
            ModelInfo::parse(&xml.replace("dependencies=\"4\"", "dependencies=\"8\"")).is_err()
        );
        assert!(ModelInfo::parse(&xml.replace(
            "<Float64 name=\"x\" valueReference=\"7\" causality=\"output\"/>",
            "<Float64 name=\"x\" valueReference=\"7\" causality=\"output\"><Dimension start=\"2\"/></Float64>"
        ))
        .unwrap_err()
        .contains("array"));
    }
}
