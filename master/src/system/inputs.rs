//! Input signals from a CSV file (`flexarm run --input`): a `time` column, then one column per
//! input the system leaves unconnected, set before every communication step (and, under
//! continuous coupling, at every stage of the integrator).
//!
//! Between rows, Real inputs are interpolated linearly and Integer and Boolean inputs hold
//! the last row at or before the time; a time written twice is a jump (the second row holds
//! from that time on); before the first row and after the last the first and last values
//! hold. This is what FMPy's `simulate_fmu(input=...)` does with the same table.

use super::System;
use crate::csv::Table;
use crate::error::Result;
use model_description::{BaseType, Causality};
use std::path::Path;

/// A table of input signals, read and checked, not yet bound to a system's variables.
#[derive(Clone, Debug, PartialEq)]
pub struct InputTable {
    /// Where it was read from (for messages).
    pub source: String,
    /// The column names after `time`: `instance.variable`, or a bare variable name when the
    /// system has one component.
    pub names: Vec<String>,
    /// Non-decreasing, finite.
    pub times: Vec<f64>,
    /// `values[row][column]`, finite.
    pub values: Vec<Vec<f64>>,
}

/// The largest input file read.
const MAX_INPUT_FILE: u64 = 1 << 30;

impl InputTable {
    pub fn read(path: &Path) -> Result<InputTable> {
        let text = crate::archive::read_text(path, "input file", MAX_INPUT_FILE)?;
        Self::parse(&text, &path.display().to_string())
    }

    pub fn parse(text: &str, source: &str) -> Result<InputTable> {
        let table = Table::parse(text, source, "time", "input names")?;
        let header = &table.header;
        let names: Vec<String> = header[1..].iter().map(|n| n.trim().to_string()).collect();
        if names.is_empty() {
            return Err(table.at(1, "no input columns after 'time'").into());
        }
        for (k, n) in names.iter().enumerate() {
            if n.is_empty() || names[..k].contains(n) {
                return Err(table
                    .at(1, format!("column '{n}' is empty or repeated"))
                    .into());
            }
        }
        let (mut times, mut values) = (Vec::new(), Vec::new());
        for (k, fields) in &table.rows {
            let mut row = Vec::with_capacity(fields.len());
            for (name, f) in header.iter().zip(fields) {
                let name = name.trim();
                let x: f64 = f
                    .trim()
                    .parse()
                    .map_err(|_| table.at(*k, format!("{name}: '{f}' is not a number")))?;
                if !x.is_finite() {
                    return Err(table.at(*k, format!("{name}: {x} is not finite")).into());
                }
                row.push(x);
            }
            let t = row.remove(0);
            if times.last().is_some_and(|&last| t < last) {
                return Err(table
                    .at(*k, format!("time {t} is before the row above"))
                    .into());
            }
            times.push(t);
            values.push(row);
        }
        if times.is_empty() {
            return Err(format!("{source}: no rows after the header").into());
        }
        Ok(InputTable {
            source: source.to_string(),
            names,
            times,
            values,
        })
    }

    /// Column `c` at time `t`: linear (`interpolate`) or the last row at or before `t`.
    fn value(&self, c: usize, t: f64, interpolate: bool) -> f64 {
        // The first row after t: rows before it are at or before t.
        let after = self.times.partition_point(|&x| x <= t);
        if after == 0 {
            return self.values[0][c];
        }
        let (t0, v0) = (self.times[after - 1], self.values[after - 1][c]);
        match self.times.get(after) {
            Some(&t1) if interpolate && t1 > t0 => {
                let v1 = self.values[after][c];
                v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            }
            _ => v0,
        }
    }
}

/// An input table bound to the system: per column, the component, value reference and type.
#[derive(Clone, Debug)]
pub(super) struct BoundInputs {
    table: InputTable,
    targets: Vec<(usize, u32, BaseType)>,
}

impl System {
    /// Binds `table`'s columns to the system's unconnected inputs.
    pub(super) fn bind_inputs(&self, table: &InputTable) -> Result<BoundInputs> {
        let mut targets = Vec::with_capacity(table.names.len());
        let lone = (self.components.len() == 1).then(|| self.components[0].name.as_str());
        for name in &table.names {
            let at = |e: String| format!("{}: column '{name}': {e}", table.source);
            // A bare variable name stands for the only component's.
            let full = match lone {
                Some(inst) if self.resolve(name).is_err() => format!("{inst}.{name}"),
                _ => name.clone(),
            };
            let (c, v) = self.resolve(&full).map_err(|e| at(e.to_string()))?;
            if v.causality != Causality::Input {
                return Err(at(format!("'{}' is a {}, not an input", v.name, v.causality)).into());
            }
            let ty = match v.base_type {
                Some(t @ (BaseType::Real | BaseType::Integer | BaseType::Boolean)) => t,
                _ => return Err(at(format!("{} inputs are not supported", v.type_name)).into()),
            };
            if ty != BaseType::Real && self.coupling == super::Coupling::Continuous {
                return Err(at(format!(
                    "a {} input changes only at events, which a table does not make under \
                     continuous coupling: use co-simulation",
                    v.type_name
                ))
                .into());
            }
            let vr = v.value_reference;
            let connected = self.incoming[c]
                .iter()
                .any(|&li| self.links[li].dst_vrs.contains(&vr));
            if connected {
                return Err(at("the input is driven by a connection".into()).into());
            }
            targets.push((c, vr, ty));
        }
        Ok(BoundInputs {
            table: table.clone(),
            targets,
        })
    }

    /// Sets every input of the table to its value at `t`.
    pub(super) fn apply_inputs(&mut self, t: f64) -> Result<()> {
        let Some(inputs) = &self.inputs_bound else {
            return Ok(());
        };
        for (k, &(c, vr, ty)) in inputs.targets.iter().enumerate() {
            let x = inputs.table.value(k, t, ty == BaseType::Real);
            let inst = &mut self.components[c].instance;
            match ty {
                BaseType::Real => inst.set_real(&[vr], &[x])?,
                BaseType::Integer => inst.set_integer(&[vr], &[x.round() as i32])?,
                _ => inst.set_boolean(&[vr], &[i32::from(x != 0.0)])?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::InputTable;

    #[test]
    fn interpolates_jumps_and_holds() {
        let t = InputTable::parse("time,u,k\n0,0,1\n1,2,3\n1,5,4\n3,5,9\n", "t.csv").unwrap();
        assert_eq!(t.names, ["u", "k"]);
        let v = |c, x, lin| t.value(c, x, lin);
        assert_eq!(v(0, -1.0, true), 0.0, "before the first row: the first");
        assert_eq!(v(0, 0.5, true), 1.0, "linear between rows");
        assert_eq!(
            v(0, 1.0, true),
            5.0,
            "a repeated time: the later row from then on"
        );
        assert_eq!(v(0, 9.0, true), 5.0, "after the last row: the last");
        assert_eq!(v(1, 0.5, false), 1.0, "held, not interpolated");
        assert_eq!(v(1, 2.0, false), 4.0);
    }

    #[test]
    fn refuses_bad_tables_with_the_line() {
        for (text, says) in [
            ("", "no header"),
            ("t,u\n0,1\n", "first column must be 'time'"),
            ("time\n0\n", "no input columns"),
            ("time,u,u\n0,1,2\n", "repeated"),
            ("time,u\n0,1\n1\n", "line 3: 1 fields"),
            ("time,u\n0,x\n", "line 2: u: 'x' is not a number"),
            ("time,u\n0,NaN\n", "not finite"),
            ("time,u\n1,0\n0,0\n", "line 3: time 0 is before"),
            ("time,u\n", "no rows"),
        ] {
            let e = InputTable::parse(text, "in.csv").unwrap_err().to_string();
            assert!(e.contains(says), "{text:?}: {e}");
        }
    }
}
