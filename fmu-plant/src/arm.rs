//! The planar N-link arm: kinematics, inertia matrix `B(q)`, velocity terms `h(q, q')`,
//! elastic and damping forces, energies. The physics of the model reads here, in one place;
//! `docs/model-notes.md` derives it.
//!
//! Generalised coordinates `q = (theta_1..theta_N, delta_1.., ..delta_N..)`. Frame i sits at
//! joint i with its x axis tangent to link i at the base; a point at abscissa x of link i is at
//! `(x, w_i(x))` in frame i. Frame i+1 is rotated from frame i by `theta_{i+1} + w_i'(L_i)`
//! exactly (no small-angle linearisation), so every absolute frame angle is *linear* in q.
//! Equations of motion by Kane's method (equivalent to Lagrange for this holonomic system):
//! `B = sum int J' J dm` and `h = sum int J' (J' q')_dot dm` over all mass, with the integrals
//! over each link reduced to its precomputed modal integrals.

use crate::dense::{dot, dot_c, ldlt_in_place, ldlt_solve};
use crate::math::{cos, sin};
use crate::modes::{link_modes, LinkModes, TipLoad};
use crate::scalar::Real;
use crate::shape::{for_support, Dynamic, LinkVisitor, Shape, Support, TwoLinks};
use fmu_export::derivatives::Dual64;
use nalgebra::{DMatrix, DVector};

mod foreshortening;
use foreshortening::Foreshortening;

/// Which boundary conditions the assumed modes of a flexible link satisfy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeShapes {
    /// Clamped base, free tip (Khorrami & Zheng Eq. 19).
    ClampedFree,
    /// Clamped base, tip loaded by everything distal as lumped mass and rotary inertia
    /// (De Luca & Siciliano).
    ClampedMass,
}

/// Physical description of one link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkParams {
    pub length: f64,
    pub mass_per_length: f64,
    /// Flexural rigidity; unused for a rigid link.
    pub ei: f64,
    /// Number of assumed modes; 0 makes the link rigid.
    pub modes: usize,
    pub shapes: ModeShapes,
    /// Modal damping `D_jj = factor * sqrt(K_jj)`.
    pub damping_factor: f64,
    /// The foreshortening term that stiffens the link as it spins (docs/model-notes.md,
    /// "Geometric stiffening"); `false` is the papers' model.
    pub geometric_stiffening: bool,
}

/// A lumped body: mass and rotary inertia about its own axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub inertia: f64,
}

/// Everything that defines an arm. `hubs[i]` sits at joint i (its rotor turns with link i);
/// the payload sits at the tip of the last link and turns with the tip's tangent.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmParams {
    pub links: Vec<LinkParams>,
    pub hubs: Vec<Body>,
    pub payload: Body,
    /// Gravitational acceleration in the base frame [m/s2]; zero (the papers' horizontal
    /// arms) skips every gravity term.
    pub gravity: [f64; 2],
}

impl ArmParams {
    /// The same arm with every link rigid: the O(1) model of a model-based controller's
    /// nominal arm (Khorrami & Zheng's inner loop and outer-loop design).
    pub fn rigid(&self) -> ArmParams {
        let mut p = self.clone();
        p.links.iter_mut().for_each(|l| l.modes = 0);
        p
    }
}

/// One link with its precomputed modal data.
#[derive(Clone, Debug)]
pub struct Link {
    pub params: LinkParams,
    pub mass: f64,
    /// `int rho x dx`, `int rho x^2 dx`
    s1: f64,
    s2: f64,
    /// Index of this link's first modal coordinate in q.
    pub offset: usize,
    pub modes: Option<LinkModes>,
    /// `diag(factor sqrt(K_jj))`
    damping: DVector<f64>,
    /// `EI phi_j''(0)`: the root bending moment per unit modal coordinate.
    root_moment: DVector<f64>,
    /// The constant coefficients of the link's modal rows, with what its tip carries.
    modal_rows: Option<ModalRows>,
}

/// A flexible link's modal rows' coefficients that depend on the model only, computed once
/// (`Arm::new`) in the order `add_modal_rows` evaluated them on every call before, so the
/// same bits: with `tm`, `ip` the mass and rotor inertia at the tip,
/// `block[k * mu + j] = M_kj + tm phi_j phi_k + ip phi'_j phi'_k` (k <= j), `x1[j] = c_j +
/// tm phi_j` and `x2[j] = v_j + tm L phi_j + ip phi'_j` (the coupling to `jo1` and `a`).
#[derive(Clone, Debug)]
struct ModalRows {
    block: Vec<f64>,
    x1: Vec<f64>,
    x2: Vec<f64>,
}

impl ModalRows {
    fn of(md: &LinkModes, l: f64, (tm, ip): (f64, f64)) -> ModalRows {
        let mu = md.c.len();
        let (mm, c, v) = (md.mass.as_slice(), md.c.as_slice(), md.v.as_slice());
        let (phi, dphi) = (md.tip.as_slice(), md.tip_slope.as_slice());
        let mut block = vec![0.0; mu * mu];
        for j in 0..mu {
            for k in 0..=j {
                block[k * mu + j] = mm[k * mu + j] + tm * phi[j] * phi[k] + ip * dphi[j] * dphi[k];
            }
        }
        ModalRows {
            block,
            x1: (0..mu).map(|j| c[j] + tm * phi[j]).collect(),
            x2: (0..mu)
                .map(|j| v[j] + tm * l * phi[j] + ip * dphi[j])
                .collect(),
        }
    }
}

impl Link {
    pub fn mode_count(&self) -> usize {
        self.params.modes
    }
}

/// The arm: immutable model data (the `Model` of Model/Data).
#[derive(Clone, Debug)]
pub struct Arm {
    pub links: Vec<Link>,
    pub hubs: Vec<Body>,
    pub payload: Body,
    /// Gravity in the base frame, `None` when it is zero.
    gravity: Option<[f64; 2]>,
    ndof: usize,
    /// `(offset, modes)` of every link, and whether the layout is one of the papers' (then
    /// the right-hand side runs a copy of its code with the sizes constant).
    layout: Vec<(usize, usize)>,
    kernel: Kernel,
    /// With geometric stiffening on any link: the quadrature its equations run on instead
    /// (`foreshortening.rs`).
    foreshortening: Option<Foreshortening>,
}

/// Which instantiation of the right-hand side's code an arm runs ([`crate::shape`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kernel {
    /// Two links with two modes each (De Luca & Siciliano).
    TwoTwo,
    /// A rigid link then one with two modes (Khorrami & Zheng).
    ZeroTwo,
    /// Two rigid links (the inner loop's nominal arm).
    ZeroZero,
    /// Khorrami & Zheng's arm with four forearm modes (examples/arms/KhorramiZhengArm4.json,
    /// what its clamped-free modes need for 1 % against finite elements).
    ZeroFour,
    /// Any other layout: the sizes read from `layout`.
    Any,
}

/// Runs `$body` with `$s` bound to the arm's [`Shape`]: a constant one for the papers'
/// layouts, else the arm's own (one source of code, instantiated per layout).
macro_rules! with_shape {
    ($arm:expr, $s:ident => $body:expr) => {
        with_shape!(@kernels $arm, $s => $body;
            TwoTwo = (2, 2), ZeroTwo = (0, 2), ZeroZero = (0, 0), ZeroFour = (0, 4))
    };
    (@kernels $arm:expr, $s:ident => $body:expr; $($k:ident = ($a:literal, $b:literal)),*) => {
        match $arm.kernel {
            $(Kernel::$k => {
                let $s = TwoLinks::<$a, $b>;
                $body
            })*
            Kernel::Any => {
                let $s = Dynamic {
                    n: $arm.ndof,
                    links: &$arm.layout,
                };
                $body
            }
        }
    };
}

/// Each evaluation of the arm, dispatched to the copy of its shape-generic implementation
/// (`<name>_in`) for the arm's layout ([`with_shape!`]), after saying what it fills in the
/// workspace (`Workspace::everything`). Written once here so that no signature is repeated.
macro_rules! entry_points {
    ($(
        $(#[$doc:meta])*
        $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?
            = $inner:ident $(, fills $ws:ident: $all:expr)?;
    )*) => {$(
        $(#[$doc])*
        $vis fn $name<T: Real>(&self, $($arg: $ty),*) $(-> $ret)? {
            $($ws.everything = $all;)?
            with_shape!(self, s => self.$inner(s, $($arg),*))
        }
    )*};
}

impl Arm {
    entry_points! {
        /// `B(q)` and `h(q, q')` into `ws.b`, `ws.h`, and the last tip's Jacobian. With gravity,
        /// `h` includes the gravity forces `dV/dq` (`V` the gravitational potential); with
        /// geometric stiffening, the force of the curvature's second-order strain energy too
        /// (`foreshortening.rs`).
        ///
        /// Each link's mass (distributed, its tip mass, its hub's rotor, the payload) moves with
        /// the link's frame: its contribution is `G' M_i G` with `G` the three Jacobian rows of
        /// the frame (origin tangential and normal, angle) and `M_i` a 3x3 inertia of the link in
        /// its frame, plus the link's own modal rows, which enter as unit vectors (a block and a
        /// cross term). One pass over B per link instead of a dozen rank-one updates; plain slice
        /// loops, because nalgebra's dynamically sized operations cost more than the arithmetic
        /// on vectors of 4-24 entries (docs/performance.md).
        ///
        /// The papers' arms run a copy of the code with every size a constant, which the
        /// compiler unrolls (crate::shape); every other arm runs the same code with the sizes
        /// read from its layout.
        pub fn mass_and_bias(q: &[T], qd: &[T], ws: &mut Workspace<T>)
            = mass_and_bias_in, fills ws: true;

        fn elastic_into(q: &[T], qd: &[T], out: &mut [T]) = elastic_in;
        /// Solves `B q'' = [u; 0] - h - [0; K delta + D delta']` into `out` (`L D L'`: B is
        /// symmetric positive definite but poorly conditioned, so no explicit inverse), allocating
        /// nothing.
        pub fn accelerations(q: &[T], qd: &[T], u: &[T], ws: &mut Workspace<T>, out: &mut [T])
            -> Result<(), String> = accelerations_in, fills ws: true;
        /// The torque of [`Arm::inversion`] alone, into `u` (one entry per joint), allocating
        /// nothing: `u = B_tt a + h_t - B_td y` with `B_dd y = h_d + K delta + D delta' + B_td' a`
        /// (the same law with one solve instead of the Schur complement). In any scalar; it leaves
        /// the factors of `B_dd` in `ws` for [`Arm::schur_factored`], and of B only the lower
        /// triangle (as a step does: `ws.b`'s upper triangle and the tip's Jacobian are stale).
        pub fn inversion_torque(q: &[T], qd: &[T], a: &[T], ws: &mut Workspace<T>, u: &mut [T])
            -> Result<(), String> = inversion_torque_in, fills ws: false;
        /// The first-order right-hand side `y' = (q', q'')` at `y = (q, q')` under the joint
        /// torques `u` less joint `friction` (none when empty), in any scalar: what every
        /// integration of the arm evaluates ([`ArmRhs`]) and what its exact derivatives
        /// differentiate.
        pub fn first_order(y: &[T], u: &[T], friction: &[JointFriction], ws: &mut Workspace<T>,
            dy: &mut [T]) -> Result<(), String> = first_order_in, fills ws: true;
        /// [`Arm::first_order`] as an integration step evaluates it: the same `dy` (the same
        /// bits), with `ws.b` and the tip's Jacobian left stale (nothing in a step reads them;
        /// filling them was 10 % of an evaluation).
        pub fn step_derivative(y: &[T], u: &[T], friction: &[JointFriction], ws: &mut Workspace<T>,
            dy: &mut [T]) -> Result<(), String> = first_order_in, fills ws: false;
    }
}

/// Kinematic quantities of the last link's tip: its Jacobian and velocity-product
/// acceleration in frame N, and the tip slope angle.
#[derive(Clone, Debug)]
struct TipJacobian<T: Real> {
    j0: DVector<T>,
    j1: DVector<T>,
    a0: T,
    a1: T,
    slope: T,
    /// Gravity in frame N (zero without gravity): an accelerometer reads `a - g`.
    g: (T, T),
}

/// Mutable buffers for one evaluation (the `Data` of Model/Data), in the scalar `T` of the
/// evaluation (`f64`; dual numbers for derivatives).
#[derive(Clone, Debug)]
pub struct Workspace<T: Real = f64> {
    pub b: DMatrix<T>,
    pub h: DVector<T>,
    tip: TipJacobian<T>,
    // Scratch for mass_and_bias and accelerations, so that an evaluation allocates nothing.
    a: DVector<T>,
    jo0: DVector<T>,
    jo1: DVector<T>,
    mdel: DVector<T>,
    /// `L D L'` factors of B (lower triangle), overwritten on each solve.
    l: DMatrix<T>,
    /// Scratch for the inversion's right-hand side.
    z: DVector<T>,
    /// The joint torques less friction.
    torque: Vec<T>,
    /// Scratch of the stiffened arm's quadrature (empty without stiffening).
    local: Vec<T>,
    /// Whether an evaluation fills everything (B whole, the tip's Jacobian) or only what an
    /// integration step reads (h and the factors, B factored where it stood: `b` is then
    /// stale).
    everything: bool,
}

impl Workspace {
    pub fn new(arm: &Arm) -> Self {
        Workspace::of(arm)
    }
}

impl<T: Real> Workspace<T> {
    /// A workspace of any scalar.
    pub fn of(arm: &Arm) -> Self {
        let n = arm.ndof();
        let mu = arm.links.iter().map(Link::mode_count).max().unwrap_or(0);
        let zero = T::from_f64(0.0);
        let z = || DVector::from_element(n, zero);
        Workspace {
            b: DMatrix::from_element(n, n, zero),
            h: z(),
            tip: TipJacobian {
                j0: z(),
                j1: z(),
                a0: zero,
                a1: zero,
                slope: zero,
                g: (zero, zero),
            },
            a: z(),
            jo0: z(),
            jo1: z(),
            mdel: DVector::from_element(mu, zero),
            l: DMatrix::from_element(n, n, zero),
            z: z(),
            torque: vec![zero; arm.joints()],
            local: vec![zero; arm.foreshortening.as_ref().map_or(0, |f| f.scratch(n))],
            everything: true,
        }
    }
}

/// Everything an output needs at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Kinematics {
    /// Tip of each link in the base frame.
    pub tips: Vec<(f64, f64)>,
    /// `w_i(L_i)` and its rate, per link (0 for rigid links).
    pub deflection: Vec<(f64, f64)>,
}

fn check_positive(name: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} must be finite and > 0, got {x}"))
    }
}

fn check_non_negative(name: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(format!("{name} must be finite and >= 0, got {x}"))
    }
}

/// What the tip of link `i` carries: the next hub's mass (its rotor turns with the next link),
/// or, at the `last` link, the payload's mass and rotary inertia. Inlined into the walk with
/// `i` and `last` constants, the rotor inertia of an inner link is a literal zero there.
#[inline(always)]
fn tip_load(hubs: &[Body], payload: Body, i: usize, last: usize) -> (f64, f64) {
    if i == last {
        (payload.mass, payload.inertia)
    } else {
        (hubs[i + 1].mass, 0.0)
    }
}

/// Mass and rotary inertia about joint `i+1` of everything distal to link `i` with the
/// distal links straight and rigid: the clamped-mass tip load of link i.
fn distal_load(p: &ArmParams, i: usize) -> TipLoad {
    let mut mass = 0.0;
    let mut inertia = 0.0;
    let mut d = 0.0; // distance from joint i+1 along the straightened chain
    for k in i + 1..p.links.len() {
        let hub = p.hubs[k];
        mass += hub.mass;
        inertia += hub.inertia + hub.mass * d * d;
        let l = &p.links[k];
        let m = l.mass_per_length * l.length;
        mass += m;
        inertia +=
            l.mass_per_length * (d * d * l.length + d * l.length.powi(2) + l.length.powi(3) / 3.0);
        d += l.length;
    }
    mass += p.payload.mass;
    inertia += p.payload.inertia + p.payload.mass * d * d;
    TipLoad { mass, inertia }
}

impl Arm {
    /// Validates the parameters, solves each flexible link's frequency equation and
    /// precomputes its modal integrals.
    pub fn new(p: &ArmParams) -> Result<Arm, String> {
        let n = p.links.len();
        if n == 0 {
            return Err("an arm needs at least one link".into());
        }
        if p.hubs.len() != n {
            return Err(format!("{n} links need {n} hubs, got {}", p.hubs.len()));
        }
        for (i, h) in p.hubs.iter().enumerate() {
            check_non_negative(&format!("hub[{}].mass", i + 1), h.mass)?;
            check_non_negative(&format!("hub[{}].inertia", i + 1), h.inertia)?;
        }
        check_non_negative("payload.mass", p.payload.mass)?;
        check_non_negative("payload.inertia", p.payload.inertia)?;
        if !p.gravity.iter().all(|g| g.is_finite()) {
            return Err(format!("gravity must be finite, got {:?}", p.gravity));
        }
        // Every parameter is checked before any is used: a link's modes depend on the links
        // distal to it.
        for (i, lp) in p.links.iter().enumerate() {
            let name = |f: &str| format!("link[{}].{f}", i + 1);
            check_positive(&name("length"), lp.length)?;
            check_positive(&name("massPerLength"), lp.mass_per_length)?;
            check_positive(
                &name("mass (massPerLength * length)"),
                lp.mass_per_length * lp.length,
            )?;
            if lp.modes > 0 {
                check_positive(&name("EI"), lp.ei)?;
                check_non_negative(&name("dampingFactor"), lp.damping_factor)?;
            }
        }
        let mut links = Vec::with_capacity(n);
        let mut offset = n;
        for (i, lp) in p.links.iter().enumerate() {
            let modes = if lp.modes > 0 {
                let tip = match lp.shapes {
                    ModeShapes::ClampedFree => TipLoad {
                        mass: 0.0,
                        inertia: 0.0,
                    },
                    ModeShapes::ClampedMass => distal_load(p, i),
                };
                let m = link_modes(lp.modes, lp.length, lp.mass_per_length, lp.ei, tip)
                    .map_err(|e| format!("link[{}]: {e}", i + 1))?;
                Some(m)
            } else {
                None
            };
            let damping = match &modes {
                Some(m) => m
                    .stiffness
                    .diagonal()
                    .map(|k| lp.damping_factor * k.max(0.0).sqrt()),
                None => DVector::zeros(0),
            };
            let rho = lp.mass_per_length;
            let root_moment = match &modes {
                Some(m) => {
                    DVector::from_iterator(lp.modes, m.shapes.iter().map(|s| lp.ei * s.eval(0.0).2))
                }
                None => DVector::zeros(0),
            };
            let modal_rows = modes
                .as_ref()
                .map(|m| ModalRows::of(m, lp.length, tip_load(&p.hubs, p.payload, i, n - 1)));
            links.push(Link {
                modal_rows,
                params: lp.clone(),
                mass: rho * lp.length,
                s1: rho * lp.length.powi(2) / 2.0,
                s2: rho * lp.length.powi(3) / 3.0,
                offset,
                modes,
                damping,
                root_moment,
            });
            offset += lp.modes;
        }
        let layout: Vec<(usize, usize)> =
            links.iter().map(|l| (l.offset, l.mode_count())).collect();
        let modes: Vec<usize> = layout.iter().map(|l| l.1).collect();
        let kernel = match modes.as_slice() {
            [2, 2] => Kernel::TwoTwo,
            [0, 2] => Kernel::ZeroTwo,
            [0, 0] => Kernel::ZeroZero,
            [0, 4] => Kernel::ZeroFour,
            _ => Kernel::Any,
        };
        let mut arm = Arm {
            links,
            hubs: p.hubs.clone(),
            payload: p.payload,
            gravity: (p.gravity != [0.0, 0.0]).then_some(p.gravity),
            ndof: offset,
            layout,
            kernel,
            foreshortening: None,
        };
        let stiffened: Vec<bool> = p
            .links
            .iter()
            .map(|l| l.geometric_stiffening && l.modes > 0)
            .collect();
        if stiffened.contains(&true) {
            arm.foreshortening = Some(Foreshortening::new(&arm, &stiffened));
        }
        Ok(arm)
    }

    /// The same arm with its equations evaluated by the stiffened arm's quadrature, no link
    /// foreshortening (for the test that it is the closed form's model).
    #[cfg(test)]
    pub(crate) fn with_quadrature(&self) -> Arm {
        let none = vec![false; self.links.len()];
        Arm {
            foreshortening: Some(Foreshortening::new(self, &none)),
            ..self.clone()
        }
    }

    /// The same arm running the right-hand side's code with its sizes read from the layout,
    /// whatever the layout (for the test that the constant instantiations agree with it).
    #[cfg(test)]
    pub(crate) fn with_dynamic_shape(&self) -> Arm {
        Arm {
            kernel: Kernel::Any,
            ..self.clone()
        }
    }

    /// Whether this arm's right-hand side runs a copy with the sizes constant.
    #[cfg(test)]
    pub(crate) fn has_constant_shape(&self) -> bool {
        self.kernel != Kernel::Any
    }

    /// Number of generalised coordinates, `N + M`.
    pub fn ndof(&self) -> usize {
        self.ndof
    }

    pub fn joints(&self) -> usize {
        self.links.len()
    }

    /// Natural frequencies \[Hz\] of every link's modes, link by link.
    pub fn frequencies(&self) -> Vec<Vec<f64>> {
        self.links
            .iter()
            .map(|l| {
                l.modes
                    .as_ref()
                    .map(|m| m.shapes.iter().map(|s| s.frequency).collect())
                    .unwrap_or_default()
            })
            .collect()
    }

    fn mass_and_bias_in<T: Real, S: Shape>(&self, s: S, q: &[T], qd: &[T], ws: &mut Workspace<T>) {
        if let Some(fs) = &self.foreshortening {
            fs.mass_and_bias(self, q, qd, ws);
            return;
        }
        let n = s.n();
        let (q, qd) = (&q[..n], &qd[..n]);
        let Workspace {
            b,
            h,
            tip,
            a,
            jo0,
            jo1,
            mdel,
            everything,
            ..
        } = ws;
        let everything = *everything;
        // Sliced to the size, so that the compiler sees every index in range.
        let f = Frame {
            b: &mut b.as_mut_slice()[..n * n], // column-major; the lower triangle until the end
            h: &mut h.as_mut_slice()[..n],
            a: &mut a.as_mut_slice()[..n],
            jo0: &mut jo0.as_mut_slice()[..n],
            jo1: &mut jo1.as_mut_slice()[..n],
            n,
            al0: T::from_f64(0.0),
            al1: T::from_f64(0.0),
        };
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        f.b.fill(zero);
        f.h.fill(zero);
        // a: gradient of the current frame's absolute angle with respect to q (constant).
        f.a.fill(zero);
        f.a[0] = one;
        // Jacobian rows of the frame origin, and its velocity-product acceleration, both
        // expressed in the current frame.
        f.jo0.fill(zero);
        f.jo1.fill(zero);
        let mut walk = Walk {
            arm: self,
            s,
            f,
            tip,
            mdel: mdel.as_mut_slice(),
            q,
            qd,
            everything,
        };
        s.each_link(&mut walk);
        if !everything {
            return;
        }
        // B is symmetric: mirror the lower triangle.
        let b = walk.f.b;
        for c in 0..n {
            for r in c + 1..n {
                b[r * n + c] = b[c * n + r];
            }
        }
    }

    /// Elastic plus damping generalised forces `[0; K delta + D delta']`.
    pub fn elastic_forces(&self, q: &DVector<f64>, qd: &DVector<f64>, out: &mut DVector<f64>) {
        self.elastic_into(q.as_slice(), qd.as_slice(), out.as_mut_slice());
    }

    fn elastic_in<T: Real, S: Shape>(&self, s: S, q: &[T], qd: &[T], out: &mut [T]) {
        let out = &mut out[..s.n()];
        out.fill(T::from_f64(0.0));
        s.each_link(&mut Elastic {
            arm: self,
            s,
            q,
            qd,
            out,
        });
    }

    fn accelerations_in<T: Real, S: Shape>(
        &self,
        s: S,
        q: &[T],
        qd: &[T],
        u: &[T],
        ws: &mut Workspace<T>,
        out: &mut [T],
    ) -> Result<(), String> {
        let n = s.n();
        self.mass_and_bias_in(s, q, qd, ws);
        self.elastic_in(s, q, qd, out);
        let (out, h) = (&mut out[..n], &ws.h.as_slice()[..n]);
        for k in 0..n {
            out[k] = u.get(k).copied().unwrap_or(T::from_f64(0.0)) - (out[k] + h[k]);
        }
        if ws.everything {
            ws.l.as_mut_slice()[..n * n].copy_from_slice(&ws.b.as_slice()[..n * n]);
        } else {
            // A step reads B no more: it is factored where it stands (the buffers trade places).
            std::mem::swap(&mut ws.l, &mut ws.b);
        }
        let l = &mut ws.l.as_mut_slice()[..n * n];
        if !ldlt_in_place(l, n) {
            let q: Vec<f64> = q.iter().map(|x| x.re()).collect();
            return Err(format!(
                "the inertia matrix B(q) is not positive definite at q = {q:?}"
            ));
        }
        ldlt_solve(l, n, out);
        Ok(())
    }

    /// Solves `B x = rhs` in place with the factors of B that the last
    /// [`Arm::accelerations`] on `ws` left (at the same `q`).
    pub fn solve_factored<T: Real>(&self, ws: &Workspace<T>, rhs: &mut [T]) {
        ldlt_solve(ws.l.as_slice(), self.ndof, rhs);
    }

    /// Tip positions and deflections.
    pub fn kinematics(&self, q: &DVector<f64>, qd: &DVector<f64>) -> Kinematics {
        let (tips, deflection) = self.kinematics_of(q.as_slice(), qd.as_slice());
        Kinematics { tips, deflection }
    }

    /// [`Arm::kinematics`] in any scalar: each link's tip in the base frame, and its tip
    /// deflection `w_i(L_i)` with its rate (0 for rigid links).
    #[allow(clippy::type_complexity)]
    pub fn kinematics_of<T: Real>(&self, q: &[T], qd: &[T]) -> (Vec<(T, T)>, Vec<(T, T)>) {
        let mut tips = Vec::with_capacity(self.links.len());
        let mut deflection = Vec::with_capacity(self.links.len());
        self.each_tip(q, qd, |_, tip, w| {
            tips.push(tip);
            deflection.push(w);
        });
        (tips, deflection)
    }

    /// Calls `f(i, tip, (w, w'))` for every link `i`, proximal first, with what
    /// [`Arm::kinematics_of`] gives for it, allocating nothing (an FMU's outputs read this on
    /// every step).
    pub fn each_tip<T: Real>(&self, q: &[T], qd: &[T], mut f: impl FnMut(usize, (T, T), (T, T))) {
        let zero = T::from_f64(0.0);
        let mut phi = zero;
        let (mut x, mut y) = (zero, zero);
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let (mut wl, mut wld, mut sl) = (zero, zero, zero);
            if let Some(md) = &link.modes {
                let d = link.offset..link.offset + link.mode_count();
                wl = dot_c(md.tip.as_slice(), &q[d.clone()]);
                wld = dot_c(md.tip.as_slice(), &qd[d.clone()]);
                sl = dot_c(md.tip_slope.as_slice(), &q[d]);
            }
            let (s, c) = phi.sincos();
            let l = self.tip_abscissa(i, q);
            x += c * l - s * wl;
            y += s * l + c * wl;
            f(i, (x, y), (wl, wld));
            phi += sl;
        }
    }

    /// The abscissa of link `i`'s tip in its frame: its length, less the foreshortening
    /// `-u(L)` with geometric stiffening.
    fn tip_abscissa<T: Real>(&self, i: usize, q: &[T]) -> T {
        let link = &self.links[i];
        let l = T::from_f64(link.params.length);
        match &self.foreshortening {
            None => l,
            Some(fs) => fs.tip_shortening(i, &q[link.offset..link.offset + link.mode_count()]) + l,
        }
    }

    /// Points along every link's deformed centre line at configuration `q`, `points + 1` per
    /// link from its base to its tip (base frame): each link's deflection from its mode
    /// shapes, `w(x) = sum_j phi_j(x) delta_j`, scaled by `exaggerate` (1 for the true shape).
    /// The last point of each link is its tip as [`Arm::kinematics`] gives it.
    pub fn centre_lines(
        &self,
        q: &DVector<f64>,
        points: usize,
        exaggerate: f64,
    ) -> Vec<Vec<(f64, f64)>> {
        let mut phi = 0.0;
        let (mut x0, mut y0) = (0.0, 0.0);
        let mut out = Vec::with_capacity(self.links.len());
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let l = link.params.length;
            let (c, s) = (cos(phi), sin(phi));
            let deflection = |x: f64| -> (f64, f64) {
                match &link.modes {
                    Some(md) => md
                        .shapes
                        .iter()
                        .enumerate()
                        .map(|(j, shape)| {
                            let (w, w1, _) = shape.eval(x);
                            (w * q[link.offset + j], w1 * q[link.offset + j])
                        })
                        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1)),
                    None => (0.0, 0.0),
                }
            };
            let d: Vec<f64> = q.as_slice()[link.offset..link.offset + link.mode_count()]
                .iter()
                .map(|x| exaggerate * x)
                .collect();
            let line: Vec<(f64, f64)> = (0..=points)
                .map(|k| {
                    let mut x = l * k as f64 / points.max(1) as f64;
                    let w = exaggerate * deflection(x).0;
                    if let Some(fs) = &self.foreshortening {
                        x += fs.shortening_at(link, i, x, &d);
                    }
                    (x0 + c * x - s * w, y0 + s * x + c * w)
                })
                .collect();
            let (tx, ty) = *line.last().expect("points + 1 >= 1");
            (x0, y0) = (tx, ty);
            phi += exaggerate * deflection(l).1;
            out.push(line);
        }
        out
    }

    /// What an accelerometer at the last tip reads, in the tip's own frame (tangential,
    /// normal): the tip's acceleration less gravity (the specific force; without gravity,
    /// the acceleration). Uses the Jacobian left in
    /// `ws` by the last `mass_and_bias`, so call it after `accelerations` at the same state.
    pub fn tip_acceleration(&self, qdd: &DVector<f64>, ws: &Workspace) -> (f64, f64) {
        self.tip_acceleration_of(qdd.as_slice(), ws)
    }

    /// [`Arm::tip_acceleration`] in any scalar.
    pub fn tip_acceleration_of<T: Real>(&self, qdd: &[T], ws: &Workspace<T>) -> (T, T) {
        let t = &ws.tip;
        let mut a0 = dot(t.j0.as_slice(), qdd) + t.a0;
        let mut a1 = dot(t.j1.as_slice(), qdd) + t.a1;
        if self.gravity.is_some() {
            a0 -= t.g.0;
            a1 -= t.g.1;
        }
        let (s, c) = t.slope.sincos();
        (c * a0 + s * a1, c * a1 - s * a0)
    }

    /// Kinetic energy `q' B q' / 2` (needs `ws.b` at this q) and potential energy: elastic
    /// `delta' K delta / 2` plus [`Arm::gravity_potential`].
    pub fn energies(&self, q: &DVector<f64>, qd: &DVector<f64>, ws: &Workspace) -> (f64, f64) {
        self.energies_of(q.as_slice(), qd.as_slice(), ws)
    }

    /// [`Arm::energies`] in any scalar.
    pub fn energies_of<T: Real>(&self, q: &[T], qd: &[T], ws: &Workspace<T>) -> (T, T) {
        let n = self.ndof;
        let zero = T::from_f64(0.0);
        let b = ws.b.as_slice(); // column-major
        let bqd: Vec<T> = (0..n)
            .map(|r| (0..n).map(|c| b[c * n + r] * qd[c]).sum())
            .collect();
        let kinetic = dot(qd, &bqd) * 0.5;
        let mut f = vec![zero; n];
        self.elastic_into(q, &vec![zero; n], &mut f);
        let mut potential = dot(q, &f) * 0.5 + self.gravity_potential_of(q);
        if let Some(fs) = &self.foreshortening {
            for (i, link) in self.links.iter().enumerate() {
                let d = &q[link.offset..link.offset + link.mode_count()];
                potential += fs.curvature_energy(i, d);
            }
        }
        (kinetic, potential)
    }

    /// Gravitational potential energy `-g . sum int p dm`, zero with every mass at the base's
    /// height: link masses with their deflection, hub masses at the joints, the payload.
    pub fn gravity_potential(&self, q: &DVector<f64>) -> f64 {
        self.gravity_potential_of(q.as_slice())
    }

    /// [`Arm::gravity_potential`] in any scalar.
    pub fn gravity_potential_of<T: Real>(&self, q: &[T]) -> T {
        let zero = T::from_f64(0.0);
        let Some(g) = self.gravity else {
            return zero;
        };
        let mut phi = zero;
        let (mut x, mut y) = (zero, zero);
        let mut moment = (zero, zero); // sum of m p over every mass
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let (mut cd, mut wl, mut sl) = (zero, zero, zero);
            if let Some(md) = &link.modes {
                let d = &q[link.offset..link.offset + link.mode_count()];
                cd = dot_c(md.c.as_slice(), d);
                wl = dot_c(md.tip.as_slice(), d);
                sl = dot_c(md.tip_slope.as_slice(), d);
            }
            let (s, c) = phi.sincos();
            // int p dm = m p_o + R(phi) (s1 + int rho u dx, int rho w dx)
            let s1 = match &self.foreshortening {
                None => T::from_f64(link.s1),
                Some(fs) => {
                    fs.mass_shortening(i, &q[link.offset..link.offset + link.mode_count()])
                        + link.s1
                }
            };
            moment.0 += x * link.mass + c * s1 - s * cd;
            moment.1 += y * link.mass + s * s1 + c * cd;
            let l = self.tip_abscissa(i, q);
            x += c * l - s * wl;
            y += s * l + c * wl;
            let tip_mass = match self.hubs.get(i + 1) {
                Some(hub) => hub.mass,
                None => self.payload.mass,
            };
            moment.0 += x * tip_mass;
            moment.1 += y * tip_mass;
            phi += sl;
        }
        -(moment.0 * g[0] + moment.1 * g[1])
    }

    /// The bending moment at the root (clamp) of every link, `EI w''(0)` [N.m] (0 for a
    /// rigid link): what a strain gauge there measures. Positive when the link bends towards
    /// its frame's +y side.
    pub fn root_moments(&self, q: &DVector<f64>) -> Vec<f64> {
        self.root_moments_of(q.as_slice())
    }

    /// [`Arm::root_moments`] in any scalar.
    pub fn root_moments_of<T: Real>(&self, q: &[T]) -> Vec<T> {
        (0..self.links.len())
            .map(|i| self.root_moment_of(q, i))
            .collect()
    }

    /// Link `i`'s root bending moment ([`Arm::root_moments`]).
    pub fn root_moment_of<T: Real>(&self, q: &[T], i: usize) -> T {
        let link = &self.links[i];
        let d = &q[link.offset..link.offset + link.mode_count()];
        dot_c(link.root_moment.as_slice(), d)
    }

    /// Stiffness and damping matrices over all of q (zero rows and columns for the joints).
    pub fn stiffness_and_damping(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.ndof;
        let mut k = DMatrix::zeros(n, n);
        let mut d = DMatrix::zeros(n, n);
        for link in &self.links {
            if let Some(md) = &link.modes {
                let (o, mu) = (link.offset, link.mode_count());
                k.view_mut((o, o), (mu, mu)).copy_from(&md.stiffness);
                d.view_mut((o, o), (mu, mu)).set_diagonal(&link.damping);
            }
        }
        (k, d)
    }

    fn inversion_torque_in<T: Real, S: Shape>(
        &self,
        s: S,
        q: &[T],
        qd: &[T],
        a: &[T],
        ws: &mut Workspace<T>,
        u: &mut [T],
    ) -> Result<(), String> {
        let (n, nj) = (s.n(), s.links());
        let m = n - nj;
        let a = &a[..nj];
        self.mass_and_bias_in(s, q, qd, ws);
        let b = &ws.b.as_slice()[..n * n]; // column-major: B[r, c] = b[c n + r]
        let h = &ws.h.as_slice()[..n];
        let z = &mut ws.z.as_mut_slice()[..n];
        self.elastic_in(s, q, qd, z);
        for r in nj..n {
            z[r] += h[r] + (0..nj).map(|k| b[k * n + r] * a[k]).sum::<T>();
        }
        let y = &mut z[nj..];
        if m > 0 {
            let l = &mut ws.l.as_mut_slice()[..m * m];
            for c in 0..m {
                l[c * m..(c + 1) * m].copy_from_slice(&b[(nj + c) * n + nj..(nj + c + 1) * n]);
            }
            if !ldlt_in_place(l, m) {
                let q: Vec<f64> = q.iter().map(|x| x.re()).collect();
                return Err(format!("B_dd is not positive definite at q = {q:?}"));
            }
            ldlt_solve(l, m, y);
        }
        // B's lower triangle only (what a step fills): B[i, k] = b[min n + max].
        for (i, ui) in u.iter_mut().enumerate().take(nj) {
            let btt_a: T = (0..nj).map(|k| b[k.min(i) * n + k.max(i)] * a[k]).sum();
            let btd_y: T = y
                .iter()
                .enumerate()
                .map(|(r, yr)| b[i * n + nj + r] * *yr)
                .sum();
            *ui = btt_a + h[i] - btd_y;
        }
        Ok(())
    }

    /// The Schur complement `B_tt - B_td B_dd^-1 B_td'` (joints x joints, column-major) at the
    /// state of the last [`Arm::inversion_torque`] on `ws`, from the factors it left there:
    /// the inertia the joints feel through the flexible links (De Luca Eqs. 35-36).
    pub fn schur_factored<T: Real>(&self, ws: &Workspace<T>) -> Vec<T> {
        let (n, nj) = (self.ndof, self.joints());
        let m = n - nj;
        // B's lower triangle only, as the inversion leaves it: B[r, c] = b[min n + max].
        let b = ws.b.as_slice();
        let lower = |r: usize, c: usize| b[r.min(c) * n + r.max(c)];
        let mut s: Vec<T> = (0..nj * nj).map(|k| lower(k % nj, k / nj)).collect();
        if m == 0 {
            return s;
        }
        let l = &ws.l.as_slice()[..m * m];
        for c in 0..nj {
            // x = B_dd^-1 (B_td')[:, c]: rows nj.. of column c of B.
            let mut x: Vec<T> = b[c * n + nj..(c + 1) * n].to_vec();
            ldlt_solve(l, m, &mut x);
            for i in 0..nj {
                let btd_x: T = x
                    .iter()
                    .enumerate()
                    .map(|(r, xr)| lower(i, nj + r) * *xr)
                    .sum();
                s[c * nj + i] -= btd_x;
            }
        }
        s
    }

    /// Joint-space inversion (De Luca & Siciliano Eq. 19, clamped case): the torque that gives
    /// joint accelerations `a` at state `(q, q')`,
    /// `u = (B_tt - B_td B_dd^-1 B_td') a + h_t - B_td B_dd^-1 (h_d + K delta + D delta')`,
    /// and the matrix `B_tt - B_td B_dd^-1 B_td'` (the Schur complement, Eqs. 35-36).
    /// For a rigid arm this is the computed torque `B a + h`.
    pub fn inversion(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        a: &[f64],
        ws: &mut Workspace,
    ) -> Result<(DVector<f64>, DMatrix<f64>), String> {
        let nj = self.joints();
        let m = self.ndof - nj;
        self.mass_and_bias(q.as_slice(), qd.as_slice(), ws);
        let a = DVector::from_column_slice(a);
        let b = &ws.b;
        let btt = b.view((0, 0), (nj, nj)).into_owned();
        let h_t = ws.h.rows(0, nj).into_owned();
        if m == 0 {
            return Ok((&btt * a + h_t, btt));
        }
        let mut n_d = DVector::zeros(self.ndof);
        self.elastic_forces(q, qd, &mut n_d);
        let n_d = n_d.rows(nj, m) + ws.h.rows(nj, m);
        let btd = b.view((0, nj), (nj, m)).into_owned();
        let chol = b
            .view((nj, nj), (m, m))
            .into_owned()
            .cholesky()
            .ok_or_else(|| format!("B_dd is not positive definite at q = {:?}", q.as_slice()))?;
        let x = chol.solve(&btd.transpose());
        let y = chol.solve(&n_d);
        let schur = btt - &btd * x;
        let u = &schur * a + h_t - btd * y;
        Ok((u, schur))
    }
}

/// The arm's equations of motion as a first-order system in `y = (q, q')` with the joint
/// torques held: what every integration of the arm uses (plant FMU, tests, benchmarks).
/// Friction at one joint: viscous `b theta'` and Coulomb `F_c tanh(theta' / v_s)`, the sign
/// function smoothed over the velocity scale `v_s` so that the right-hand side stays smooth
/// (explicit and implicit integrators, Model Exchange solvers) where a joint reverses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointFriction {
    pub viscous: f64,
    pub coulomb: f64,
    pub velocity_scale: f64,
}

impl JointFriction {
    /// The friction torque at joint rate `rate`, opposing it.
    pub fn torque<T: Real>(&self, rate: T) -> T {
        let mut t = rate * self.viscous;
        if self.coulomb != 0.0 {
            t += (rate / self.velocity_scale).tanh() * self.coulomb;
        }
        t
    }
}

impl Arm {
    fn first_order_in<T: Real, S: Shape>(
        &self,
        s: S,
        y: &[T],
        u: &[T],
        friction: &[JointFriction],
        ws: &mut Workspace<T>,
        dy: &mut [T],
    ) -> Result<(), String> {
        let n = s.n();
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let (dq, dqd) = dy[..2 * n].split_at_mut(n);
        dq.copy_from_slice(qd);
        let mut torque = std::mem::take(&mut ws.torque);
        let u: &[T] = if friction.is_empty() {
            u
        } else {
            for (k, (t, f)) in torque.iter_mut().zip(friction).enumerate() {
                *t = u[k] - f.torque(qd[k]);
            }
            &torque
        };
        let result = self.accelerations_in(s, q, qd, u, ws, dqd);
        ws.torque = torque;
        result
    }
}

/// `y' = f(y)` of the arm under the joint torques `u`, less joint friction (none when
/// `friction` is empty). Its evaluations are [`Arm::step_derivative`]'s: after one, `ws` holds
/// h and B's factors, but not B itself nor the tip's Jacobian (call [`Arm::mass_and_bias`] or
/// [`Arm::first_order`] for those).
pub struct ArmRhs<'a> {
    pub arm: &'a Arm,
    pub ws: &'a mut Workspace,
    pub u: &'a [f64],
    pub friction: &'a [JointFriction],
}

impl<'a> ArmRhs<'a> {
    /// The arm driven by the joint torques `u`, without joint friction.
    pub fn new(arm: &'a Arm, ws: &'a mut Workspace, u: &'a [f64]) -> Self {
        ArmRhs {
            arm,
            ws,
            u,
            friction: &[],
        }
    }
}

impl ode::Rhs for ArmRhs<'_> {
    type Error = String;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        let (y, dy) = (y.as_slice(), dy.as_mut_slice());
        self.arm
            .step_derivative(y, self.u, self.friction, self.ws, dy)
            .map_err(|e| format!("at t = {t}: {e}"))
    }

    /// The exact Jacobian for the Rosenbrock methods: one evaluation over dual numbers per
    /// state, seeded along it (forward-mode automatic differentiation).
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Option<Result<(), String>> {
        let m = y.len();
        let mut ws = Workspace::<Dual64>::of(self.arm);
        let u: Vec<Dual64> = self.u.iter().map(|x| Dual64::from_re(*x)).collect();
        let mut yd: Vec<Dual64> = y.iter().map(|x| Dual64::from_re(*x)).collect();
        let mut dy = vec![Dual64::from_re(0.0); m];
        for j in 0..m {
            yd[j].eps = 1.0;
            let r = self
                .arm
                .first_order(&yd, &u, self.friction, &mut ws, &mut dy);
            if let Err(e) = r {
                return Some(Err(format!("at t = {t}: {e}")));
            }
            yd[j].eps = 0.0;
            for (i, d) in dy.iter().enumerate() {
                jac[(i, j)] = d.eps;
            }
        }
        Some(Ok(()))
    }

    /// The torques are held: `f` does not depend on time.
    fn autonomous(&self) -> bool {
        true
    }
}

/// `elastic_into`'s pass: a link's `K delta + D delta'` into its modal rows.
struct Elastic<'a, T: Real, S: Shape> {
    arm: &'a Arm,
    s: S,
    q: &'a [T],
    qd: &'a [T],
    out: &'a mut [T],
}

impl<T: Real, S: Shape> LinkVisitor for Elastic<'_, T, S> {
    #[inline(always)]
    fn link(&mut self, i: usize) {
        let (link, off, mu) = (&self.arm.links[i], self.s.offset(i), self.s.modes(i));
        if let (Some(md), true) = (&link.modes, mu > 0) {
            let k = &md.stiffness.as_slice()[..mu * mu]; // symmetric: column j = row j
            let (d, dd) = (&self.q[off..off + mu], &self.qd[off..off + mu]);
            let damping = &link.damping.as_slice()[..mu];
            for j in 0..mu {
                self.out[off + j] = dot_c(&k[j * mu..(j + 1) * mu], d) + dd[j] * damping[j];
            }
        }
    }
}

/// The modal sums of one link at `(q, q')` (all zero for a rigid link): `c'd`, `v'd`,
/// `d'Md`, `c'd'`, `(Md)'d'`, the tip deflection `w(L)`, its rate and the tip slope.
#[derive(Clone, Copy)]
struct ModalSums<T: Real> {
    cd: T,
    vd: T,
    dmd: T,
    cdd: T,
    dmdd: T,
    wl: T,
    wld: T,
    sl: T,
}

impl<T: Real> ModalSums<T> {
    fn zero() -> Self {
        let z = T::from_f64(0.0);
        ModalSums {
            cd: z,
            vd: z,
            dmd: z,
            cdd: z,
            dmdd: z,
            wl: z,
            wld: z,
            sl: z,
        }
    }
}

/// A flexible link's modal integrals and `M delta`, as `mass_and_bias` reads them.
struct ModalRefs<'a, T: Real> {
    c: &'a [f64],
    phi: &'a [f64],
    dphi: &'a [f64],
    mdel: &'a [T],
}

#[inline(always)]
fn modal_sums<'a, T: Real>(
    link: &'a Link,
    (off, mu): (usize, usize),
    q: &[T],
    qd: &[T],
    mdel: &'a mut [T],
) -> (ModalSums<T>, Option<ModalRefs<'a, T>>) {
    let (Some(md), true) = (&link.modes, mu > 0) else {
        return (ModalSums::zero(), None);
    };
    let d = &q[off..off + mu];
    let dd = &qd[off..off + mu];
    let mdel = &mut mdel[..mu];
    let mm = &md.mass.as_slice()[..mu * mu];
    for (j, x) in mdel.iter_mut().enumerate() {
        *x = dot_c(&mm[j * mu..(j + 1) * mu], d); // M symmetric: column j = row j
    }
    let (c, v) = (&md.c.as_slice()[..mu], &md.v.as_slice()[..mu]);
    let (phi, dphi) = (&md.tip.as_slice()[..mu], &md.tip_slope.as_slice()[..mu]);
    let sums = ModalSums {
        cd: dot_c(c, d),
        vd: dot_c(v, d),
        dmd: dot(d, mdel),
        cdd: dot_c(c, dd),
        dmdd: dot(mdel, dd),
        wl: dot_c(phi, d),
        wld: dot_c(phi, dd),
        sl: dot_c(dphi, d),
    };
    let refs = ModalRefs {
        c,
        phi,
        dphi,
        mdel: &*mdel,
    };
    (sums, Some(refs))
}

/// `mass_and_bias`'s walk down the chain, one link a visit: the link's inertia, velocity
/// terms, modal rows and stiffening into B and h, then the frame moved to the link's tip.
struct Walk<'w, 'a, T: Real, S: Shape> {
    arm: &'a Arm,
    s: S,
    f: Frame<'w, T>,
    tip: &'w mut TipJacobian<T>,
    mdel: &'w mut [T],
    q: &'a [T],
    qd: &'a [T],
    /// Whether to fill the tip's Jacobian ([`Workspace`]).
    everything: bool,
}

impl<T: Real, S: Shape> LinkVisitor for Walk<'_, '_, T, S> {
    #[inline(always)]
    fn link(&mut self, i: usize) {
        let Walk {
            arm,
            s,
            f,
            tip,
            mdel,
            q,
            qd,
            everything,
        } = self;
        let (s, q, qd) = (*s, *q, *qd);
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        let last = s.links() - 1;
        let link = &arm.links[i];
        let (off, mu, sup) = (s.offset(i), s.modes(i), s.support(i));
        let om = dot(f.a, qd);
        let (tm, ip) = tip_load(&arm.hubs, arm.payload, i, last);
        let (sums, modes) = modal_sums(link, (off, mu), q, qd, mdel);
        f.add_inertia(link, &sup, arm.hubs[i].inertia, (tm, ip), &sums);
        let g = arm.gravity.map(|g| {
            let (s, c) = dot(f.a, q).sincos();
            (c * g[0] + s * g[1], c * g[1] - s * g[0])
        });
        let (at0, at1) = f.add_bias(link, &sup, om, tm, &sums, g);
        if let Some(m) = &modes {
            f.add_modal_rows(
                link,
                &sup,
                (off, mu),
                tm,
                om,
                (at1, g.map_or(zero, |g| g.1)),
                m,
            );
        }
        if i == last {
            if *everything {
                f.tip(link, off, tip, sums.wl, modes.as_ref().map(|m| m.phi));
            }
            (tip.a0, tip.a1, tip.slope) = (at0, at1, sums.sl);
            tip.g = g.unwrap_or((zero, zero));
            return;
        }
        f.next_frame(
            link,
            &sup,
            off,
            q[i + 1] + sums.sl,
            &sums,
            modes.as_ref(),
            (at0, at1),
        );
        f.a[i + 1] += one;
    }
}

/// The frame of the current link while `mass_and_bias` walks the chain: `B` and `h` being
/// summed, the frame's Jacobian rows `G = (jo0, jo1, a)` and its velocity-product
/// acceleration `(al0, al1)`, all in the frame's own axes.
struct Frame<'w, T: Real> {
    b: &'w mut [T],
    h: &'w mut [T],
    a: &'w mut [T],
    jo0: &'w mut [T],
    jo1: &'w mut [T],
    n: usize,
    al0: T,
    al1: T,
}

// The model's constants (masses, lengths, modal integrals) are f64 in every evaluation; a
// product of a constant and a number is written `number * constant` (the same bits as the
// other order for f64).
impl<T: Real> Frame<'_, T> {
    /// The link's inertia in the basis G: a point at abscissa x has local Jacobian rows
    /// jo0 - w(x) a (tangential), jo1 + x a + E' phi(x) (normal); the tip mass `tm` sits at
    /// x = L, the rotors turn with a (hub i, inertia `hub`) and with the tip's tangent
    /// a + E' phi'(L) (payload, `ip`). Adds `G' M_i G` over the link's support.
    #[inline(always)]
    fn add_inertia(
        &mut self,
        link: &Link,
        support: &Support,
        hub: f64,
        (tm, ip): (f64, f64),
        s: &ModalSums<T>,
    ) {
        let (m, s1, s2, l) = (link.mass, link.s1, link.s2, link.params.length);
        let m00 = m + tm;
        let m11 = m + tm;
        let m02 = -s.cd - s.wl * tm;
        let m12 = s1 + tm * l;
        let m22 = s.dmd + (hub + s2) + (s.wl * s.wl + l * l) * tm + ip;
        let (g0, g1, g2, n) = (&*self.jo0, &*self.jo1, &*self.a, self.n);
        let b = &mut *self.b;
        for_support!(support, c => {
            let (x0, x1, x2) = (g0[c], g1[c], g2[c]);
            let p0 = x0 * m00 + m02 * x2;
            let p1 = x1 * m11 + x2 * m12;
            let p2 = m02 * x0 + x1 * m12 + m22 * x2;
            let col = &mut b[c * n..(c + 1) * n];
            // The rows at or below c.
            for_support!(support.from(c), r => {
                col[r] += g0[r] * p0 + g1[r] * p1 + g2[r] * p2;
            });
        });
    }

    /// Velocity-product accelerations of the point at x in frame i:
    ///   (al0 - x om^2 - 2 om w'(x), al1 - w(x) om^2)   (w' here the time rate),
    /// and of the tip, which it returns; h = int J' (that) dm, in the same basis. Gravity
    /// `g` = (gx, gy) in frame i: the generalised force is -int J' g dm, with the same first
    /// moments as the inertia.
    #[inline(always)]
    fn add_bias(
        &mut self,
        link: &Link,
        support: &Support,
        om: T,
        tm: f64,
        s: &ModalSums<T>,
        g: Option<(T, T)>,
    ) -> (T, T) {
        let (m, s1, l) = (link.mass, link.s1, link.params.length);
        let om2 = om * om;
        let (al0, al1) = (self.al0, self.al1);
        let at0 = al0 - om2 * l - om * 2.0 * s.wld;
        let at1 = al1 - s.wl * om2;
        let f0 = al0 * m - om2 * s1 - om * 2.0 * s.cdd;
        let f1 = al1 * m - om2 * s.cd;
        let e2 = (al1 * s1 - om2 * s.vd) - (s.cd * al0 - om2 * s.vd - om * 2.0 * s.dmdd);
        let mut h0 = f0 + at0 * tm;
        let mut h1 = f1 + at1 * tm;
        let mut h2 = e2 + (at1 * l - s.wl * at0) * tm;
        if let Some((gx, gy)) = g {
            h0 -= gx * (m + tm);
            h1 -= gy * (m + tm);
            h2 += (s.cd + s.wl * tm) * gx - gy * (s1 + tm * l);
        }
        let (h, jo0, jo1, a) = (&mut *self.h, &*self.jo0, &*self.jo1, &*self.a);
        for_support!(support, k => {
            h[k] += h0 * jo0[k] + h1 * jo1[k] + h2 * a[k];
        });
        (at0, at1)
    }

    /// The link's own modal rows: the modal mass block, and their coupling to G
    /// (coefficients on jo1 and a; the modal rows are disjoint from G's support, which is
    /// every proximal coordinate, so these are below the diagonal). `at1` is the tip's normal
    /// velocity-product acceleration, `gy` gravity's normal component.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the per-link sizes and sums, all read in the loop
    fn add_modal_rows(
        &mut self,
        link: &Link,
        support: &Support,
        (off, mu): (usize, usize),
        tm: f64,
        om: T,
        (at1, gy): (T, T),
        m: &ModalRefs<T>,
    ) {
        let n = self.n;
        let rows = link
            .modal_rows
            .as_ref()
            .expect("a flexible link has its modal rows");
        let (x1s, x2s, block) = (&rows.x1[..mu], &rows.x2[..mu], &rows.block[..mu * mu]);
        let (cs, mdel, phi) = (&m.c[..mu], &m.mdel[..mu], &m.phi[..mu]);
        let om2 = om * om;
        let (b, jo1, a) = (&mut *self.b, &*self.jo1, &*self.a);
        for j in 0..mu {
            let r = off + j;
            let (x1, x2) = (x1s[j], x2s[j]);
            for_support!(support, c => {
                b[c * n + r] += jo1[c] * x1 + a[c] * x2;
            });
            for k in 0..=j {
                let i = (off + k) * n + r;
                b[i] = b[i] + block[k * mu + j];
            }
            self.h[r] += (self.al1 - gy) * cs[j] - om2 * mdel[j] + (at1 - gy) * tm * phi[j];
        }
    }

    /// The last link's tip: its Jacobian rows `(jo0 - w(L) a, jo1 + L a + E' phi(L))`.
    #[inline(always)]
    fn tip(&self, link: &Link, off: usize, tip: &mut TipJacobian<T>, wl: T, phi: Option<&[f64]>) {
        let (n, l) = (self.n, link.params.length);
        let (j0, j1) = (
            &mut tip.j0.as_mut_slice()[..n],
            &mut tip.j1.as_mut_slice()[..n],
        );
        for k in 0..n {
            j0[k] = self.jo0[k] - wl * self.a[k];
            j1[k] = self.jo1[k] + self.a[k] * l;
        }
        if let Some(phi) = phi {
            for (x, p) in j1[off..off + phi.len()].iter_mut().zip(phi) {
                *x = *x + *p;
            }
        }
    }

    /// Into frame i+1, rotated by `angle` = theta_{i+1} + w_i'(L_i) from frame i: the tip's
    /// Jacobian rows (jo0 - w(L) a, jo1 + L a + E' phi(L)) rotated, its angle's gradient, and
    /// its velocity-product acceleration `(at0, at1)`. One argument reduction for both (the
    /// same kernels as `sin` and `cos`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the per-link sizes and sums, all read in the loop
    fn next_frame(
        &mut self,
        link: &Link,
        support: &Support,
        off: usize,
        angle: T,
        s: &ModalSums<T>,
        modes: Option<&ModalRefs<T>>,
        (at0, at1): (T, T),
    ) {
        let (sn, c) = angle.sincos();
        let l = link.params.length;
        let (jo0, jo1, a) = (&mut *self.jo0, &mut *self.jo1, &*self.a);
        for_support!(support, k => {
            let t0 = jo0[k] - s.wl * a[k];
            let t1 = jo1[k] + a[k] * l;
            jo0[k] = c * t0 + sn * t1;
            jo1[k] = c * t1 - sn * t0;
        });
        if let Some(m) = modes {
            for j in 0..m.phi.len() {
                self.jo0[off + j] += sn * m.phi[j];
                self.jo1[off + j] += c * m.phi[j];
                self.a[off + j] = self.a[off + j] + m.dphi[j];
            }
        }
        (self.al0, self.al1) = (c * at0 + sn * at1, c * at1 - sn * at0);
    }
}
