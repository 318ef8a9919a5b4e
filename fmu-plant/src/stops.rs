//! Joint end stops: limits on the joint angles, as state events (docs/model-notes.md, "End
//! stops").
//!
//! - A joint with limits `[lower, upper]` moves freely between them. Arriving at a limit with
//!   its rate into it, it **impacts**: an impulse `e_i Λ` at that joint only changes the rates
//!   by `Δq' = B(q)^-1 e_i Λ`, with `Λ` such that the joint's rate reverses times the
//!   restitution, `θ_i'+ = -r θ_i'-`. The other joint's rate and the modal rates follow from
//!   the same impulse through `B(q)`; joints resting on a stop keep a zero rate.
//! - When the rate after an impact would be below [`REST_RATE`] (always with `r = 0`), the
//!   joint **comes to rest** on the stop: it is held (`θ_i'' = 0`) by a contact torque `λ_i`
//!   from `B q'' = f + e_i λ_i`, while `λ_i` pushes away from the stop; it is released when
//!   `λ_i` changes sign. Resting ends the ever smaller bounces of `r > 0` after finitely many.
//! - Event indicators, two per joint (`lower`, `upper`): a free joint's distances `θ_i - lower`
//!   and `upper - θ_i`; a joint resting on its lower stop `λ_i`, on its upper stop `-λ_i`; a
//!   side without a limit (infinite) the constant 1.

use crate::arm::ArmRhs;
use nalgebra::{DMatrix, DVector};
use ode::events::{crossing, locate, same_time};
use ode::{integrate_with, Rhs, Scratch, Solver};

/// Below this rate [rad/s] after an impact a joint rests on its stop instead of bouncing.
pub const REST_RATE: f64 = 1e-3;

/// A joint within this angle [rad] of a limit is at it (located events stop just past the
/// crossing, to the event time tolerance times the rate).
const AT_LIMIT: f64 = 1e-8;

/// A joint leaving a stop (a bounce, a release) is put this far [rad, relative above 1 rad]
/// inside its range: its indicator starts positive, so that a return within the same step is
/// a sign change for every importer (a start from zero is none).
const INSIDE: f64 = 1e-12;

/// `limit` moved [`INSIDE`] into the range, on the side of `side`.
fn inside(limit: f64, side: Contact) -> f64 {
    let eps = INSIDE * limit.abs().max(1.0);
    if side == Contact::Lower {
        limit + eps
    } else {
        limit - eps
    }
}

/// At most this many end-stop events at one instant (a joint that cannot settle).
const MAX_EVENTS_AT_ONCE: usize = 100;

/// One joint's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStop {
    pub lower: f64,
    pub upper: f64,
    pub restitution: f64,
}

impl JointStop {
    /// No limits: the papers' arms.
    pub const NONE: JointStop = JointStop {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        restitution: 0.5,
    };
}

/// Where a joint stands with respect to its stops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Contact {
    #[default]
    Free,
    /// Resting on its lower stop.
    Lower,
    /// Resting on its upper stop.
    Upper,
}

impl Contact {
    /// As a number, for the FMU state.
    pub fn code(self) -> f64 {
        match self {
            Contact::Free => 0.0,
            Contact::Lower => -1.0,
            Contact::Upper => 1.0,
        }
    }

    pub fn from_code(x: f64) -> Option<Contact> {
        match x {
            0.0 => Some(Contact::Free),
            -1.0 => Some(Contact::Lower),
            1.0 => Some(Contact::Upper),
            _ => None,
        }
    }
}

/// The stops of every joint and where each joint stands.
#[derive(Clone, Debug, Default)]
pub struct Stops {
    pub limits: Vec<JointStop>,
    pub contact: Vec<Contact>,
}

impl Stops {
    /// Checked limits: `lower < upper`, not NaN, restitution in `[0, 1]`; every joint free.
    pub fn new(limits: Vec<JointStop>) -> Result<Stops, String> {
        for (k, s) in limits.iter().enumerate() {
            let i = k + 1;
            // Also refuses NaN.
            if s.lower.partial_cmp(&s.upper) != Some(std::cmp::Ordering::Less) {
                return Err(format!(
                    "joint[{i}].limit.lower ({}) must be below joint[{i}].limit.upper ({})",
                    s.lower, s.upper
                ));
            }
            if !(0.0..=1.0).contains(&s.restitution) {
                return Err(format!(
                    "joint[{i}].limit.restitution must be in [0, 1], got {}",
                    s.restitution
                ));
            }
        }
        let contact = vec![Contact::Free; limits.len()];
        Ok(Stops { limits, contact })
    }

    /// Whether any joint has a finite limit (else the arm runs exactly as without stops).
    pub fn active(&self) -> bool {
        self.limits
            .iter()
            .any(|s| s.lower.is_finite() || s.upper.is_finite())
    }

    /// The joint angles `q` lie within their limits.
    pub fn check_inside(&self, q: &[f64]) -> Result<(), String> {
        for (k, (s, x)) in self.limits.iter().zip(q).enumerate() {
            if *x < s.lower - AT_LIMIT || *x > s.upper + AT_LIMIT {
                return Err(format!(
                    "joint[{}].angle = {x} is outside its limits [{}, {}]",
                    k + 1,
                    s.lower,
                    s.upper
                ));
            }
        }
        Ok(())
    }

    fn held(&self) -> Vec<usize> {
        (0..self.contact.len())
            .filter(|i| self.contact[*i] != Contact::Free)
            .collect()
    }

    /// `(state, stop)`: the contact code of each joint, for the FMU state.
    pub fn codes(&self) -> Vec<f64> {
        self.contact.iter().map(|c| c.code()).collect()
    }
}

/// `B(q)^-1 e_k` for each `k` of `joints`, with the factors the last evaluation left.
fn unit_responses(rhs: &ArmRhs, joints: &[usize]) -> Vec<DVector<f64>> {
    let n = rhs.arm.ndof();
    joints
        .iter()
        .map(|&k| {
            let mut e = DVector::zeros(n);
            e[k] = 1.0;
            rhs.arm.solve_factored(&*rhs.ws, e.as_mut_slice());
            e
        })
        .collect()
}

/// Solves the small system `W x = d`, `W[a][b] = cols[b][rows[a]]` (the joints' responses to
/// each other's unit impulses or torques: positive definite, a block of B's inverse).
fn solve_block(cols: &[DVector<f64>], rows: &[usize], d: &[f64]) -> Result<Vec<f64>, String> {
    let m = rows.len();
    let w = DMatrix::from_fn(m, m, |a, b| cols[b][rows[a]]);
    let d = DVector::from_column_slice(d);
    w.lu()
        .solve(&d)
        .map(|x| x.iter().copied().collect())
        .ok_or_else(|| "the joints' responses to their stops are singular".to_string())
}

/// The arm's right-hand side with the joints resting on a stop held there.
pub struct StopRhs<'r, 'a> {
    pub rhs: &'r mut ArmRhs<'a>,
    pub stops: &'r Stops,
    /// The contact torques of the last evaluation (zero for free joints).
    pub lambda: Vec<f64>,
}

impl<'r, 'a> StopRhs<'r, 'a> {
    pub fn new(rhs: &'r mut ArmRhs<'a>, stops: &'r Stops) -> Self {
        let lambda = vec![0.0; stops.limits.len()];
        StopRhs { rhs, stops, lambda }
    }

    /// The event indicators at `(t, y)` into `out` (two per joint: lower, upper).
    pub fn indicators(&mut self, t: f64, y: &DVector<f64>, out: &mut [f64]) -> Result<(), String> {
        if self.stops.contact.iter().any(|c| *c != Contact::Free) {
            let mut dy = DVector::zeros(y.len());
            self.eval(t, y, &mut dy)?;
        }
        for (i, (s, c)) in self
            .stops
            .limits
            .iter()
            .zip(&self.stops.contact)
            .enumerate()
        {
            let q = y[i];
            let side = |limit: f64, distance: f64| if limit.is_finite() { distance } else { 1.0 };
            (out[2 * i], out[2 * i + 1]) = match c {
                Contact::Free => (side(s.lower, q - s.lower), side(s.upper, s.upper - q)),
                Contact::Lower => (self.lambda[i], side(s.upper, s.upper - q)),
                Contact::Upper => (side(s.lower, q - s.lower), -self.lambda[i]),
            };
        }
        Ok(())
    }

    fn indicator_vec(&mut self, t: f64, y: &DVector<f64>) -> Result<Vec<f64>, String> {
        let mut z = vec![0.0; 2 * self.stops.limits.len()];
        self.indicators(t, y, &mut z)?;
        Ok(z)
    }
}

impl Rhs for StopRhs<'_, '_> {
    type Error = String;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        self.rhs.eval(t, y, dy)?;
        self.lambda.fill(0.0);
        let held = self.stops.held();
        if held.is_empty() {
            return Ok(());
        }
        // q'' = x + Y λ with (Y λ)_H = -x_H: the held joints do not accelerate.
        let n = self.rhs.arm.ndof();
        let cols = unit_responses(self.rhs, &held);
        let d: Vec<f64> = held.iter().map(|&j| -dy[n + j]).collect();
        let lambda = solve_block(&cols, &held, &d).map_err(|e| format!("at t = {t}: {e}"))?;
        for (col, l) in cols.iter().zip(&lambda) {
            for k in 0..n {
                dy[n + k] += col[k] * l;
            }
        }
        for (&j, l) in held.iter().zip(&lambda) {
            (dy[j], dy[n + j]) = (0.0, 0.0);
            self.lambda[j] = *l;
        }
        Ok(())
    }
}

/// What happens at an end-stop event at `(t, y)`: releases of resting joints whose contact
/// torque changed sign, impacts of free joints at a limit moving into it (the rates in `y`
/// change), rests. Returns whether anything changed.
pub fn handle_event(
    stops: &mut Stops,
    rhs: &mut ArmRhs,
    t: f64,
    y: &mut DVector<f64>,
) -> Result<bool, String> {
    let n = rhs.arm.ndof();
    let mut changed = false;
    // Releases.
    let lambda = {
        let mut s = StopRhs::new(rhs, stops);
        s.eval(t, y, &mut DVector::zeros(y.len()))?;
        s.lambda
    };
    for (i, (c, l)) in stops.contact.iter_mut().zip(&lambda).enumerate() {
        let release = (*c == Contact::Lower && *l < 0.0) || (*c == Contact::Upper && *l > 0.0);
        if release {
            let s = stops.limits[i];
            y[i] = inside(
                if *c == Contact::Lower {
                    s.lower
                } else {
                    s.upper
                },
                *c,
            );
            *c = Contact::Free;
            changed = true;
        }
    }
    // Impacts (and free joints arriving at a limit slowly: rest candidates).
    let mut hit: Vec<(usize, f64, Contact)> = Vec::new(); // (joint, rate after, side)
    for (i, s) in stops.limits.iter().enumerate() {
        if stops.contact[i] != Contact::Free {
            continue;
        }
        let (q, v) = (y[i], y[n + i]);
        let at =
            |limit: f64| limit.is_finite() && (q - limit).abs() <= AT_LIMIT * limit.abs().max(1.0);
        let side = if at(s.lower) && v <= REST_RATE {
            Contact::Lower
        } else if at(s.upper) && v >= -REST_RATE {
            Contact::Upper
        } else {
            continue;
        };
        let inward = if side == Contact::Lower {
            v < 0.0
        } else {
            v > 0.0
        };
        let after = if inward { -s.restitution * v } else { v };
        // Too slow to bounce: to rest on the stop.
        let after = if after.abs() < REST_RATE { 0.0 } else { after };
        if inward || after == 0.0 {
            hit.push((i, after, side));
        }
    }
    if hit.is_empty() {
        return Ok(changed);
    }
    // One impulse for all: the hitting joints get their rates after, resting ones keep zero.
    let mut rows: Vec<usize> = hit.iter().map(|h| h.0).collect();
    let mut target: Vec<f64> = hit.iter().map(|h| h.1).collect();
    for j in stops.held() {
        rows.push(j);
        target.push(0.0);
    }
    rhs.eval(t, y, &mut DVector::zeros(y.len()))?; // factors B at q
    let cols = unit_responses(rhs, &rows);
    let d: Vec<f64> = rows
        .iter()
        .zip(&target)
        .map(|(&j, v)| v - y[n + j])
        .collect();
    let impulse = solve_block(&cols, &rows, &d).map_err(|e| format!("at t = {t}: {e}"))?;
    for (col, p) in cols.iter().zip(&impulse) {
        for k in 0..n {
            y[n + k] += col[k] * p;
        }
    }
    for (&j, v) in rows.iter().zip(&target) {
        y[n + j] = *v; // exactly, not up to the solve's rounding
    }
    // Back at the stop (the event was located a rounding past it): exactly on it to rest,
    // just inside to bounce.
    for &(i, after, side) in &hit {
        let s = stops.limits[i];
        let limit = if side == Contact::Lower {
            s.lower
        } else {
            s.upper
        };
        y[i] = if after == 0.0 {
            limit
        } else {
            inside(limit, side)
        };
    }
    changed = true;
    // Rests: on the stop exactly, held while the contact torque pushes away from it.
    let resting: Vec<(usize, Contact)> = hit
        .iter()
        .filter(|h| h.1 == 0.0)
        .map(|h| (h.0, h.2))
        .collect();
    for &(i, side) in &resting {
        stops.contact[i] = side;
    }
    if !resting.is_empty() {
        let lambda = {
            let mut s = StopRhs::new(rhs, stops);
            s.eval(t, y, &mut DVector::zeros(y.len()))?;
            s.lambda
        };
        for &(i, side) in &resting {
            let holds = if side == Contact::Lower {
                lambda[i] >= 0.0
            } else {
                lambda[i] <= 0.0
            };
            if !holds {
                stops.contact[i] = Contact::Free;
                y[i] = inside(y[i], side);
            }
        }
    }
    Ok(changed)
}

/// A Co-Simulation step `[t, t + h]` with end stops: pieces of the solver's step, each
/// checked for sign changes of the indicators; a crossing is located inside its piece
/// ([`ode::events::locate`]), handled, and the integration restarted there.
pub fn step(
    stops: &mut Stops,
    rhs: &mut ArmRhs,
    y: &mut DVector<f64>,
    (t, h): (f64, f64),
    solver: &Solver,
    scratch: &mut Scratch,
) -> Result<(), String> {
    let end = t + h;
    let piece = h / ode::substeps(h, solver.max_step);
    let mut tc = t;
    let mut z0 = StopRhs::new(rhs, stops).indicator_vec(tc, y)?;
    if z0.iter().any(|z| *z < 0.0) {
        // The inputs changed since the last step: a resting joint now pulled away from its
        // stop is released before the step.
        handle_event(stops, rhs, tc, y)?;
        z0 = StopRhs::new(rhs, stops).indicator_vec(tc, y)?;
    }
    let mut at_once = (t, 0usize);
    while tc < end {
        let last = end - tc <= piece * (1.0 + 1e-9);
        let t1 = if last { end } else { tc + piece };
        let y0 = y.clone();
        let mut s = StopRhs::new(rhs, stops);
        integrate_with(&mut s, y, tc, t1 - tc, solver, scratch).map_err(|e| e.to_string())?;
        let z1 = s.indicator_vec(t1, y)?;
        if !crossing(&z0, &z1) {
            (tc, z0) = (t1, z1);
            continue;
        }
        let t0 = tc;
        let (te, ye, _) = locate((t0, &z0), (t1, y.clone(), z1), |tm| {
            let mut ym = y0.clone();
            integrate_with(&mut s, &mut ym, t0, tm - t0, solver, scratch)
                .map_err(|e| e.to_string())?;
            let z = s.indicator_vec(tm, &ym)?;
            Ok::<_, String>((ym, z))
        })?;
        (*y, tc) = (ye, te);
        handle_event(stops, rhs, tc, y)?;
        at_once = if same_time(at_once.0, tc) {
            (at_once.0, at_once.1 + 1)
        } else {
            (tc, 1)
        };
        if at_once.1 > MAX_EVENTS_AT_ONCE {
            return Err(format!(
                "at t = {tc}: more than {MAX_EVENTS_AT_ONCE} end-stop events at one instant"
            ));
        }
        z0 = StopRhs::new(rhs, stops).indicator_vec(tc, y)?;
    }
    Ok(())
}
