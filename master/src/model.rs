//! What the master needs from an FMU's `modelDescription.xml`, read tolerantly: anything the
//! FMI 2.0 schema allows that we do not use (vendor and per-variable annotations, type
//! definitions, ...) is skipped, not rejected.

use std::collections::HashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: String,
    pub variability: String,
    /// 1-based index in ModelVariables (what ModelStructure refers to).
    pub index: usize,
}

#[derive(Clone, Debug)]
pub struct ModelInfo {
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

impl ModelInfo {
    pub fn parse(xml: &str) -> Result<Self, String> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| format!("modelDescription.xml is not well-formed XML: {e}"))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err("modelDescription.xml has no fmiModelDescription root".into());
        }
        let version = attr(root, "fmiVersion").unwrap_or("");
        if !version.starts_with("2.") {
            return Err(format!(
                "fmiVersion is '{version}': this master runs FMI 2.0 FMUs"
            ));
        }
        let guid = attr(root, "guid")
            .ok_or("modelDescription.xml has no guid")?
            .to_string();
        let model_name = attr(root, "modelName").unwrap_or("").to_string();
        let cs = child(root, "CoSimulation").ok_or("the FMU does not support Co-Simulation")?;
        let model_identifier = attr(cs, "modelIdentifier")
            .ok_or("CoSimulation has no modelIdentifier")?
            .to_string();
        let variable_step = attr(cs, "canHandleVariableCommunicationStepSize") == Some("true");
        let mut derivatives = 0;
        let mut variables = Vec::new();
        let mv =
            child(root, "ModelVariables").ok_or("modelDescription.xml has no ModelVariables")?;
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
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        let mut output_dependencies = HashMap::new();
        if let Some(outputs) = child(root, "ModelStructure").and_then(|ms| child(ms, "Outputs")) {
            for u in outputs
                .children()
                .filter(|c| c.is_element() && c.tag_name().name() == "Unknown")
            {
                let index: usize = attr(u, "index")
                    .and_then(|i| i.parse().ok())
                    .ok_or("an Outputs/Unknown has no valid index")?;
                if index == 0 || index > variables.len() {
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
                                    .filter(|i| *i >= 1 && *i <= variables.len())
                                    .map(|i| i - 1)
                            })
                            .collect::<Option<Vec<_>>>()
                            .ok_or(format!(
                                "ModelStructure dependencies '{d}' are not valid indices"
                            ))?,
                    ),
                };
                output_dependencies.insert(index - 1, deps);
            }
        }
        let model_exchange = child(root, "ModelExchange").map(|me| ModelExchangeInfo {
            model_identifier: attr(me, "modelIdentifier").unwrap_or("").to_string(),
            states: derivatives,
            event_indicators: attr(root, "numberOfEventIndicators")
                .and_then(|n| n.parse().ok())
                .unwrap_or(0),
            completed_integrator_step_not_needed: attr(me, "completedIntegratorStepNotNeeded")
                == Some("true"),
        });
        let de = child(root, "DefaultExperiment");
        let num = |name: &str| {
            de.and_then(|d| attr(d, name))
                .and_then(|v| v.parse::<f64>().ok())
        };
        Ok(ModelInfo {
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
            ModelInfo::parse(&xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"")).is_err()
        );
    }
}
