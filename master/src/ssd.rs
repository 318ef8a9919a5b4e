//! SSP 1.0 System Structure Description (`.ssd`) reading and writing: components (FMUs),
//! their parameter values, connections, the default experiment, and the master settings in a
//! flexarm annotation that other tools ignore.

use crate::error::{Error, Result};
use crate::temp::TempDir;
use std::path::{Path, PathBuf};

pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
pub const NS_FLEXARM: &str = "urn:flexarm:master";
pub const ANNOTATION: &str = "org.flexarm.master";
pub const NS_OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// Where the files a system description names (FMUs, parameter sets) may be: one rule for
/// every path a description names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Inside an unpacked `.ssp` bundle: relative paths of plain components that resolve
    /// inside it. A bundle is self-contained.
    Bundle(Bundle),
    /// Beside an `.ssd` (its folder): relative to it, or absolute (a description on disk is
    /// the user's own file, and may name files anywhere).
    Folder(PathBuf),
}

/// An `.ssp` unpacked into `root`. With the unpack cache on, the FMUs it holds stay in the
/// archive (`fmus_inside`): each is loaded through the cache as a member of `archive`, so that
/// a repeated run neither copies nor re-hashes megabytes of FMUs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bundle {
    pub root: PathBuf,
    pub archive: PathBuf,
    pub fmus_inside: bool,
}

/// What a file given to the master is, from its content (and its extension where a zip
/// archive could be either).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// An SSP system structure description (`.ssd`, XML).
    Description,
    /// An SSP bundle (`.ssp`: a zip archive with `SystemStructure.ssd`).
    Bundle,
    /// An FMU (`.fmu`: a zip archive with `modelDescription.xml`), or its unpacked folder.
    Fmu,
}

impl FileKind {
    pub fn of(path: &Path) -> Result<FileKind> {
        let none = || Self::none_of_them(path);
        if path.is_dir() {
            return match path.join("modelDescription.xml").is_file() {
                true => Ok(FileKind::Fmu),
                false => Err(none()),
            };
        }
        // A regular file only: opening a FIFO would wait for a writer forever.
        crate::archive::regular_file(path, "file")?;
        let mut magic = [0u8; 4];
        let head = std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read(&mut f, &mut magic))
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let zip = head == 4 && (magic == *b"PK\x03\x04" || magic == *b"PK\x05\x06");
        match (zip, ext.as_deref()) {
            (true, Some("ssp")) => Ok(FileKind::Bundle),
            (true, Some("fmu")) => Ok(FileKind::Fmu),
            (true, _) => {
                // Another name: the archive's root entry tells.
                let names = crate::archive::entry_names(path)?;
                if names.iter().any(|n| n == "SystemStructure.ssd") {
                    Ok(FileKind::Bundle)
                } else if names.iter().any(|n| n == "modelDescription.xml") {
                    Ok(FileKind::Fmu)
                } else {
                    Err(none())
                }
            }
            (false, Some(e @ ("ssp" | "fmu"))) => Err(Error::Invalid(format!(
                "{} is not a zip archive, as an .{e} must be",
                path.display()
            ))),
            // Text: an .ssd, if it reads as one (`read` says when it does not).
            (false, _) => Ok(FileKind::Description),
        }
    }

    /// The one-line error for a file that is none of the three (its content not text, or not
    /// an SSP description).
    fn none_of_them(path: &Path) -> Error {
        Error::Invalid(format!(
            "{} is none of an SSP system description (.ssd), an SSP bundle (.ssp) and an FMU \
             (.fmu)",
            path.display()
        ))
    }
}

/// Whether `text` is XML whose root is an SSP system structure description.
fn looks_like_ssd(text: &str) -> bool {
    roxmltree::Document::parse(text)
        .is_ok_and(|d| d.root_element().tag_name().name() == "SystemStructureDescription")
}

/// Whether an archive entry is an FMU (left inside a bundle when the cache is on).
fn is_fmu_entry(name: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".fmu")
}

/// The largest `.ssv` parameter set read.
const MAX_PARAMETER_SET: u64 = 64 << 20;

impl Origin {
    /// The file `source` names, checked against the rule (`what` names it in messages).
    pub fn resolve(&self, source: &str, what: &str) -> Result<PathBuf> {
        match self {
            Origin::Folder(base) => Ok(base.join(source)),
            Origin::Bundle(Bundle { root, .. }) => {
                let outside = || {
                    Error::Invalid(format!(
                        "{what} '{source}' is outside the archive; an .ssp must contain every \
                         file it names (e.g. resources/...)"
                    ))
                };
                if !crate::archive::is_plain_relative(source) {
                    return Err(outside());
                }
                let root = root
                    .canonicalize()
                    .map_err(|e| format!("{}: {e}", root.display()))?;
                let path = root.join(source);
                // A link inside the bundle must not lead out of it either.
                if path.canonicalize().is_ok_and(|p| !p.starts_with(&root)) {
                    return Err(outside());
                }
                Ok(path)
            }
        }
    }

    /// Whether the files come from a bundle (an archive's unpacked copy at a temporary path).
    pub fn is_bundle(&self) -> bool {
        matches!(self, Origin::Bundle(_))
    }

    /// The archive and entry name of the FMU `source` when it was left inside its bundle.
    pub fn member(&self, source: &str) -> Option<(&Path, String)> {
        match self {
            Origin::Bundle(b) if b.fmus_inside && is_fmu_entry(source) => {
                Some((&b.archive, crate::archive::entry_name(source)))
            }
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    /// input, output, parameter, calculatedParameter
    pub kind: String,
    /// Real, Integer, Boolean
    pub ty: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: String,
    /// FMU path, relative to the .ssd's folder (or the .ssp archive root).
    pub source: String,
    pub connectors: Vec<Connector>,
    pub parameters: Vec<(String, ParamValue)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Settings {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub output_interval: Option<f64>,
    pub algorithm: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SystemDescription {
    pub name: String,
    pub description: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub settings: Settings,
    /// The `.ssv` files the parameter bindings read (not written back by `to_xml`: their
    /// values are inline there).
    pub parameter_files: Vec<PathBuf>,
}

fn children<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

fn child<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    name: &'static str,
) -> Option<roxmltree::Node<'a, 'i>> {
    children(n, name).next()
}

fn need<'a>(n: roxmltree::Node<'a, '_>, attr: &str, what: &str) -> Result<&'a str> {
    n.attribute(attr).ok_or_else(|| {
        format!(
            "{what} (line {}) has no '{attr}'",
            n.document().text_pos_at(n.range().start).row
        )
        .into()
    })
}

fn number(s: Option<&str>, what: &str) -> Result<Option<f64>> {
    s.map(|v| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("{what} '{v}' is not a number").into())
    })
    .transpose()
}

/// Parameter values of an `ssv:ParameterSet` element.
fn parameter_set(set: roxmltree::Node) -> Result<Vec<(String, ParamValue)>> {
    let mut out = Vec::new();
    for params in children(set, "Parameters") {
        for p in children(params, "Parameter") {
            let name = need(p, "name", "ssv:Parameter")?.to_string();
            let value = p
                .children()
                .filter(|c| c.is_element())
                .find_map(|v| {
                    let raw = v.attribute("value")?;
                    Some(match v.tag_name().name() {
                        "Real" => raw
                            .trim()
                            .parse()
                            .map(ParamValue::Real)
                            .map_err(|_| raw.to_string()),
                        "Integer" => raw
                            .trim()
                            .parse()
                            .map(ParamValue::Integer)
                            .map_err(|_| raw.to_string()),
                        "Boolean" => match raw.trim() {
                            "true" | "1" => Ok(ParamValue::Boolean(true)),
                            "false" | "0" => Ok(ParamValue::Boolean(false)),
                            _ => Err(raw.to_string()),
                        },
                        _ => Err(format!("type {}", v.tag_name().name())),
                    })
                })
                .ok_or_else(|| format!("parameter '{name}' has no Real, Integer or Boolean value"))?
                .map_err(|bad| format!("parameter '{name}': cannot use value {bad}"))?;
            out.push((name, value));
        }
    }
    Ok(out)
}

/// The parameters of the `.ssv` file `path` (an `ssv:ParameterSet`), read within the same
/// size limit as a bound set.
pub fn read_parameter_set(path: &Path) -> Result<Vec<(String, ParamValue)>> {
    let text = crate::archive::read_text(path, "parameter set", MAX_PARAMETER_SET)?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "ParameterSet" {
        return Err(format!(
            "{}: not an SSP parameter set (its root is <{}>, not <ssv:ParameterSet>)",
            path.display(),
            root.tag_name().name()
        )
        .into());
    }
    Ok(parameter_set(root).map_err(|e| format!("{}: {e}", path.display()))?)
}

/// An `ssv:ParameterSet` named `name` holding `parameters`, its lines indented by `indent`;
/// `standalone` makes it a document of its own (an `.ssv` file).
fn parameter_set_xml(
    name: &str,
    parameters: &[(String, ParamValue)],
    indent: &str,
    standalone: bool,
) -> String {
    use std::fmt::Write;
    let mut x = String::new();
    if standalone {
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    }
    let ns = if standalone {
        format!(r#" xmlns:ssv="{NS_SSV}""#)
    } else {
        String::new()
    };
    let _ = writeln!(
        x,
        r#"{indent}<ssv:ParameterSet{ns} version="1.0" name="{}">"#,
        esc(name)
    );
    let _ = writeln!(x, "{indent}  <ssv:Parameters>");
    for (n, v) in parameters {
        let value = match v {
            ParamValue::Real(r) => format!(r#"<ssv:Real value="{r:?}"/>"#),
            ParamValue::Integer(i) => format!(r#"<ssv:Integer value="{i}"/>"#),
            ParamValue::Boolean(b) => format!(r#"<ssv:Boolean value="{b}"/>"#),
        };
        let _ = writeln!(
            x,
            r#"{indent}    <ssv:Parameter name="{}">{value}</ssv:Parameter>"#,
            esc(n)
        );
    }
    let _ = writeln!(
        x,
        "{indent}  </ssv:Parameters>\n{indent}</ssv:ParameterSet>"
    );
    x
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl SystemDescription {
    /// Parses an `.ssd`; `base` is the folder external `.ssv` sources are relative to.
    pub fn parse(xml: &str, base: &Path) -> Result<Self> {
        Self::parse_in(xml, &Origin::Folder(base.to_path_buf()))
    }

    /// Parses an `.ssd` whose external `.ssv` sources follow `origin`'s rule.
    pub fn parse_in(xml: &str, origin: &Origin) -> Result<Self> {
        let doc =
            roxmltree::Document::parse(xml).map_err(|e| format!("not well-formed XML: {e}"))?;
        let root = doc.root_element();
        if root.tag_name().name() != "SystemStructureDescription" {
            return Err("the root element is not ssd:SystemStructureDescription".into());
        }
        let system = child(root, "System").ok_or("the description has no ssd:System")?;
        let mut components = Vec::new();
        let mut parameter_files = Vec::new();
        if let Some(elements) = child(system, "Elements") {
            for e in elements.children().filter(|c| c.is_element()) {
                match e.tag_name().name() {
                    "Component" => {}
                    "System" => {
                        return Err("nested systems are not supported; flatten the system".into())
                    }
                    other => return Err(format!("element type '{other}' is not supported").into()),
                }
                let name = need(e, "name", "ssd:Component")?.to_string();
                if let Some(t) = e.attribute("type") {
                    if t != "application/x-fmu-sharedlibrary" {
                        return Err(format!("component '{name}' has type '{t}'; only FMUs (application/x-fmu-sharedlibrary) run here").into());
                    }
                }
                let source = need(e, "source", "ssd:Component")?.to_string();
                let mut connectors = Vec::new();
                for c in child(e, "Connectors")
                    .into_iter()
                    .flat_map(|c| children(c, "Connector"))
                {
                    let ty = c
                        .children()
                        .find(|t| t.is_element())
                        .map(|t| t.tag_name().name().to_string())
                        .unwrap_or_default();
                    connectors.push(Connector {
                        name: need(c, "name", "ssd:Connector")?.to_string(),
                        kind: need(c, "kind", "ssd:Connector")?.to_string(),
                        ty,
                    });
                }
                let mut parameters = Vec::new();
                for b in child(e, "ParameterBindings")
                    .into_iter()
                    .flat_map(|b| children(b, "ParameterBinding"))
                {
                    if let Some(src) = b.attribute("source") {
                        let in_component = |e: Error| e.context(format!("component '{name}'"));
                        let path = origin
                            .resolve(src, "parameter binding source")
                            .map_err(in_component)?;
                        let text =
                            crate::archive::read_text(&path, "parameter set", MAX_PARAMETER_SET)
                                .map_err(in_component)?;
                        parameter_files.push(path.clone());
                        let ssv = roxmltree::Document::parse(&text)
                            .map_err(|e| format!("{}: {e}", path.display()))?;
                        parameters.extend(
                            parameter_set(ssv.root_element())
                                .map_err(|e| format!("{}: {e}", path.display()))?,
                        );
                    }
                    for values in children(b, "ParameterValues") {
                        for set in children(values, "ParameterSet") {
                            parameters.extend(
                                parameter_set(set)
                                    .map_err(|e| format!("component '{name}': {e}"))?,
                            );
                        }
                    }
                }
                components.push(Component {
                    name,
                    source,
                    connectors,
                    parameters,
                });
            }
        }
        let mut connections = Vec::new();
        for c in child(system, "Connections")
            .into_iter()
            .flat_map(|c| children(c, "Connection"))
        {
            let (Some(se), Some(ee)) = (c.attribute("startElement"), c.attribute("endElement"))
            else {
                return Err("connections to the system's own connectors are not supported: connect components directly".into());
            };
            connections.push(Connection {
                start_element: se.to_string(),
                start_connector: need(c, "startConnector", "ssd:Connection")?.to_string(),
                end_element: ee.to_string(),
                end_connector: need(c, "endConnector", "ssd:Connection")?.to_string(),
            });
        }
        let mut settings = Settings::default();
        if let Some(de) = child(root, "DefaultExperiment") {
            settings.start_time = number(de.attribute("startTime"), "startTime")?;
            settings.stop_time = number(de.attribute("stopTime"), "stopTime")?;
            for a in child(de, "Annotations")
                .into_iter()
                .flat_map(|a| children(a, "Annotation"))
            {
                if a.attribute("type") != Some(ANNOTATION) {
                    continue;
                }
                if let Some(m) = a.children().find(|c| c.is_element()) {
                    settings.step_size = number(m.attribute("stepSize"), "stepSize")?;
                    settings.output_interval =
                        number(m.attribute("outputInterval"), "outputInterval")?;
                    settings.algorithm = m.attribute("algorithm").map(str::to_string);
                }
            }
        }
        Ok(SystemDescription {
            name: root.attribute("name").unwrap_or("system").to_string(),
            description: root.attribute("description").unwrap_or("").to_string(),
            components,
            connections,
            settings,
            parameter_files,
        })
    }

    /// Reads an `.ssd` file, or the `SystemStructure.ssd` of an `.ssp` archive, or makes the
    /// system of one FMU alone ([`SystemDescription::of_fmu`]). Returns the rule for the files
    /// it names ([`Origin`]); for an `.ssp`, the temporary folder it was unpacked into, which
    /// must outlive the system built from it. Inside an archive every source must stay inside
    /// the archive.
    pub fn read(path: &Path) -> Result<(Self, Origin, Option<TempDir>)> {
        Self::read_as(path, FileKind::of(path)?)
    }

    /// [`SystemDescription::read`] of a file whose kind is known.
    pub fn read_as(path: &Path, kind: FileKind) -> Result<(Self, Origin, Option<TempDir>)> {
        if kind == FileKind::Fmu {
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            return Ok((Self::of_fmu(path)?, Origin::Folder(base), None));
        }
        if kind == FileKind::Bundle {
            let fmus_inside = crate::cache::root().is_some();
            let dir = TempDir::new("flexarm-ssp-")?;
            let limits = crate::archive::limits()?;
            crate::archive::unpack_some(path, dir.path(), "an .ssp", &limits, |name| {
                !(fmus_inside && is_fmu_entry(name))
            })?;
            let archive = path
                .canonicalize()
                .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
            let origin = Origin::Bundle(Bundle {
                root: dir.path().to_path_buf(),
                archive,
                fmus_inside,
            });
            let ssd = dir.path().join("SystemStructure.ssd");
            let text = crate::archive::read_text(&ssd, "system description", MAX_PARAMETER_SET)
                .map_err(|e| {
                    format!(
                        "{}: no SystemStructure.ssd at its root: {e}",
                        path.display()
                    )
                })?;
            let sys = Self::parse_in(&text, &origin)
                .and_then(|sys| {
                    for c in &sys.components {
                        origin
                            .resolve(&c.source, "source")
                            .map_err(|e| e.context(format!("component '{}'", c.name)))?;
                    }
                    Ok(sys)
                })
                .map_err(|e| e.context(path.display().to_string()))?;
            return Ok((sys, origin, Some(dir)));
        }
        // A file not named .ssd that is not an SSP description is not a broken one: say what
        // it is not, rather than why it fails to parse.
        let named_ssd = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ssd"));
        let text = crate::archive::read_text(path, "system description", MAX_PARAMETER_SET)
            .map_err(|e| match named_ssd {
                true => e,
                false => FileKind::none_of_them(path),
            })?;
        if !named_ssd && !looks_like_ssd(&text) {
            return Err(FileKind::none_of_them(path));
        }
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let origin = Origin::Folder(base);
        let sys =
            Self::parse_in(&text, &origin).map_err(|e| e.context(path.display().to_string()))?;
        Ok((sys, origin, None))
    }

    /// One FMU alone (`flexarm run MODEL.fmu`, or an unpacked FMU's folder): a system of one
    /// component named after the file's stem (a `.` in it made `_`: names are split there),
    /// without connections or parameters; the experiment is the FMU's DefaultExperiment.
    pub fn of_fmu(path: &Path) -> Result<Self> {
        let stem = path
            .file_stem()
            .or(path.file_name())
            .ok_or(format!("{}: no file name", path.display()))?
            .to_string_lossy()
            .replace('.', "_");
        let source = path
            .file_name()
            .ok_or(format!("{}: no file name", path.display()))?
            .to_string_lossy()
            .into_owned();
        Ok(SystemDescription {
            name: stem.clone(),
            description: format!("{} alone", path.display()),
            components: vec![Component {
                name: stem,
                source,
                connectors: Vec::new(),
                parameters: Vec::new(),
            }],
            connections: Vec::new(),
            settings: Settings::default(),
            parameter_files: Vec::new(),
        })
    }

    /// The description as SSP 1.0 XML, every component's parameters inline.
    pub fn to_xml(&self) -> String {
        self.to_xml_bound(&|_| None)
    }

    /// Each component's parameters as an `.ssv` document of their own, `(component, text)`,
    /// for the components that have parameters, every set named `set`: masters that apply
    /// bindings by set name (Ecos's `init(parameter_set=NAME)`) then apply them all at once.
    pub fn parameter_sets(&self, set: &str) -> Vec<(String, String)> {
        self.components
            .iter()
            .filter(|c| !c.parameters.is_empty())
            .map(|c| {
                (
                    c.name.clone(),
                    parameter_set_xml(set, &c.parameters, "", true),
                )
            })
            .collect()
    }

    /// The description as SSP 1.0 XML; a component for which `source(name)` is a path binds
    /// its parameters from that `.ssv` file (`ParameterBinding source`), the others inline.
    pub fn to_xml_bound(&self, source: &dyn Fn(&str) -> Option<String>) -> String {
        use std::fmt::Write;
        let s = &self.settings;
        let mut x = String::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<ssd:SystemStructureDescription xmlns:ssd="{NS_SSD}" xmlns:ssc="{NS_SSC}" xmlns:ssv="{NS_SSV}" version="1.0" name="{}" description="{}">"#,
            esc(&self.name),
            esc(&self.description)
        );
        let _ = writeln!(x, r#"  <ssd:System name="{}">"#, esc(&self.name));
        let _ = writeln!(x, "    <ssd:Elements>");
        for c in &self.components {
            let _ = writeln!(
                x,
                r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="{}">"#,
                esc(&c.name),
                esc(&c.source)
            );
            let _ = writeln!(x, "        <ssd:Connectors>");
            for k in &c.connectors {
                // A connector without a type takes its FMU variable's (SSP 1.0 allows it; the
                // writer once wrote `<ssc:/>` for it: found by fuzzing).
                let ty = match k.ty.as_str() {
                    "" => String::new(),
                    ty => format!("<ssc:{ty}/>"),
                };
                let _ = writeln!(
                    x,
                    r#"          <ssd:Connector name="{}" kind="{}">{ty}</ssd:Connector>"#,
                    esc(&k.name),
                    esc(&k.kind),
                );
            }
            let _ = writeln!(x, "        </ssd:Connectors>");
            match (c.parameters.is_empty(), source(&c.name)) {
                (true, _) => {}
                (false, Some(file)) => {
                    let _ = writeln!(
                        x,
                        "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"{}\"/>\n        </ssd:ParameterBindings>",
                        esc(&file)
                    );
                }
                (false, None) => {
                    let _ = writeln!(x, "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>");
                    // One set name, the system's, for every component (see
                    // `parameter_sets`).
                    x.push_str(&parameter_set_xml(
                        &self.name,
                        &c.parameters,
                        "              ",
                        false,
                    ));
                    let _ = writeln!(x, "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>");
                }
            }
            let _ = writeln!(x, "      </ssd:Component>");
        }
        let _ = writeln!(x, "    </ssd:Elements>");
        let _ = writeln!(x, "    <ssd:Connections>");
        for c in &self.connections {
            let _ = writeln!(
                x,
                r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
                esc(&c.start_element),
                esc(&c.start_connector),
                esc(&c.end_element),
                esc(&c.end_connector)
            );
        }
        let _ = writeln!(x, "    </ssd:Connections>");
        if let Some(h) = s.step_size {
            // OMSimulator's fixed-step master reads its step here; other tools ignore it.
            let _ = writeln!(
                x,
                r#"    <ssd:Annotations><ssc:Annotation type="org.openmodelica"><oms:Annotations xmlns:oms="{NS_OMS}"><oms:SimulationInformation><oms:FixedStepMaster description="oms-ma" stepSize="{h:?}"/></oms:SimulationInformation></oms:Annotations></ssc:Annotation></ssd:Annotations>"#
            );
        }
        let _ = writeln!(x, "  </ssd:System>");
        // ` name="value"` for each value given, in order.
        let attributes = |list: &[(&str, Option<String>)]| -> String {
            list.iter()
                .filter_map(|(k, v)| v.as_ref().map(|v| format!(r#" {k}="{v}""#)))
                .collect()
        };
        let time = |t: Option<f64>| t.map(|t| format!("{t:?}"));
        let attrs = attributes(&[
            ("startTime", time(s.start_time)),
            ("stopTime", time(s.stop_time)),
        ]);
        let _ = writeln!(x, "  <ssd:DefaultExperiment{attrs}>");
        let m = attributes(&[
            ("stepSize", time(s.step_size)),
            ("outputInterval", time(s.output_interval)),
            ("algorithm", s.algorithm.clone()),
        ]);
        let _ = writeln!(
            x,
            r#"    <ssd:Annotations><ssc:Annotation type="{ANNOTATION}"><flexarm:Master xmlns:flexarm="{NS_FLEXARM}"{m}/></ssc:Annotation></ssd:Annotations>"#
        );
        let _ = writeln!(x, "  </ssd:DefaultExperiment>");
        let _ = writeln!(x, "</ssd:SystemStructureDescription>");
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> SystemDescription {
        SystemDescription {
            parameter_files: Vec::new(),
            name: "s".into(),
            description: "a & b".into(),
            components: vec![Component {
                name: "plant".into(),
                source: "fmus/A.fmu".into(),
                connectors: vec![Connector {
                    name: "joint[1].torque".into(),
                    kind: "input".into(),
                    ty: "Real".into(),
                }],
                parameters: vec![
                    ("k".into(), ParamValue::Real(0.25)),
                    ("n".into(), ParamValue::Integer(2)),
                    ("b".into(), ParamValue::Boolean(true)),
                ],
            }],
            connections: vec![Connection {
                start_element: "plant".into(),
                start_connector: "y".into(),
                end_element: "plant".into(),
                end_connector: "joint[1].torque".into(),
            }],
            settings: Settings {
                start_time: Some(0.0),
                stop_time: Some(8.0),
                step_size: Some(1e-3),
                output_interval: Some(1e-2),
                algorithm: Some("jacobi".into()),
            },
        }
    }

    #[test]
    fn round_trip() {
        let s = sample();
        assert_eq!(
            SystemDescription::parse(&s.to_xml(), Path::new(".")).unwrap(),
            s
        );
    }

    /// Found by fuzzing (tools/fuzz.sh, target ssd): a connector without a type element was
    /// written back as `<ssc:/>`, and its kind unescaped; both read back now.
    #[test]
    fn an_untyped_connector_and_an_odd_kind_round_trip() {
        let mut s = sample();
        s.components[0].connectors.push(Connector {
            name: "joint[2].torque".into(),
            kind: "in<put&".into(),
            ty: String::new(),
        });
        let xml = s.to_xml();
        assert!(
            xml.contains(r#"kind="in&lt;put&amp;"></ssd:Connector>"#),
            "{xml}"
        );
        assert_eq!(SystemDescription::parse(&xml, Path::new(".")).unwrap(), s);
    }

    /// Parameters bound from `.ssv` files of their own read back as the inline ones, and a
    /// standalone set reads as itself.
    #[test]
    fn parameter_sets_round_trip_through_files() {
        let s = sample();
        let dir = tempfile::tempdir().unwrap();
        let sets = s.parameter_sets("a-set");
        assert_eq!(sets.len(), 1);
        assert!(sets[0].1.contains(r#"name="a-set""#), "{}", sets[0].1);
        for (component, text) in &sets {
            std::fs::write(dir.path().join(format!("{component}.ssv")), text).unwrap();
        }
        let xml = s.to_xml_bound(&|c| Some(format!("{c}.ssv")));
        assert!(
            xml.contains(r#"<ssd:ParameterBinding source="plant.ssv"/>"#),
            "{xml}"
        );
        assert!(!xml.contains("ssv:ParameterSet"), "{xml}");
        let back = SystemDescription::parse(&xml, dir.path()).unwrap();
        assert_eq!(back.components, s.components);
        assert_eq!(
            read_parameter_set(&dir.path().join("plant.ssv")).unwrap(),
            s.components[0].parameters
        );
        std::fs::write(dir.path().join("x.ssv"), "<Parameters/>").unwrap();
        let e = read_parameter_set(&dir.path().join("x.ssv")).unwrap_err();
        assert!(e.to_string().contains("not an SSP parameter set"), "{e}");
    }

    #[test]
    fn clear_errors() {
        let xml = sample().to_xml();
        let refused = |text: &str| {
            SystemDescription::parse(text, Path::new("."))
                .unwrap_err()
                .to_string()
        };
        for (text, says) in [
            ("<a/>".to_string(), "SystemStructureDescription"),
            (xml.replace("source=\"fmus/A.fmu\"", ""), "source"),
            (xml.replace("value=\"0.25\"", "value=\"x\""), "'k'"),
        ] {
            let e = refused(&text);
            assert!(e.contains(says), "{e}");
        }
        assert!(SystemDescription::parse(&xml[..xml.len() / 2], Path::new(".")).is_err());
    }
}
