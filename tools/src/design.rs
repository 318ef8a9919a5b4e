//! `flexarm design-outer-loop`: Khorrami & Zheng's output-feedback LQ design of the outer loop.
//!
//! The paper leaves three things open that change the optimum: what y measures (Eq. 38's `C_1`
//! is garbled), how Eq. 22 scales joint 1's torque (as printed, or as Eqs. 24/26 require), and
//! X0 (Eq. 47c). Each is an option; `--table` prints every combination
//! (docs/controllers.md discusses them and the default).

use fmu_controller::lq::{design, linearise, Design, Output, Problem, Scaling};
use fmu_plant::config::ArmConfig;
use nalgebra::{DMatrix, DVector};

/// Which `X0 = E[z0 z0']` the cost averages over; the paper does not say.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum X0 {
    /// `X0 = I`: every initial state direction weighted alike.
    Identity,
    /// `X0 = z0 z0'` for the manoeuvre's own initial error (start at rest at theta_start).
    Maneuver,
}

/// What y measures (`lq::Output`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputArg {
    /// alpha'(L_2): the tip velocity relative to the forearm's base frame.
    Relative,
    /// L_2 theta_2' + alpha'(L_2): the tip velocity relative to link 1.
    JointPlusDeflection,
    /// L_2 (theta_1' + theta_2') + alpha'(L_2).
    LinkPlusDeflection,
    /// The absolute tip velocity normal to the forearm at theta_f.
    AbsoluteTipVelocity,
}

impl From<OutputArg> for Output {
    fn from(o: OutputArg) -> Output {
        match o {
            OutputArg::Relative => Output::Relative,
            OutputArg::JointPlusDeflection => Output::JointPlusDeflection,
            OutputArg::LinkPlusDeflection => Output::LinkPlusDeflection,
            OutputArg::AbsoluteTipVelocity => Output::AbsoluteTipVelocity,
        }
    }
}

/// How Eq. 22 scales joint 1's torque (`lq::Scaling`, InnerLoop's `scaling`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ScalingArg {
    /// u = D v + h in SI (InnerLoop scaling = 1).
    Consistent,
    /// Eq. 22 as printed: u_1 x rho_2 / rho_1 (InnerLoop scaling = 2).
    Printed,
}

impl From<ScalingArg> for Scaling {
    fn from(s: ScalingArg) -> Scaling {
        match s {
            ScalingArg::Consistent => Scaling::Consistent,
            ScalingArg::Printed => Scaling::Printed,
        }
    }
}

/// The command-line options of `flexarm design-outer-loop`.
#[derive(clap::Args, Clone, Debug)]
pub struct Options {
    #[arg(long, default_value = "KhorramiZhengArm")]
    pub arm: String,
    /// Inner-loop position gains K_i1 [1/s2].
    #[arg(long, value_delimiter = ',', default_value = "100,100")]
    pub k1: Vec<f64>,
    /// Inner-loop rate gains K_i2 [1/s].
    #[arg(long, value_delimiter = ',', default_value = "20,20")]
    pub k2: Vec<f64>,
    /// Final joint angles the loop is linearised about [deg].
    #[arg(long, value_delimiter = ',', default_value = "30,30")]
    pub theta_final_deg: Vec<f64>,
    /// Initial joint angles for --x0 maneuver [deg].
    #[arg(long, value_delimiter = ',', default_value = "0,0")]
    pub theta_start_deg: Vec<f64>,
    /// Diagonal of Q over z = (joint errors, modes, their rates); default the paper's.
    #[arg(long, value_delimiter = ',')]
    pub q: Option<Vec<f64>>,
    /// Diagonal of R; default the paper's diag(0.01, 0.0001).
    #[arg(long, value_delimiter = ',')]
    pub r: Option<Vec<f64>>,
    #[arg(long, value_enum, default_value = "maneuver")]
    pub x0: X0,
    /// What y measures.
    #[arg(long, value_enum, default_value = "absolute-tip-velocity")]
    pub output: OutputArg,
    /// The inner loop's Eq. 22 scaling.
    #[arg(long, value_enum, default_value = "consistent")]
    pub scaling: ScalingArg,
    /// Starting gain of the descent (default 0, the inner loop alone; must stabilise).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub k0: Option<Vec<f64>>,
    /// Also evaluate J at this gain (e.g. a published one) in the same problem.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub compare: Option<Vec<f64>>,
    /// Print the design for every output, scaling and X0 as one table.
    #[arg(long)]
    pub table: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl Default for Options {
    fn default() -> Self {
        use clap::{Args, FromArgMatches};
        let cmd = Options::augment_args(clap::Command::new("defaults"));
        Options::from_arg_matches(&cmd.get_matches_from(["defaults"])).expect("defaults parse")
    }
}

/// A designed gain and what it was designed for.
pub struct Solution {
    pub design: Design,
    /// The weights of the joint rates in y (TipVelocityFeedback's `joint[i].rateWeight`).
    pub rate_weights: Vec<f64>,
    /// J at `--compare`, if given and stabilising.
    pub compare_cost: Option<f64>,
}

/// Linearises and designs for `o`.
pub fn solve(o: &Options) -> Result<Solution, String> {
    let plant = ArmConfig::preset(&o.arm)
        .ok_or_else(|| format!("unknown arm '{}'", o.arm))?
        .params();
    let nominal = plant.rigid();
    let nj = plant.links.len();
    if o.theta_final_deg.len() != nj {
        return Err(format!("--theta-final-deg needs {nj} entries"));
    }
    let theta_f: Vec<f64> = o.theta_final_deg.iter().map(|d| d.to_radians()).collect();
    let rate_weights = Output::from(o.output).rate_weights(&plant, &theta_f);
    let sys = linearise(
        &plant,
        &nominal,
        &o.k1,
        &o.k2,
        &theta_f,
        o.scaling.into(),
        &rate_weights,
    )?;
    let nz = sys.a.nrows();
    let n = nz / 2;
    // The paper's weights: 0.1 on joint errors, 1 on modal states; R = diag(0.01, 0.0001).
    let q = o.q.clone().unwrap_or_else(|| {
        (0..nz)
            .map(|i| if i % n < nj { 0.1 } else { 1.0 })
            .collect()
    });
    let r = o.r.clone().unwrap_or_else(|| {
        if nj == 2 {
            vec![0.01, 0.0001]
        } else {
            vec![0.01; nj]
        }
    });
    if q.len() != nz || r.len() != nj {
        return Err(format!("--q needs {nz} entries and --r {nj}"));
    }
    let x0 = match o.x0 {
        X0::Identity => DMatrix::identity(nz, nz),
        X0::Maneuver => {
            if o.theta_start_deg.len() != nj {
                return Err(format!("--theta-start-deg needs {nj} entries"));
            }
            let mut z0 = DVector::zeros(nz);
            for k in 0..nj {
                z0[k] = (o.theta_start_deg[k] - o.theta_final_deg[k]).to_radians();
            }
            &z0 * z0.transpose()
        }
    };
    let problem = Problem {
        sys: &sys,
        q: DMatrix::from_diagonal(&DVector::from_vec(q)),
        r: DMatrix::from_diagonal(&DVector::from_vec(r)),
        x0,
    };
    let gain = |k: &Option<Vec<f64>>, what: &str| -> Result<Option<DMatrix<f64>>, String> {
        match k {
            None => Ok(None),
            Some(k) if k.len() == nj => Ok(Some(DMatrix::from_column_slice(nj, 1, k))),
            Some(k) => Err(format!("--{what} needs {nj} entries, got {}", k.len())),
        }
    };
    let k0 = gain(&o.k0, "k0")?.unwrap_or_else(|| DMatrix::zeros(nj, 1));
    let compare_cost = gain(&o.compare, "compare")?
        .and_then(|k| problem.evaluate(&k))
        .map(|e| e.cost);
    let design = design(&problem, k0, 1e-6, 2000)?;
    Ok(Solution {
        design,
        rate_weights,
        compare_cost,
    })
}

/// The command-line spelling of an option value.
fn value_name(e: &impl clap::ValueEnum) -> String {
    e.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

fn table(o: &Options) -> Result<(), String> {
    use clap::ValueEnum;
    println!(
        "outer-loop designs for {}, inner loop K1 = {:?}, K2 = {:?}, linearised about {:?} deg",
        o.arm, o.k1, o.k2, o.theta_final_deg
    );
    let compare = o.compare.as_ref().map(|k| format!("{k:?}"));
    println!(
        "\n| Eq. 22 scaling | output y | X0 | K | J(K) | converged |{}",
        compare
            .as_ref()
            .map(|k| format!(" J({k}) |"))
            .unwrap_or_default()
    );
    println!(
        "|---|---|---|---|---|---|{}",
        if compare.is_some() { "---|" } else { "" }
    );
    for scaling in ScalingArg::value_variants() {
        for output in OutputArg::value_variants() {
            for x0 in X0::value_variants() {
                let mut v = o.clone();
                v.scaling = *scaling;
                v.output = *output;
                v.x0 = *x0;

                let row = match solve(&v) {
                    Ok(s) => {
                        let k: Vec<String> = s.design.k.iter().map(|x| format!("{x:.4}")).collect();
                        format!(
                            "({}) | {:.4} | {} |{}",
                            k.join(", "),
                            s.design.cost,
                            if s.design.converged { "yes" } else { "no" },
                            if compare.is_some() {
                                s.compare_cost
                                    .map(|c| format!(" {c:.4} |"))
                                    .unwrap_or(" unstable |".into())
                            } else {
                                String::new()
                            }
                        )
                    }
                    Err(e) => format!("failed: {e} | | |"),
                };
                println!(
                    "| {} | {} | {} | {row}",
                    value_name(scaling),
                    value_name(output),
                    value_name(x0)
                );
            }
        }
    }
    Ok(())
}

pub fn run(o: Options) -> Result<(), String> {
    if o.table {
        return table(&o);
    }
    let s = solve(&o)?;
    let d = &s.design;
    let mut eig = d.eigenvalues.clone();
    eig.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if o.json {
        let k: Vec<String> = d.k.iter().map(|x| format!("{x:?}")).collect();
        let w: Vec<String> = s.rate_weights.iter().map(|x| format!("{x:?}")).collect();
        let e: Vec<String> = eig
            .iter()
            .map(|(re, im)| format!("[{re:?}, {im:?}]"))
            .collect();
        println!(
            "{{\"K\": [{}], \"rateWeights\": [{}], \"cost\": {:?}, \"gradientNorm\": {:?}, \"converged\": {}, \"iterations\": {}, \"eigenvalues\": [{}]}}",
            k.join(", "),
            w.join(", "),
            d.cost,
            d.gradient_norm,
            d.converged,
            d.iterations,
            e.join(", ")
        );
        return Ok(());
    }
    println!(
        "outer-loop design for {} (X0 = {:?}, y = {:?}, Eq. 22 {:?}), inner loop K1 = {:?}, K2 = {:?}",
        o.arm, o.x0, o.output, o.scaling, o.k1, o.k2
    );
    println!(
        "linearised about theta_f = {:?} deg; y = tip velocity relative to the forearm + {:?} . joint rates",
        o.theta_final_deg, s.rate_weights
    );
    for (i, k) in d.k.iter().enumerate() {
        println!("  K[{}] = {k:.6} rad/(m.s)", i + 1);
    }
    println!("  cost J = {:.6}", d.cost);
    if let (Some(k), Some(c)) = (&o.compare, s.compare_cost) {
        println!("  J at --compare {k:?} = {c:.6}");
    }
    println!(
        "  gradient norm = {:.3e} after {} iterations ({})",
        d.gradient_norm,
        d.iterations,
        if d.converged {
            "stationary point"
        } else {
            "NOT converged"
        }
    );
    println!(
        "  to use it: TipVelocityFeedback joint[i].gain = K, joint[i].rateWeight = {:?}; InnerLoop scaling = {}",
        s.rate_weights,
        match o.scaling {
            ScalingArg::Consistent => 1,
            ScalingArg::Printed => 2,
        }
    );
    println!("  closed-loop eigenvalues:");
    for (re, im) in eig {
        println!("    {re:12.5} {im:+12.5}i");
    }
    Ok(())
}
