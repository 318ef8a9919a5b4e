//! `modelDescription.xml` and `documentation/index.html` writers.

use crate::{
    display_unit, BaseType, Causality, FmiVersion, Initial, ModelDescription, ScalarVariable,
    Value, LOG_CATEGORIES,
};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

/// Shortest text that reads back to the same f64 (Rust's `Debug` formatting is round-trip exact).
/// A double as XML Schema writes it (`INF`, `-INF`, `NaN` for the non-finite ones).
pub(crate) fn real(x: f64) -> String {
    match x {
        f64::INFINITY => "INF".into(),
        f64::NEG_INFINITY => "-INF".into(),
        x if x.is_nan() => "NaN".into(),
        x => format!("{x:?}"),
    }
}

/// A Boolean attribute.
pub(crate) fn flag(name: &'static str, b: bool) -> (&'static str, String) {
    (name, boolean(b).into())
}

pub(crate) fn boolean(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

pub(crate) fn value_text(v: &Value) -> String {
    match v {
        Value::Real(x) => real(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => boolean(*b).to_string(),
        Value::String(s) => s.clone(),
    }
}

pub(crate) struct Xml(pub(crate) Writer<Vec<u8>>);

impl Xml {
    /// A model description's document: the XML declaration and the opened root element with
    /// the attributes both versions write, in the schemas' order (`fmiVersion`, `modelName`,
    /// the identity, the documentation ones), then `extra`.
    pub(crate) fn model_description(
        md: &ModelDescription,
        version: FmiVersion,
        identity: (&'static str, &str),
        extra: &[(&'static str, String)],
    ) -> Xml {
        let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
        x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        let mut attrs = vec![
            ("fmiVersion", version.as_str().to_string()),
            ("modelName", md.model_name.clone()),
            (identity.0, identity.1.to_string()),
            ("description", md.description.clone()),
            ("generationTool", md.generation_tool.clone()),
            ("version", md.version.clone()),
            ("variableNamingConvention", "structured".into()),
        ];
        attrs.extend_from_slice(extra);
        x.open("fmiModelDescription", &attrs);
        x
    }
    /// Closes the root element: the document as text, ending in a newline.
    pub(crate) fn finish(mut self) -> String {
        self.close("fmiModelDescription");
        let mut s = String::from_utf8(self.0.into_inner()).expect("XML writer emits UTF-8");
        s.push('\n');
        s
    }
    // Writing into a Vec<u8> cannot fail, so the io::Result of quick-xml is unwrapped here once.
    pub(crate) fn event(&mut self, e: Event) {
        self.0.write_event(e).expect("writing XML into memory");
    }
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut el = BytesStart::new(name);
        for (k, v) in attrs {
            el.push_attribute((*k, v.as_str()));
        }
        self.event(Event::Empty(el));
    }
    pub(crate) fn open(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut el = BytesStart::new(name);
        for (k, v) in attrs {
            el.push_attribute((*k, v.as_str()));
        }
        self.event(Event::Start(el));
    }
    pub(crate) fn close(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
    pub(crate) fn text(&mut self, t: &str) {
        self.event(Event::Text(BytesText::new(t)));
    }
}

/// The variables listed in ModelStructure: Outputs, Derivatives and InitialUnknowns.
pub(crate) struct Structure<'a> {
    pub(crate) outputs: Vec<&'a ScalarVariable>,
    pub(crate) derivatives: Vec<&'a ScalarVariable>,
    pub(crate) initial_unknowns: Vec<&'a ScalarVariable>,
}

pub(crate) fn structure(md: &ModelDescription) -> Structure<'_> {
    let vars = md.variables();
    let outputs = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let derivatives: Vec<_> = vars.iter().filter(|v| v.derivative_of.is_some()).collect();
    // FMI 2.0, 2.2.8: outputs with initial approx/calculated, all calculated parameters, and
    // the state derivatives (all calculated here), in index order.
    let initial_unknowns = vars
        .iter()
        .filter(|v| {
            v.causality == Causality::CalculatedParameter
                || v.derivative_of.is_some()
                || (v.causality == Causality::Output
                    && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .collect();
    Structure {
        outputs,
        derivatives,
        initial_unknowns,
    }
}

/// `dependencies` and `dependenciesKind` of one ModelStructure unknown, the knowns written
/// by `name` (FMI 2.0: indices; FMI 3.0: value references). Nothing when not declared.
pub(crate) fn dependency_attributes(
    md: &ModelDescription,
    v: &ScalarVariable,
    name: impl Fn(u32) -> String,
) -> Vec<(&'static str, String)> {
    let Some(deps) = md.dependencies(v) else {
        return Vec::new();
    };
    let list: Vec<String> = deps.iter().map(|(d, _)| name(*d)).collect();
    let kinds: Vec<&str> = deps
        .iter()
        .map(|(_, c)| if *c { "constant" } else { "dependent" })
        .collect();
    let mut attrs = vec![("dependencies", list.join(" "))];
    if !deps.is_empty() {
        attrs.push(("dependenciesKind", kinds.join(" ")));
    }
    attrs
}

/// `index`, `dependencies` and `dependenciesKind` of one ModelStructure `Unknown`.
fn unknown(md: &ModelDescription, v: &ScalarVariable) -> Vec<(&'static str, String)> {
    let mut attrs = vec![("index", index_of(v))];
    attrs.extend(dependency_attributes(md, v, |d| (d + 1).to_string()));
    attrs
}

fn index_of(v: &ScalarVariable) -> String {
    (v.value_reference + 1).to_string()
}

/// name, valueReference, description, causality, variability and initial of a variable: the
/// same attributes in FMI 2.0 (on ScalarVariable) and 3.0 (on the typed element).
pub(crate) fn variable_attributes(v: &ScalarVariable) -> Vec<(&'static str, String)> {
    let mut attrs = vec![
        ("name", v.name.clone()),
        ("valueReference", v.value_reference.to_string()),
        ("description", v.description.clone()),
        ("causality", v.causality.as_str().into()),
        ("variability", v.variability.as_str().into()),
    ];
    if let Some(i) = v.initial {
        attrs.push(("initial", i.as_str().into()));
    }
    attrs
}

/// start, unit, displayUnit, min and max of a variable: the same attributes in FMI 2.0 (on the
/// type element) and 3.0 (on the variable element).
pub(crate) fn value_attributes(v: &ScalarVariable) -> Vec<(&'static str, String)> {
    let mut tattrs = Vec::new();
    if let Some(s) = &v.start {
        tattrs.push(("start", value_text(s)));
    }
    if let Some(u) = v.unit {
        tattrs.push(("unit", u.into()));
        if let Some((name, _)) = display_unit(u) {
            tattrs.push(("displayUnit", name.into()));
        }
    }
    // Integer bounds are xs:int in the schema.
    let bound = |x: f64| {
        if v.base_type == BaseType::Integer {
            format!("{}", x as i64)
        } else {
            real(x)
        }
    };
    if let Some(m) = v.min {
        tattrs.push(("min", bound(m)));
    }
    if let Some(m) = v.max {
        tattrs.push(("max", bound(m)));
    }
    tattrs
}

/// UnitDefinitions, LogCategories and DefaultExperiment: the same elements in FMI 2.0 and 3.0.
/// `extra_units`: units of variables outside the table (FMI 3.0's `time`).
pub(crate) fn shared_elements(x: &mut Xml, md: &ModelDescription, extra_units: &[&'static str]) {
    let mut units: Vec<&str> = md.variables().iter().filter_map(|v| v.unit).collect();
    units.extend(extra_units);
    units.sort_unstable();
    units.dedup();
    if !units.is_empty() {
        x.open("UnitDefinitions", &[]);
        for u in units {
            let b = md.base_unit(u).unwrap_or_default();
            x.open("Unit", &[("name", u.into())]);
            let attrs: Vec<(&str, String)> = [
                ("kg", b.kg),
                ("m", b.m),
                ("s", b.s),
                ("A", b.a),
                ("rad", b.rad),
            ]
            .into_iter()
            .filter(|(_, e)| *e != 0)
            .map(|(k, e)| (k, e.to_string()))
            .collect();
            x.empty("BaseUnit", &attrs);
            if let Some((name, factor)) = display_unit(u) {
                x.empty(
                    "DisplayUnit",
                    &[("name", name.into()), ("factor", real(factor))],
                );
            }
            x.close("Unit");
        }
        x.close("UnitDefinitions");
    }

    x.open("LogCategories", &[]);
    for (name, description) in LOG_CATEGORIES {
        x.empty(
            "Category",
            &[
                ("name", (*name).into()),
                ("description", (*description).into()),
            ],
        );
    }
    x.close("LogCategories");

    if let Some(d) = md.default_experiment {
        let mut attrs = vec![
            ("startTime", real(d.start_time)),
            ("stopTime", real(d.stop_time)),
            ("stepSize", real(d.step_size)),
        ];
        if let Some(t) = d.tolerance {
            attrs.push(("tolerance", real(t)));
        }
        x.empty("DefaultExperiment", &attrs);
    }
}

/// A ModelStructure list of `Unknown`s with the attributes `attrs`; left out when empty (the
/// FMI 2.0 schema has no empty lists).
fn unknown_list<'a>(
    x: &mut Xml,
    list: &str,
    vars: &[&'a ScalarVariable],
    attrs: impl Fn(&'a ScalarVariable) -> Vec<(&'static str, String)>,
) {
    if vars.is_empty() {
        return;
    }
    x.open(list, &[]);
    for v in vars {
        x.empty("Unknown", &attrs(v));
    }
    x.close(list);
}

pub(crate) fn write(md: &ModelDescription, guid: &str) -> String {
    let indicators = md.event_indicators().len().to_string();
    let mut x = Xml::model_description(
        md,
        FmiVersion::Fmi2,
        ("guid", guid),
        &[("numberOfEventIndicators", indicators)],
    );
    let c = md.capabilities;
    // The attributes both interface elements share.
    let common = |x: &mut Vec<(&'static str, String)>| {
        x.extend([
            flag("canBeInstantiatedOnlyOncePerProcess", false),
            flag("canNotUseMemoryManagementFunctions", true),
            flag("canGetAndSetFMUstate", c.can_get_and_set_fmu_state),
            flag("canSerializeFMUstate", c.can_serialize_fmu_state),
            flag(
                "providesDirectionalDerivative",
                c.provides_directional_derivatives,
            ),
        ]);
    };
    if c.model_exchange {
        // XSD order: ModelExchange before CoSimulation. No event indicators or discrete
        // states, so fmi2CompletedIntegratorStep has nothing to do.
        let mut me = vec![
            ("modelIdentifier", md.model_identifier.clone()),
            flag("needsExecutionTool", false),
            flag("completedIntegratorStepNotNeeded", true),
        ];
        common(&mut me);
        x.empty("ModelExchange", &me);
    }
    let mut cs = vec![
        ("modelIdentifier", md.model_identifier.clone()),
        flag("needsExecutionTool", false),
        flag(
            "canHandleVariableCommunicationStepSize",
            c.can_handle_variable_communication_step_size,
        ),
        flag("canInterpolateInputs", false),
        ("maxOutputDerivativeOrder", "0".into()),
        flag("canRunAsynchronuously", false),
    ];
    common(&mut cs);
    x.empty("CoSimulation", &cs);

    shared_elements(&mut x, md, &[]);

    x.open("ModelVariables", &[]);
    for v in md.variables() {
        x.open("ScalarVariable", &variable_attributes(v));
        let mut tattrs = value_attributes(v);
        if let Some(state) = v.derivative_of {
            // FMI 2.0: the 1-based ModelVariables index of the state (value references are
            // dense, so it is the reference + 1).
            tattrs.push(("derivative", (state + 1).to_string()));
        }
        x.empty(v.base_type.fmi2_name(), &tattrs);
        x.close("ScalarVariable");
    }
    x.close("ModelVariables");

    let st = structure(md);
    x.open("ModelStructure", &[]);
    unknown_list(&mut x, "Outputs", &st.outputs, |v| unknown(md, v));
    unknown_list(&mut x, "Derivatives", &st.derivatives, |v| unknown(md, v));
    // Without `dependencies`: each may depend on every input and start value.
    unknown_list(&mut x, "InitialUnknowns", &st.initial_unknowns, |v| {
        vec![("index", index_of(v))]
    });
    x.close("ModelStructure");
    x.finish()
}

pub(crate) fn html(md: &ModelDescription) -> String {
    let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 1));
    x.event(Event::DocType(BytesText::from_escaped("html")));
    x.open("html", &[]);
    x.open("head", &[]);
    x.open("meta", &[("charset", "utf-8".into())]);
    x.close("meta");
    x.open("title", &[]);
    x.text(&md.model_name);
    x.close("title");
    x.close("head");
    x.open("body", &[]);
    x.open("h1", &[]);
    x.text(&md.model_name);
    x.close("h1");
    x.open("p", &[]);
    x.text(&md.description);
    x.close("p");
    x.open("p", &[]);
    x.text("FMI 2.0 Co-Simulation. Generated from the FMU's variable table by ");
    x.text(&md.generation_tool);
    x.text(".");
    x.close("p");
    x.open("table", &[("border", "1".into())]);
    x.open("tr", &[]);
    for h in [
        "name",
        "vr",
        "causality",
        "variability",
        "initial",
        "type",
        "start",
        "unit",
        "min",
        "max",
        "description",
    ] {
        x.open("th", &[]);
        x.text(h);
        x.close("th");
    }
    x.close("tr");
    for v in md.variables() {
        x.open("tr", &[]);
        let cells = [
            v.name.clone(),
            v.value_reference.to_string(),
            v.causality.as_str().into(),
            v.variability.as_str().into(),
            v.initial.map_or("", Initial::as_str).into(),
            format!("{:?}", v.base_type),
            v.start.as_ref().map(value_text).unwrap_or_default(),
            v.unit.unwrap_or("").into(),
            v.min.map(real).unwrap_or_default(),
            v.max.map(real).unwrap_or_default(),
            v.description.clone(),
        ];
        for c in cells {
            x.open("td", &[]);
            x.text(&c);
            x.close("td");
        }
        x.close("tr");
    }
    x.close("table");
    x.close("body");
    x.close("html");
    String::from_utf8(x.0.into_inner()).expect("HTML writer emits UTF-8")
}

#[cfg(test)]
mod tests {
    use crate::{ModelDescription, ScalarVariable, Value};

    fn sample() -> ModelDescription {
        let mut md = ModelDescription::new("M", "M", "a <test> & \"quote\"");
        let u = md.add(
            ScalarVariable::real("u", "input")
                .input(Value::Real(0.0))
                .unit("N.m"),
        );
        md.add(
            ScalarVariable::real("x", "state")
                .state_output(1.5)
                .unit("rad"),
        );
        md.add(ScalarVariable::real("y", "feedthrough").output(vec![u]));
        md.add(ScalarVariable::real("k", "gain").tunable(Value::Real(1e-6)));
        md.add(
            ScalarVariable::real("f", "computed")
                .calculated_parameter()
                .unit("Hz"),
        );
        md
    }

    #[test]
    fn table_validates_and_xml_escapes() {
        let md = sample();
        md.validate().unwrap();
        let xml = md.to_xml();
        assert!(xml.contains("description=\"a &lt;test&gt; &amp; &quot;quote&quot;\""));
        assert!(xml.contains("<Unknown index=\"2\" dependencies=\"\"/>"));
        assert!(xml
            .contains("<Unknown index=\"3\" dependencies=\"1\" dependenciesKind=\"dependent\"/>"));
        assert!(xml.contains("start=\"1e-6\""));
    }

    #[test]
    fn a_state_output_depends_on_its_state_and_kinds_are_written() {
        let mut md = sample();
        md.add(
            ScalarVariable::real("der(x)", "rate")
                .derivative_of(1, vec![0, 1])
                .constant_in(vec![0]),
        );
        md.validate().unwrap();
        let xml = md.to_xml();
        assert!(
            xml.contains("<Unknown index=\"2\" dependencies=\"2\" dependenciesKind=\"constant\"/>")
        );
        assert!(xml.contains(
            "<Unknown index=\"6\" dependencies=\"1 2\" dependenciesKind=\"constant dependent\"/>"
        ));
        let xml3 = md.to_xml3();
        assert!(xml3.contains(
            "<Output valueReference=\"1\" dependencies=\"1\" dependenciesKind=\"constant\"/>"
        ));
        // A constant kind must be one of the dependencies.
        md.add(
            ScalarVariable::real("z", "")
                .output(vec![])
                .constant_in(vec![0]),
        );
        assert!(md.validate().is_err());
    }

    #[test]
    fn guid_is_deterministic_and_content_sensitive() {
        let a = sample();
        let mut b = sample();
        assert_eq!(a.guid(), sample().guid());
        b.description.push('!');
        assert_ne!(a.guid(), b.guid());
        assert!(a.to_xml().contains(&a.guid()));
    }

    #[test]
    fn validate_rejects_bad_rows() {
        let mut md = sample();
        md.add(ScalarVariable::real("x", "duplicate").state_output(0.0));
        assert!(md.validate().unwrap_err().contains("duplicate"));
        let mut md = sample();
        md.add(
            ScalarVariable::real("v", "bad unit")
                .state_output(0.0)
                .unit("furlong"),
        );
        assert!(md.validate().unwrap_err().contains("furlong"));
        let mut md = sample();
        md.add(
            ScalarVariable::real("p", "out of range")
                .tunable(Value::Real(-1.0))
                .min(0.0),
        );
        assert!(md.validate().is_err());
    }
}
