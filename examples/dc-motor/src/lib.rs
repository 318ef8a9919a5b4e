//! A DC motor with a gearbox and a current-limited driver, written the way a user of
//! `fmu-export` writes a model: the variables declared once with `variables!`, the physics in
//! `derivatives` and `do_step`, `export_fmu!` for the C ABI. `flexarm package-crate
//! examples/dc-motor` turns it into `DcMotor.fmu` (FMI 2.0 and 3.0, Co-Simulation and Model
//! Exchange).
//!
//! Model: armature current `i` with `L di/dt = V - R i - k n w`, `w` the rate of the load
//! shaft (after the gearbox of ratio `n`, so the motor turns at `n w`), and load torque
//! `tau = eta n k sat(i)`, where `sat` clips the current at the driver's limit `i_max` (the
//! driver limits the torque-producing current; the winding follows the RL circuit). Inputs are
//! held over a step, so `do_step` uses the exact solution of the linear ODE:
//! `i(t+h) = i_inf + (i - i_inf) exp(-R h / L)`, `i_inf = (V - k n w) / R`.

use fmu_export::derivatives::{DualValues, Real, Variables};
use fmu_export::{FmuModel, InstantiateContext, ModelDescription, Values};

fmu_export::variables! {
    /// The motor's variables, in value-reference order.
    pub struct Motor {
        voltage = real("voltage", "Terminal voltage of the motor").input(0.0).unit("V"),
        rate = real("shaft.rate", "Rate of the load shaft, after the gearbox (wire the joint rate)")
            .input(0.0).unit("rad/s"),
        current = real("current", "Armature current; its start value is the initial state")
            .state_output(0.0).unit("A"),
        torque = real("shaft.torque", "Torque on the load shaft (wire it to the joint torque)")
            .output(vec![current]).unit("N.m"),
        resistance = real("R", "Armature resistance").fixed(1.0).unit("Ohm").positive(),
        inductance = real("L", "Armature inductance").fixed(0.01).unit("H").positive(),
        k = real("k", "Torque constant (= back-EMF constant)").fixed(0.05).unit("N.m/A").positive(),
        ratio = real("gear.ratio", "Gear ratio n: motor rate / shaft rate").fixed(10.0).positive(),
        efficiency = real("gear.efficiency", "Gearbox efficiency").fixed(0.9).min(0.0).max(1.0),
        limit = real("currentLimit", "Driver current limit (|torque-producing current| <= limit)")
            .tunable(2.0).unit("A").positive(),
        der_current = real("der(current)", "Rate of change of the armature current")
            .derivative_of(current, vec![current, voltage, rate]).unit("A/s"),
    }
}

pub struct DcMotor {
    md: ModelDescription,
    v: Motor,
}

impl DcMotor {
    fn table() -> (ModelDescription, Motor) {
        let mut md = ModelDescription::new(
            "DcMotor",
            "DcMotor",
            "DC motor with gearbox and current-limited driver: voltage in, shaft torque out",
        );
        // The equations below are written over any `Real`: exact derivatives for free.
        md.capabilities.provides_directional_derivatives = true;
        let v = Motor::declare(&mut md);
        (md, v)
    }

    /// `(i_inf, R / L)` of the current ODE with the inputs held, in any scalar (`f64` to
    /// simulate, dual numbers for derivatives). Parameters are read without derivative.
    fn lag<T: Real>(&self, x: &impl Variables<T>) -> (T, f64) {
        let (v, p) = (&self.v, x.values());
        let (r, l) = (p.real(v.resistance), p.real(v.inductance));
        let back_emf = x.real(v.rate) * (p.real(v.k) * p.real(v.ratio));
        ((x.real(v.voltage) - back_emf) / r, r / l)
    }

    /// The shaft torque from the current, limited by the driver.
    fn write_torque<T: Real>(&self, x: &mut impl Variables<T>) {
        let (v, p) = (&self.v, x.values());
        let limit = p.real(v.limit);
        let gain = p.real(v.efficiency) * p.real(v.ratio) * p.real(v.k);
        let i = x.real(v.current);
        // Beyond the limit the torque no longer follows the current.
        let i = if i.re() > limit {
            T::from_f64(limit)
        } else if i.re() < -limit {
            T::from_f64(-limit)
        } else {
            i
        };
        x.set_real(v.torque, i * gain);
    }

    /// `der(current)`, in any scalar.
    fn write_derivative<T: Real>(&self, x: &mut impl Variables<T>) {
        let (i_inf, rate) = self.lag(x);
        let i = x.real(self.v.current);
        x.set_real(self.v.der_current, (i_inf - i) * rate);
    }
}

impl FmuModel for DcMotor {
    fn instantiate(_ctx: &InstantiateContext) -> fmu_export::Result<Self> {
        let (md, v) = Self::table();
        Ok(DcMotor { md, v })
    }

    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, values: &mut Values, _time: f64) -> fmu_export::Result {
        self.write_torque(values);
        Ok(())
    }

    fn update_outputs(
        &mut self,
        values: &mut Values,
        _time: f64,
        _requested: &[u32],
    ) -> fmu_export::Result<bool> {
        // The current limit is tunable: the torque follows it without a step.
        self.write_torque(values);
        Ok(true)
    }

    fn derivatives(&mut self, values: &mut Values, _time: f64) -> fmu_export::Result {
        self.write_derivative(values);
        Ok(())
    }

    /// The same equations over dual numbers: the default directional derivative
    /// differentiates them.
    fn dual_equations(&mut self, x: &mut DualValues, _time: f64) -> fmu_export::Result<bool> {
        self.write_torque(x);
        self.write_derivative(x);
        Ok(true)
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64) -> fmu_export::Result {
        let (i_inf, rate) = self.lag(values);
        let i = values.real(self.v.current);
        values.set_real(self.v.current, i_inf + (i - i_inf) * (-rate * h).exp());
        self.write_torque(values);
        Ok(())
    }

    fn restore(&mut self, _values: &Values, _internal: &[f64]) -> fmu_export::Result {
        Ok(())
    }
}

fmu_export::export_fmu!(DcMotor);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_valid_and_the_step_is_the_exact_solution() {
        let (md, v) = DcMotor::table();
        md.validate().unwrap();
        let mut m = DcMotor::instantiate(&InstantiateContext {
            instance_name: "t".into(),
            guid: md.guid(),
            resource_dir: None,
            interface: fmu_export::Interface::CoSimulation,
        })
        .unwrap();
        let mut values = Values::from_start(&md);
        values.set_real(v.voltage, 1.0);
        m.initialize(&mut values, 0.0).unwrap();
        // Ten 1 ms steps equal one 10 ms step equal the formula (R/L = 100 1/s, i_inf = 1 A).
        let mut fine = values.clone();
        for k in 0..10 {
            m.do_step(&mut fine, k as f64 * 1e-3, 1e-3).unwrap();
        }
        m.do_step(&mut values, 0.0, 1e-2).unwrap();
        let exact = 1.0 - (-1.0f64).exp();
        assert!((values.real(v.current) - exact).abs() < 1e-15);
        assert!((fine.real(v.current) - exact).abs() < 1e-15);
        assert!((values.real(v.torque) - 0.9 * 10.0 * 0.05 * exact).abs() < 1e-15);
    }
}
