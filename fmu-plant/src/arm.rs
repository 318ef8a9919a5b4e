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
//!
//! - this file: the parameters, the model built from them ([`Arm::new`]), the workspace, and
//!   the entry points, each dispatched to the copy of its code for the arm's layout;
//! - `arm/dynamics.rs`: `B`, `h`, the accelerations, the inversion torque, friction, the right-hand
//!   side; `arm/walk.rs`: the passes over the chain they run;
//! - `arm/outputs.rs`: kinematics, energies, root moments (what the FMU's outputs read);
//! - `arm/foreshortening.rs`: the same arm second order in its deflection (geometric stiffening).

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

/// The layouts that run a copy of the right-hand side's code with their sizes constant,
/// listed once: `kernels!` makes of the list the [`Kernel`] of each, how an arm finds its own
/// ([`Kernel::of`]), and [`with_shape!`], which runs a body with the arm's [`Shape`]. A new
/// constant layout is one line here (its test is `shape.rs`'s, which takes every layout).
macro_rules! kernels {
    ($d:tt; $($(#[$doc:meta])* $k:ident = ($a:literal, $b:literal),)*) => {
        /// Which instantiation of the right-hand side's code an arm runs ([`crate::shape`]).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        enum Kernel {
            $($(#[$doc])* $k,)*
            /// Any other layout: the sizes read from `layout`.
            Any,
        }

        impl Kernel {
            /// The kernel of an arm whose links have `modes` modes each.
            fn of(modes: &[usize]) -> Kernel {
                match modes {
                    $([$a, $b] => Kernel::$k,)*
                    _ => Kernel::Any,
                }
            }
        }

        /// Runs `$body` with `$s` bound to the arm's [`Shape`]: a constant one for the
        /// listed layouts, else the arm's own (one source of code, instantiated per layout).
        macro_rules! with_shape {
            ($d arm:expr, $d s:ident => $d body:expr) => {
                match $d arm.kernel {
                    $(Kernel::$k => {
                        let $d s = TwoLinks::<$a, $b>;
                        $d body
                    })*
                    Kernel::Any => {
                        let $d s = Dynamic {
                            n: $d arm.ndof,
                            links: &$d arm.layout,
                        };
                        $d body
                    }
                }
            };
        }
    };
}

kernels! { $;
    /// Two links with two modes each (De Luca & Siciliano).
    TwoTwo = (2, 2),
    /// A rigid link then one with two modes (Khorrami & Zheng).
    ZeroTwo = (0, 2),
    /// Two rigid links (the inner loop's nominal arm).
    ZeroZero = (0, 0),
    /// Khorrami & Zheng's arm with four forearm modes (examples/arms/KhorramiZhengArm4.json,
    /// what its clamped-free modes need for 1 % against finite elements).
    ZeroFour = (0, 4),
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
            let result = with_shape!(self, s => self.$inner(s, $($arg),*));
            // B stands whole in the workspace only after an evaluation that fills everything
            // (a step's leaves its factors there).
            $($ws.b_whole = $all;)?
            result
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
    /// `B(q)`; read it through [`Workspace::mass_matrix`], which knows whether it is current.
    pub(crate) b: DMatrix<T>,
    /// Whether `b` holds the whole `B` of the last evaluation (not a step's factors).
    b_whole: bool,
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
            b_whole: false,
        }
    }

    /// `B(q)` of the last evaluation that filled it whole ([`Arm::mass_and_bias`],
    /// [`Arm::accelerations`], [`Arm::first_order`]); `None` after an integration step or an
    /// inversion, which leave factors or a triangle there.
    pub fn mass_matrix(&self) -> Option<&DMatrix<T>> {
        self.b_whole.then_some(&self.b)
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
        let kernel = Kernel::of(&modes);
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
}

mod dynamics;
mod outputs;
mod walk;

pub use dynamics::{ArmRhs, JointFriction};
