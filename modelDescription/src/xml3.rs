//! The FMI 3.0 `modelDescription.xml` of the same variable table. What differs from FMI 2.0
//! is the schema only: typed variable elements (`Float64`, `Int32`, ...) carrying their
//! attributes, the independent variable `time`, value references (not indices) in
//! `derivative` and ModelStructure, and the interface elements' attribute names.

use crate::xml::{
    dependency_attributes, flag, shared_elements, structure, value_attributes, variable_attributes,
    Xml,
};
use crate::{BaseType, FmiVersion, ModelDescription, ScalarVariable, Value};

/// ModelStructure's `valueReference`, `dependencies` and `dependenciesKind` of one unknown.
fn unknown(md: &ModelDescription, v: &ScalarVariable) -> Vec<(&'static str, String)> {
    let mut attrs = vec![("valueReference", v.value_reference.to_string())];
    attrs.extend(dependency_attributes(md, v, |d| d.to_string()));
    attrs
}

pub(crate) fn write(md: &ModelDescription, token: &str) -> String {
    let mut x = Xml::model_description(md, FmiVersion::Fmi3, ("instantiationToken", token), &[]);
    let c = md.capabilities;
    let common = |x: &mut Vec<(&'static str, String)>| {
        let derivatives = c.provides_directional_derivatives;
        x.extend([
            ("modelIdentifier", md.model_identifier.clone()),
            flag("needsExecutionTool", false),
            flag("canBeInstantiatedOnlyOncePerProcess", false),
            flag("canGetAndSetFMUState", c.can_get_and_set_fmu_state),
            flag("canSerializeFMUState", c.can_serialize_fmu_state),
            flag("providesDirectionalDerivatives", derivatives),
            flag("providesAdjointDerivatives", derivatives),
        ]);
    };
    if c.model_exchange {
        // No event indicators and no discrete states: fmi3CompletedIntegratorStep has
        // nothing to do.
        let mut me = Vec::new();
        common(&mut me);
        me.push(flag("needsCompletedIntegratorStep", false));
        x.empty("ModelExchange", &me);
    }
    let mut cs = Vec::new();
    common(&mut cs);
    cs.extend([
        flag(
            "canHandleVariableCommunicationStepSize",
            c.can_handle_variable_communication_step_size,
        ),
        ("maxOutputDerivativeOrder", "0".into()),
        // No events: an importer asking for event mode is refused at instantiation.
        flag("hasEventMode", false),
    ]);
    x.empty("CoSimulation", &cs);

    shared_elements(&mut x, md, &["s"]);

    x.open("ModelVariables", &[]);
    // FMI 3.0 requires exactly one independent variable; its reference follows the table's.
    x.empty(
        "Float64",
        &[
            ("name", "time".into()),
            ("valueReference", md.independent_reference().to_string()),
            ("description", "Simulation time".into()),
            ("causality", "independent".into()),
            ("variability", "continuous".into()),
            ("unit", "s".into()),
        ],
    );
    for v in md.variables() {
        let mut attrs = variable_attributes(v);
        let mut values = value_attributes(v);
        if let Some(state) = v.derivative_of {
            // FMI 3.0: the state's value reference.
            values.push(("derivative", state.to_string()));
        }
        match v.base_type {
            BaseType::Real | BaseType::Integer | BaseType::Boolean => {
                attrs.extend(values);
                x.empty(v.base_type.fmi3_name(), &attrs);
            }
            BaseType::String => {
                // The start value of a String is a child element in FMI 3.0.
                attrs.extend(values.into_iter().filter(|(k, _)| *k != "start"));
                x.open("String", &attrs);
                if let Some(Value::String(s)) = &v.start {
                    x.empty("Start", &[("value", s.clone())]);
                }
                x.close("String");
            }
        }
    }
    x.close("ModelVariables");

    let st = structure(md);
    x.open("ModelStructure", &[]);
    for v in st.outputs {
        x.empty("Output", &unknown(md, v));
    }
    for v in st.derivatives {
        x.empty("ContinuousStateDerivative", &unknown(md, v));
    }
    for v in st.initial_unknowns {
        x.empty(
            "InitialUnknown",
            &[("valueReference", v.value_reference.to_string())],
        );
    }
    for vr in md.event_indicators() {
        x.empty("EventIndicator", &[("valueReference", vr.to_string())]);
    }
    x.close("ModelStructure");
    x.finish()
}
