//! Building a system from its description: the FMUs loaded (each file once) and
//! instantiated, the connectors and connections checked, the links between components and the
//! evaluation order from the FMUs' direct feedthrough. Every lookup is by map: the time grows
//! with the size of the system, not with its square.

use super::{Component, Coupling, Link, System};
use crate::error::{Error, Result};
use crate::fmu::Fmu;
use crate::isolate::Host;
use crate::ssd::{Origin, SystemDescription};
use model_description::read::{ModelInfo, Variable};
use model_description::{BaseType, Causality};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;

/// The SSP connector type of a variable (`Real`, `Integer`, `Boolean`, `String`,
/// `Enumeration`), as `ssc:` elements name them; FMI 3.0's types by their FMI 2.0 names.
fn ssp_type(v: &Variable) -> String {
    match (v.type_name.as_str(), v.base_type) {
        ("Enumeration", _) => "Enumeration".into(),
        (_, Some(t)) => t.fmi2_name().into(),
        (other, None) => other.into(),
    }
}

/// The connectors an SSD declares for a component must be what its FMU has: a variable of
/// that name, with the causality the SSP kind stands for and the declared type.
fn check_connectors(c: &crate::ssd::Component, fmu: &Fmu) -> Result<()> {
    let info = &fmu.info;
    for k in &c.connectors {
        let at = format!("component '{}', connector '{}'", c.name, k.name);
        let causality: Causality = match k.kind.as_str() {
            "input" | "output" | "parameter" | "calculatedParameter" => {
                k.kind.parse().expect("an FMI causality")
            }
            other => {
                return Err(format!(
                    "{at}: kind '{other}' is not one of input, output, parameter, \
                     calculatedParameter (SSP 1.0 kinds an FMI 2 variable can have)"
                )
                .into())
            }
        };
        let v = info.variable(&k.name).ok_or(format!(
            "{at}: the FMU {} has no variable '{}'",
            fmu.model_identifier, k.name
        ))?;
        if v.causality != causality {
            return Err(format!(
                "{at}: declared kind '{causality}', but the FMU's variable is a {}",
                v.causality
            )
            .into());
        }
        if !k.ty.is_empty() && k.ty != ssp_type(v) {
            return Err(format!(
                "{at}: declared type ssc:{}, but the FMU's variable is {}",
                k.ty,
                ssp_type(v)
            )
            .into());
        }
    }
    Ok(())
}

/// A parameter value of the description: component index, variable name, value.
type Parameter = (usize, String, crate::ParamValue);

/// The FMUs of the description, each file loaded once, instantiated for `coupling`.
fn components(
    desc: &SystemDescription,
    origin: &Origin,
    coupling: Coupling,
    isolate: Option<&Arc<Host>>,
) -> Result<(Vec<Component>, Vec<Parameter>)> {
    let mut fmus: HashMap<&str, Arc<Fmu>> = HashMap::new();
    let mut names: HashSet<&str> = HashSet::new();
    let mut components = Vec::with_capacity(desc.components.len());
    let mut parameters = Vec::new();
    for (k, c) in desc.components.iter().enumerate() {
        if !names.insert(&c.name) {
            return Err(format!("two components are named '{}'", c.name).into());
        }
        let in_component = |e: Error| e.context(format!("component '{}'", c.name));
        let fmu = match fmus.get(c.source.as_str()) {
            Some(f) => f.clone(),
            None => {
                let path = origin.resolve(&c.source, "source").map_err(in_component)?;
                let f = match origin.member(&c.source) {
                    Some((archive, member)) => Fmu::load_member(archive, &member, &path, isolate),
                    None => Fmu::load_from(&path, !origin.is_bundle(), isolate),
                }
                .map_err(in_component)?;
                let f = Arc::new(f);
                fmus.insert(&c.source, f.clone());
                f
            }
        };
        check_connectors(c, &fmu)?;
        let instance = match coupling {
            Coupling::CoSimulation => fmu.instantiate(&c.name, false)?,
            Coupling::Continuous => fmu
                .instantiate_model_exchange(&c.name, false)
                .map_err(in_component)?,
        };
        for (p, v) in &c.parameters {
            parameters.push((k, p.clone(), v.clone()));
        }
        components.push(Component {
            name: c.name.clone(),
            fmu,
            instance,
        });
    }
    Ok((components, parameters))
}

/// One connection's ends, resolved.
struct Ends<'a> {
    what: String,
    src: usize,
    dst: usize,
    src_var: &'a Variable,
    dst_var: &'a Variable,
}

fn resolve<'a>(
    conn: &crate::ssd::Connection,
    components: &'a [Component],
    index: &HashMap<&str, usize>,
) -> Result<Ends<'a>> {
    let what = format!(
        "connection {}.{} -> {}.{}",
        conn.start_element, conn.start_connector, conn.end_element, conn.end_connector
    );
    // One end: its component's index and the variable it names.
    let end = |element: &str, connector: &str| -> Result<(usize, &'a Variable)> {
        let k = *index
            .get(element)
            .ok_or(format!("{what}: no component '{element}'"))?;
        let var = components[k]
            .fmu
            .info
            .variable(connector)
            .ok_or(format!("{what}: {element} has no variable '{connector}'"))?;
        Ok((k, var))
    };
    let (src, src_var) = end(&conn.start_element, &conn.start_connector)?;
    let (dst, dst_var) = end(&conn.end_element, &conn.end_connector)?;
    if !matches!(
        src_var.causality,
        Causality::Output | Causality::CalculatedParameter | Causality::Parameter
    ) {
        return Err(format!(
            "{what}: the start '{}' is an {}, not an output",
            src_var.name, src_var.causality
        )
        .into());
    }
    if dst_var.causality != Causality::Input {
        return Err(format!(
            "{what}: the end '{}' is a {}, not an input",
            dst_var.name, dst_var.causality
        )
        .into());
    }
    if src_var.type_name != dst_var.type_name && ssp_type(src_var) != ssp_type(dst_var) {
        return Err(format!(
            "{what}: type mismatch ({} -> {})",
            ssp_type(src_var),
            ssp_type(dst_var)
        )
        .into());
    }
    Ok(Ends {
        what,
        src,
        dst,
        src_var,
        dst_var,
    })
}

/// The links between components (one per source, destination and type), every input driven
/// once, and `edges[a]` holding `b` when one of `b`'s *connected* outputs depends directly on
/// an input `a` drives: an output nobody reads cannot close a loop (the arm's accelerometer
/// depends on the torque, but no controller reads it).
fn links(
    desc: &SystemDescription,
    components: &[Component],
) -> Result<(Vec<Link>, Vec<Vec<usize>>)> {
    let index: HashMap<&str, usize> = components
        .iter()
        .enumerate()
        .map(|(i, c)| (c.name.as_str(), i))
        .collect();
    let mut links: Vec<Link> = Vec::new();
    let mut link_of: HashMap<(usize, usize, BaseType), usize> = HashMap::new();
    let mut driven: HashMap<(usize, u32), String> = HashMap::new();
    // Per component, the positions of its outputs that a connection reads.
    let mut read_outputs: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut ends = Vec::with_capacity(desc.connections.len());
    for conn in &desc.connections {
        let e = resolve(conn, components, &index)?;
        let ty = match e.src_var.base_type {
            Some(t @ (BaseType::Real | BaseType::Integer | BaseType::Boolean)) => t,
            _ => {
                return Err(format!(
                    "{}: {} connections are not supported",
                    e.what,
                    ssp_type(e.src_var)
                )
                .into())
            }
        };
        if let Some(prev) = driven.insert((e.dst, e.dst_var.value_reference), e.what.clone()) {
            return Err(format!("{}: the input is already driven by {prev}", e.what).into());
        }
        let li = *link_of.entry((e.src, e.dst, ty)).or_insert_with(|| {
            links.push(Link {
                src: e.src,
                dst: e.dst,
                ty,
                src_vrs: Vec::new(),
                dst_vrs: Vec::new(),
            });
            links.len() - 1
        });
        links[li].src_vrs.push(e.src_var.value_reference);
        links[li].dst_vrs.push(e.dst_var.value_reference);
        let position = components[e.src]
            .fmu
            .info
            .position(&conn.start_connector)
            .expect("resolved");
        read_outputs.entry(e.src).or_default().push(position);
        ends.push((e.src, e.dst, conn.end_connector.as_str()));
    }
    let mut edges = vec![Vec::<usize>::new(); components.len()];
    let mut seen: HashSet<(usize, usize)> = HashSet::new();
    for (src, dst, input) in ends {
        let info: &ModelInfo = &components[dst].fmu.info;
        let input = info.position(input).expect("resolved");
        let feeds = read_outputs
            .get(&dst)
            .is_some_and(|outs| outs.iter().any(|o| info.depends(*o, input)));
        if feeds && seen.insert((src, dst)) {
            edges[src].push(dst);
        }
    }
    Ok((links, edges))
}

impl System {
    /// Loads every FMU the description names (paths relative to `base`) and checks the wiring.
    pub fn build(desc: &SystemDescription, base: &Path) -> Result<System> {
        Self::build_coupled(desc, base, Coupling::CoSimulation)
    }

    /// As [`System::build`], with the FMUs instantiated for `coupling`.
    pub fn build_coupled(
        desc: &SystemDescription,
        base: &Path,
        coupling: Coupling,
    ) -> Result<System> {
        Self::build_in(desc, &Origin::Folder(base.to_path_buf()), coupling)
    }

    /// As [`System::build_coupled`], the FMUs found by `origin`'s rule.
    pub fn build_in(
        desc: &SystemDescription,
        origin: &Origin,
        coupling: Coupling,
    ) -> Result<System> {
        Self::build_with(desc, origin, coupling, None)
    }

    /// As [`System::build_in`]; with `isolate`, every instance in a host process of its own.
    pub fn build_with(
        desc: &SystemDescription,
        origin: &Origin,
        coupling: Coupling,
        isolate: Option<Host>,
    ) -> Result<System> {
        crate::log::install();
        let isolate = isolate.map(Arc::new);
        let (components, parameters) = components(desc, origin, coupling, isolate.as_ref())?;
        let (links, edges) = links(desc, &components)?;
        let order = topological(&edges).map_err(|cycle| {
            let names: Vec<&str> = cycle.iter().map(|i| components[*i].name.as_str()).collect();
            format!(
                "algebraic loop: {} depend on each other through direct feedthrough; break it \
                 with a component without feedthrough (or a delay)",
                names.join(" -> ")
            )
        })?;
        let mut incoming = vec![Vec::new(); components.len()];
        let mut outgoing = vec![Vec::new(); components.len()];
        for (i, l) in links.iter().enumerate() {
            incoming[l.dst].push(i);
            outgoing[l.src].push(i);
        }
        let cache = links.iter().map(|l| vec![0.0; l.src_vrs.len()]).collect();
        let mut rank = vec![0; components.len()];
        for (k, c) in order.iter().enumerate() {
            rank[*c] = k;
        }
        let state_counts = components.iter().map(|c| c.fmu.state_count()).collect();
        let inputs = if origin.is_bundle() {
            Vec::new()
        } else {
            let fmus = components.iter().map(|c| c.fmu.path.clone());
            desc.parameter_files.iter().cloned().chain(fmus).collect()
        };
        let by_name = components
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), i))
            .collect();
        Ok(System {
            name: desc.name.clone(),
            components,
            by_name,
            links,
            order,
            rank,
            incoming,
            outgoing,
            cache,
            ints: Vec::new(),
            settings: desc.settings.clone(),
            parameters,
            coupling,
            state_counts,
            inputs,
            ended: None,
            inputs_bound: None,
            lone: false,
            _unpacked: None,
        })
    }

    /// Builds the system of an `.ssd` or `.ssp` file, or of one FMU alone.
    pub fn from_file(path: &Path) -> Result<System> {
        Self::from_file_coupled(path, Coupling::CoSimulation)
    }

    /// Builds the system of an `.ssd` or `.ssp` file, or of one FMU alone, for `coupling`.
    pub fn from_file_coupled(path: &Path, coupling: Coupling) -> Result<System> {
        Self::from_file_with(path, coupling, None)
    }

    /// As [`System::from_file_coupled`]; with `isolate`, every instance in a host process of
    /// its own.
    pub fn from_file_with(
        path: &Path,
        coupling: Coupling,
        isolate: Option<Host>,
    ) -> Result<System> {
        let kind = crate::ssd::FileKind::of(path)?;
        let (desc, origin, unpacked) = SystemDescription::read_as(path, kind)?;
        let mut sys = Self::build_with(&desc, &origin, coupling, isolate)
            .map_err(|e| e.context(path.display().to_string()))?;
        sys._unpacked = unpacked;
        sys.lone = kind == crate::ssd::FileKind::Fmu;
        sys.inputs.insert(0, path.to_path_buf());
        Ok(sys)
    }
}

/// Topological order of `edges` (a -> b: a before b), the smallest ready node first (so the
/// order of unconstrained nodes is theirs); a cycle is returned as the error.
pub(super) fn topological(edges: &[Vec<usize>]) -> std::result::Result<Vec<usize>, Vec<usize>> {
    let n = edges.len();
    let mut indeg = vec![0; n];
    for e in edges {
        for &b in e {
            indeg[b] += 1;
        }
    }
    let mut ready: BinaryHeap<Reverse<usize>> =
        (0..n).filter(|&i| indeg[i] == 0).map(Reverse).collect();
    let mut order = Vec::with_capacity(n);
    let mut done = vec![false; n];
    while let Some(Reverse(next)) = ready.pop() {
        done[next] = true;
        order.push(next);
        for &b in &edges[next] {
            indeg[b] -= 1;
            if indeg[b] == 0 {
                ready.push(Reverse(b));
            }
        }
    }
    if order.len() == n {
        return Ok(order);
    }
    // Every remaining node is on or behind a cycle: walk one.
    let mut cycle = Vec::new();
    let mut at = (0..n).find(|&i| !done[i]).expect("nodes remain");
    while !cycle.contains(&at) {
        cycle.push(at);
        at = *edges[at]
            .iter()
            .find(|&&b| !done[b])
            .expect("a remaining node has a remaining successor");
    }
    let from = cycle.iter().position(|&c| c == at).expect("on the cycle");
    let mut c = cycle[from..].to_vec();
    c.push(at);
    Err(c)
}

#[cfg(test)]
mod tests {
    use super::topological;

    #[test]
    fn order_and_loops() {
        assert_eq!(
            topological(&[vec![], vec![0], vec![]]).unwrap(),
            vec![1, 0, 2]
        );
        let cycle = topological(&[vec![1], vec![2], vec![0]]).unwrap_err();
        assert_eq!(cycle.first(), cycle.last());
        assert_eq!(cycle.len(), 4);
    }

    /// The old order (the smallest node with no remaining predecessor, searched each time)
    /// on a few graphs, against the heap.
    #[test]
    fn heap_order_is_the_smallest_ready_first() {
        let old = |edges: &[Vec<usize>]| {
            let n = edges.len();
            let mut indeg = vec![0; n];
            for e in edges {
                for &b in e {
                    indeg[b] += 1;
                }
            }
            let (mut order, mut done) = (Vec::new(), vec![false; n]);
            while let Some(next) = (0..n).find(|&i| !done[i] && indeg[i] == 0) {
                done[next] = true;
                order.push(next);
                for &b in &edges[next] {
                    indeg[b] -= 1;
                }
            }
            order
        };
        for edges in [
            vec![vec![3], vec![0], vec![], vec![]],
            vec![vec![], vec![0, 2], vec![0], vec![1]],
            vec![vec![4], vec![4], vec![1], vec![0, 2], vec![]],
        ] {
            assert_eq!(topological(&edges).unwrap(), old(&edges), "{edges:?}");
        }
    }
}
