//! `flexarm design-outer-loop`: Khorrami & Zheng's output-feedback LQ design of the outer loop.

use fmu_controller::lq::{design, linearise, Problem};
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

/// The command-line options of `flexarm design-outer-loop`.
#[derive(clap::Args)]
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
    #[arg(long, value_enum, default_value = "identity")]
    pub x0: X0,
    /// y = relative tip velocity + weight * last joint rate (0: the paper's y_1).
    #[arg(long, default_value_t = 0.0)]
    pub joint_rate_weight: f64,
    /// Starting gain of the descent (default 0, the inner loop alone; must stabilise).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub k0: Option<Vec<f64>>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(o: Options) -> Result<(), String> {
    let plant = ArmConfig::presets()
        .into_iter()
        .find(|c| c.model_identifier == o.arm)
        .ok_or_else(|| format!("unknown arm '{}'", o.arm))?
        .params();
    let mut nominal = plant.clone();
    for l in &mut nominal.links {
        l.modes = 0;
    }
    let nj = plant.links.len();
    let theta_f: Vec<f64> = o.theta_final_deg.iter().map(|d| d.to_radians()).collect();
    let sys = linearise(
        &plant,
        &nominal,
        &o.k1,
        &o.k2,
        &theta_f,
        o.joint_rate_weight,
    )?;
    let nz = sys.a.nrows();
    let n = nz / 2;
    // The paper's weights: 0.1 on joint errors, 1 on modal states; R = diag(0.01, 0.0001).
    let q = o.q.unwrap_or_else(|| {
        (0..nz)
            .map(|i| if i % n < nj { 0.1 } else { 1.0 })
            .collect()
    });
    let r = o.r.unwrap_or_else(|| {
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
    let k0 = match &o.k0 {
        None => DMatrix::zeros(nj, 1),
        Some(k) if k.len() == nj => DMatrix::from_column_slice(nj, 1, k),
        Some(k) => return Err(format!("--k0 needs {nj} entries, got {}", k.len())),
    };
    if !o.json {
        if let Some(e) = problem.evaluate(&k0) {
            println!("starting gain {:?}: J = {:.6}", k0.as_slice(), e.cost);
        }
    }
    let d = design(&problem, k0, 1e-6, 2000)?;
    let mut eig = d.eigenvalues.clone();
    eig.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if o.json {
        let k: Vec<String> = d.k.iter().map(|x| format!("{x:?}")).collect();
        let e: Vec<String> = eig
            .iter()
            .map(|(re, im)| format!("[{re:?}, {im:?}]"))
            .collect();
        println!(
            "{{\"K\": [{}], \"cost\": {:?}, \"gradientNorm\": {:?}, \"converged\": {}, \"iterations\": {}, \"eigenvalues\": [{}]}}",
            k.join(", "),
            d.cost,
            d.gradient_norm,
            d.converged,
            d.iterations,
            e.join(", ")
        );
        return Ok(());
    }
    println!(
        "outer-loop design for {} (X0 = {:?}), inner loop K1 = {:?}, K2 = {:?}",
        o.arm, o.x0, o.k1, o.k2
    );
    println!(
        "linearised about theta_f = {:?} deg; y = relative tip velocity + {} * last joint rate",
        o.theta_final_deg, o.joint_rate_weight
    );
    for (i, k) in d.k.iter().enumerate() {
        println!("  K[{}] = {k:.6} rad/(m.s)", i + 1);
    }
    println!("  cost J = {:.6}", d.cost);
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
    println!("  closed-loop eigenvalues:");
    for (re, im) in eig {
        println!("    {re:12.5} {im:+12.5}i");
    }
    Ok(())
}
