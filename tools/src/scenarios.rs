//! The paper scenarios: one SSP system per simulation figure, written to `scenarios/` by
//! `flexarm scenarios` (and checked for staleness by the tests). The master runs the files,
//! so they are also what OMSimulator, libcosim or FMPy would run.

use crate::design;
use flexarm_master::ssd::{Component, Connection, Connector, Settings};
use flexarm_master::{ParamValue, SystemDescription};
use model_description::read::ModelInfo;
use model_description::Causality;

/// Where the scenarios find the packaged FMUs, relative to `scenarios/`.
const FMU_DIR: &str = "../target/fmus";

pub struct Scenario {
    pub name: &'static str,
    pub paper: Paper,
    pub title: &'static str,
    pub system: SystemDescription,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Paper {
    DeLuca,
    Khorrami,
}

/// A component being declared: instance name, FMU, parameter values.
type Declared = (String, String, Vec<(String, ParamValue)>);

struct Builder {
    /// The shipped FMUs' committed model descriptions (kept up to date by `flexarm xml`).
    mds: Vec<ModelInfo>,
    components: Vec<Declared>,
    connections: Vec<Connection>,
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

impl Builder {
    fn new() -> Self {
        Builder {
            mds: crate::checkout::committed_models()
                .expect("the committed model descriptions read"),
            components: Vec::new(),
            connections: Vec::new(),
        }
    }

    fn add(&mut self, name: &str, fmu: &str, params: Vec<(&str, ParamValue)>) -> &mut Self {
        self.components.push((
            name.into(),
            fmu.into(),
            params
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        ));
        self
    }

    fn connect(&mut self, from: &str, out: &str, to: &str, input: &str) -> &mut Self {
        self.connections.push(Connection {
            start_element: from.into(),
            start_connector: out.into(),
            end_element: to.into(),
            end_connector: input.into(),
        });
        self
    }

    fn md(&self, component: &str) -> &ModelInfo {
        let fmu = &self
            .components
            .iter()
            .find(|c| c.0 == component)
            .expect("component declared")
            .1;
        self.mds
            .iter()
            .find(|m| {
                m.co_simulation
                    .as_ref()
                    .is_some_and(|cs| &cs.model_identifier == fmu)
            })
            .expect("shipped FMU")
    }

    /// Connects every output of `from` to the input of the same name of `to`, with `map`
    /// renaming the input side.
    fn connect_matching(
        &mut self,
        from: &str,
        to: &str,
        map: impl Fn(&str) -> String,
    ) -> &mut Self {
        let names = |md: &ModelInfo, causality| -> Vec<String> {
            md.variables
                .iter()
                .filter(|v| v.causality == causality)
                .map(|v| v.name.clone())
                .collect()
        };
        let outs = names(self.md(from), Causality::Output);
        let ins = names(self.md(to), Causality::Input);
        for o in outs {
            let i = map(&o);
            if ins.contains(&i) {
                self.connect(from, &o, to, &i);
            }
        }
        self
    }

    /// The scenario of the declared system: from t = 0 to `stop`, Jacobi steps of `step`,
    /// results every `output_interval`.
    fn scenario(
        &self,
        (paper, name, title): (Paper, &'static str, &'static str),
        (stop, step, output_interval): (f64, f64, f64),
    ) -> Scenario {
        let settings = Settings {
            start_time: Some(0.0),
            stop_time: Some(stop),
            step_size: Some(step),
            output_interval: Some(output_interval),
            algorithm: Some("jacobi".into()),
        };
        Scenario {
            name,
            paper,
            title,
            system: self.build(name, title, settings),
        }
    }

    fn build(&self, name: &str, description: &str, settings: Settings) -> SystemDescription {
        let components = self
            .components
            .iter()
            .map(|(n, fmu, params)| {
                let md = self.md(n);
                let mut used: Vec<&str> = params.iter().map(|p| p.0.as_str()).collect();
                for c in &self.connections {
                    if &c.start_element == n {
                        used.push(&c.start_connector);
                    }
                    if &c.end_element == n {
                        used.push(&c.end_connector);
                    }
                }
                let connectors = md
                    .variables
                    .iter()
                    .filter(|v| used.contains(&v.name.as_str()))
                    .map(|v| Connector {
                        name: v.name.clone(),
                        kind: match v.causality {
                            Causality::Input => "input",
                            Causality::Output => "output",
                            Causality::CalculatedParameter => "calculatedParameter",
                            _ => "parameter",
                        }
                        .into(),
                        ty: v
                            .base_type
                            .map_or(v.type_name.as_str(), |t| t.fmi2_name())
                            .into(),
                    })
                    .collect();
                Component {
                    name: n.clone(),
                    source: format!("{FMU_DIR}/{fmu}.fmu"),
                    connectors,
                    parameters: params.clone(),
                }
            })
            .collect();
        SystemDescription {
            parameter_files: Vec::new(),
            name: name.into(),
            description: description.into(),
            components,
            connections: self.connections.clone(),
            settings,
        }
    }
}

fn reference_map(o: &str) -> String {
    // JointTrajectory outputs joint[i].angle/rate/acceleration -> controller ...Ref inputs.
    format!("{o}Ref")
}

/// De Luca & Siciliano: arm + Eq. 38 trajectory + one controller.
fn deluca(
    name: &'static str,
    title: &'static str,
    end2: f64,
    controller: &str,
    params: Vec<(&str, ParamValue)>,
) -> Scenario {
    let mut b = Builder::new();
    b.add("arm", "DeLucaSicilianoArm", vec![])
        .add(
            "reference",
            "JointTrajectory",
            vec![
                ("joint[1].end", ParamValue::Real(deg(45.0))),
                ("joint[2].end", ParamValue::Real(deg(end2))),
                ("travelTime", ParamValue::Real(8.0)),
            ],
        )
        .add("controller", controller, params);
    b.connect_matching("arm", "controller", |o| o.to_string())
        .connect_matching("reference", "controller", reference_map)
        .connect_matching("controller", "arm", |o| o.to_string());
    b.scenario((Paper::DeLuca, name, title), (12.0, 1e-3, 1e-2))
}

/// The outer-loop design of the Khorrami scenarios: `flexarm design-outer-loop` with its
/// defaults (docs/controllers.md), the gain rounded to four significant digits so that the
/// committed scenario does not depend on the last bits of the optimiser (it stops at a
/// gradient of 1e-6 of its start). Returns the gain, y's joint-rate weights, and InnerLoop's
/// `scaling` value the design assumed.
pub fn outer_loop_design() -> (Vec<f64>, Vec<f64>, i32) {
    let o = design::Options::default();
    let s = design::solve(&o).expect("the shipped arm's outer loop designs from K = 0");
    assert!(s.design.converged, "the shipped design converges");
    let k = s
        .design
        .k
        .iter()
        .map(|k| format!("{k:.3e}").parse().expect("a number"))
        .collect();
    let scaling = match o.scaling {
        design::ScalingArg::Consistent => 1,
        design::ScalingArg::Printed => 2,
    };
    (k, s.rate_weights, scaling)
}

/// Khorrami & Zheng: arm + quintic trajectory (30 deg per joint in 1 s) + controller(s).
fn khorrami(
    name: &'static str,
    title: &'static str,
    kind: &str,
    payload: bool,
    step: f64,
) -> Scenario {
    let mut b = Builder::new();
    let arm_params = if payload {
        // 10 % of the forearm mass; clamped-mass modes suit a tip load.
        vec![
            ("payload.mass", ParamValue::Real(0.015)),
            ("link[2].modeShapes", ParamValue::Integer(2)),
        ]
    } else {
        vec![]
    };
    b.add("arm", "KhorramiZhengArm", arm_params).add(
        "reference",
        "JointTrajectory",
        vec![
            ("profile", ParamValue::Integer(2)),
            ("joint[1].end", ParamValue::Real(deg(30.0))),
            ("joint[2].end", ParamValue::Real(deg(30.0))),
            ("travelTime", ParamValue::Real(1.0)),
        ],
    );
    match kind {
        "pd" => {
            b.add(
                "controller",
                "JointPD",
                vec![
                    ("joint[1].kp", ParamValue::Real(100.0)),
                    ("joint[2].kp", ParamValue::Real(100.0)),
                    ("joint[1].kd", ParamValue::Real(20.0)),
                    ("joint[2].kd", ParamValue::Real(20.0)),
                ],
            );
        }
        _ => {
            // The inner loop the outer loop was designed for (Eq. 22's scaling).
            let (_, _, scaling) = outer_loop_design();
            b.add(
                "controller",
                "InnerLoop",
                vec![("scaling", ParamValue::Integer(scaling))],
            );
        }
    }
    b.connect_matching("arm", "controller", |o| o.to_string())
        .connect_matching("reference", "controller", reference_map)
        .connect_matching("controller", "arm", |o| o.to_string());
    if kind == "outer" {
        let (k, weights, _) = outer_loop_design();
        b.add(
            "outer",
            "TipVelocityFeedback",
            vec![
                ("joint[1].gain", ParamValue::Real(k[0])),
                ("joint[2].gain", ParamValue::Real(k[1])),
                ("joint[1].rateWeight", ParamValue::Real(weights[0])),
                ("joint[2].rateWeight", ParamValue::Real(weights[1])),
            ],
        );
        b.connect("arm", "link[2].tip.deflectionRate", "outer", "tipVelocity")
            .connect_matching("arm", "outer", |o| o.to_string())
            .connect_matching("outer", "controller", |o| o.to_string());
    }
    b.scenario((Paper::Khorrami, name, title), (3.0, step, 1e-3))
}

/// Communication steps of the Khorrami scenarios. With its modes free, joint 2 has an
/// effective inertia near 1e-4 kg m2: the PD (20 N.m.s/rad) puts a pole near -1e5 1/s and the
/// inner loop one near -4e3 1/s (see `flexarm design-outer-loop`), and a loop sampled with a
/// step h is unstable once |pole| h exceeds about 2.
pub const KHORRAMI_PD_STEP: f64 = 5e-6;
pub const KHORRAMI_INNER_STEP: f64 = 1e-4;

pub fn all() -> Vec<Scenario> {
    // De Luca & Siciliano Eq. 42.
    let eq42 = || {
        vec![
            ("joint[1].kp", ParamValue::Real(1.0)),
            ("joint[2].kp", ParamValue::Real(0.04)),
            ("joint[1].kd", ParamValue::Real(2.0)),
            ("joint[2].kd", ParamValue::Real(0.4)),
        ]
    };
    vec![
        deluca("deluca-fig3", "De Luca & Siciliano Fig. 3: inversion feedback, trajectory Eq. 39, gains Eq. 40", 0.0, "InversionFeedback", vec![]),
        deluca("deluca-fig4", "De Luca & Siciliano Fig. 4: inversion feedback, trajectory Eq. 41, gains Eq. 40", 45.0, "InversionFeedback", vec![]),
        deluca("deluca-fig5", "De Luca & Siciliano Fig. 5: joint PD, trajectory Eq. 41, gains Eq. 42", 45.0, "JointPD", eq42()),
        deluca("deluca-fig6", "De Luca & Siciliano Fig. 6: inversion feedback, trajectory Eq. 41, gains Eq. 42", 45.0, "InversionFeedback", eq42()),
        deluca("deluca-fig7", "De Luca & Siciliano Fig. 7: inversion feedforward (Eq. 37, Eq. 43), trajectory Eq. 41, gains Eq. 42", 45.0, "InversionFeedforward", eq42()),
        khorrami("khorrami-fig3-pd", "Khorrami & Zheng Fig. 3: joint PD (100, 20), 30 deg per joint in 1 s", "pd", false, KHORRAMI_PD_STEP),
        khorrami("khorrami-fig3-inner", "Khorrami & Zheng Fig. 3: inner loop, 30 deg per joint in 1 s", "inner", false, KHORRAMI_INNER_STEP),
        khorrami("khorrami-fig4-outer", "Khorrami & Zheng Fig. 4: inner + outer loop (our LQ gain), 30 deg per joint in 1 s", "outer", false, KHORRAMI_INNER_STEP),
        khorrami("khorrami-fig4-payload", "Khorrami & Zheng Fig. 4: inner + outer loop, unchanged, with a payload of 10 % of the forearm mass", "outer", true, KHORRAMI_INNER_STEP),
    ]
}
