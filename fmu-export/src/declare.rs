//! Declaring an FMU's variables once: the [`variables!`](crate::variables) macro and the
//! constructors its entries use.
//!
//! Each entry of `variables!` is one of
//!
//! - `name = <variable>,`: one variable, its value reference a `u32` field;
//! - `name[count] = |i| <variable>,`: one variable per `i` in `1..=count`, a `Vec<u32>`;
//! - `name: Type[count] = |i| <declarable>,`: per `i`, anything [`Declare`] takes (a variable,
//!   an `Option` of one for an entry that only some indices have, a `Vec` for a second index,
//!   a tuple for several variables declared together per index), a `Type` field of their
//!   references (`Vec<Option<u32>>`, `Vec<Vec<u32>>`, `Vec<(u32, u32)>`, ...);
//! - `name: Type = |md| <expression>,`: code that declares into the table `md` and gives a
//!   `Type` (another declaration such as a shared parameter set, or variables computed from the
//!   entries above);
//! - `name: Type = <declarable>,`: anything [`Declare`] takes, declared once (e.g. a `Vec` of
//!   variables made by a helper).
//!
//! `<variable>` starts from [`real`], [`integer`] or [`boolean`] and chains the
//! [`ScalarVariable`] builder: `.input(start)`, `.output(dependencies)`,
//! `.state_output(start)`, `.derivative_of(state, dependencies)`, `.fixed(start)`,
//! `.tunable(start)`, `.calculated_parameter()`, `.unit(..)`, `.min(..)`, `.max(..)`,
//! `.positive()`. Entries may use the references declared above them (dependencies, the
//! state of a derivative). The macro writes a struct of the value references and its
//! `declare(md, ...)`, which adds the variables to a [`ModelDescription`] in entry order (per
//! index, in declaration order within it): value references are the order of declaration, so
//! appending entries keeps the old ones.

pub use model_description::{BaseUnit, ModelDescription, ScalarVariable, Value};

/// What an indexed entry of [`variables!`](crate::variables) may give per index: variables,
/// declared in order, and the shape of their value references.
pub trait Declare {
    type Refs;
    fn declare(self, md: &mut ModelDescription) -> Self::Refs;
}

impl Declare for ScalarVariable {
    type Refs = u32;
    fn declare(self, md: &mut ModelDescription) -> u32 {
        md.add(self)
    }
}

/// An entry that only some indices have (e.g. a tip deflection of a flexible link only).
impl<D: Declare> Declare for Option<D> {
    type Refs = Option<D::Refs>;
    fn declare(self, md: &mut ModelDescription) -> Self::Refs {
        self.map(|d| d.declare(md))
    }
}

/// A second index (e.g. mode `j` of link `i`).
impl<D: Declare> Declare for Vec<D> {
    type Refs = Vec<D::Refs>;
    fn declare(self, md: &mut ModelDescription) -> Self::Refs {
        self.into_iter().map(|d| d.declare(md)).collect()
    }
}

impl<A: Declare, B: Declare> Declare for (A, B) {
    type Refs = (A::Refs, B::Refs);
    fn declare(self, md: &mut ModelDescription) -> Self::Refs {
        let a = self.0.declare(md);
        (a, self.1.declare(md))
    }
}

impl<A: Declare, B: Declare, C: Declare> Declare for (A, B, C) {
    type Refs = (A::Refs, B::Refs, C::Refs);
    fn declare(self, md: &mut ModelDescription) -> Self::Refs {
        let a = self.0.declare(md);
        let b = self.1.declare(md);
        (a, b, self.2.declare(md))
    }
}

impl<A: Declare, B: Declare, C: Declare, D: Declare> Declare for (A, B, C, D) {
    type Refs = (A::Refs, B::Refs, C::Refs, D::Refs);
    fn declare(self, md: &mut ModelDescription) -> Self::Refs {
        let a = self.0.declare(md);
        let b = self.1.declare(md);
        let c = self.2.declare(md);
        (a, b, c, self.3.declare(md))
    }
}

/// A Real (FMI 3.0 Float64) variable, continuous unless the builder says otherwise.
pub fn real(name: &str, description: &str) -> ScalarVariable {
    ScalarVariable::real(name, description)
}

/// An Integer (FMI 3.0 Int32) variable.
pub fn integer(name: &str, description: &str) -> ScalarVariable {
    ScalarVariable::integer(name, description)
}

/// A Boolean variable.
pub fn boolean(name: &str, description: &str) -> ScalarVariable {
    ScalarVariable::boolean(name, description)
}

/// Declares a model's variables once, next to each other: a struct of their value
/// references and its `declare` function. See [the module](crate::declare) for the entry
/// syntax.
///
/// ```
/// fmu_export::variables! {
///     /// The value references of a first-order lag.
///     pub struct LagVariables(inputs: usize) {
///         u[inputs] = |i| real(&format!("u[{i}]"), "Input").input(0.0),
///         time_constant = real("T", "Time constant").fixed(0.1).unit("s").positive(),
///         y = real("y", "Output").state_output(0.0),
///         dy = real("der(y)", "Its derivative").derivative_of(y, [u.as_slice(), &[y]].concat()),
///     }
/// }
///
/// let mut md = fmu_export::ModelDescription::new("Lag", "Lag", "A first-order lag");
/// let v = LagVariables::declare(&mut md, 2);
/// assert_eq!((v.u.clone(), v.time_constant, v.y, v.dy), (vec![0, 1], 2, 3, 4));
/// assert!(md.validate().is_ok());
/// ```
#[macro_export]
macro_rules! variables {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident ( $($p:ident : $pt:ty),* $(,)? ) {
            $($body:tt)*
        }
    ) => {
        $crate::__variables_fields!([$(#[$meta])* $vis struct $name] [] $($body)*);
        impl $name {
            /// Adds these variables to `md`, in the order of their declaration, and returns
            /// their value references.
            #[allow(clippy::too_many_arguments, unused_variables, clippy::redundant_field_names)]
            $vis fn declare(md: &mut $crate::ModelDescription $(, $p: $pt)*) -> Self {
                #[allow(unused_imports)]
                use $crate::declare::*;
                $crate::__variables_body!(md [] $($body)*)
            }
        }
    };
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident { $($body:tt)* }
    ) => {
        $crate::variables! { $(#[$meta])* $vis struct $name () { $($body)* } }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_fields {
    ([$($head:tt)*] [$($acc:tt)*]) => {
        $($head)* { $($acc)* }
    };
    ([$($head:tt)*] [$($acc:tt)*] $(#[$m:meta])* $f:ident [ $n:expr ] = | $i:ident | $e:expr $(, $($rest:tt)*)?) => {
        $crate::__variables_fields!([$($head)*] [$($acc)* $(#[$m])* pub $f: Vec<u32>,] $($($rest)*)?);
    };
    ([$($head:tt)*] [$($acc:tt)*] $(#[$m:meta])* $f:ident : $t:ty [ $n:expr ] = | $i:ident | $e:expr $(, $($rest:tt)*)?) => {
        $crate::__variables_fields!([$($head)*] [$($acc)* $(#[$m])* pub $f: $t,] $($($rest)*)?);
    };
    ([$($head:tt)*] [$($acc:tt)*] $(#[$m:meta])* $f:ident : $t:ty = $e:expr $(, $($rest:tt)*)?) => {
        $crate::__variables_fields!([$($head)*] [$($acc)* $(#[$m])* pub $f: $t,] $($($rest)*)?);
    };
    ([$($head:tt)*] [$($acc:tt)*] $(#[$m:meta])* $f:ident = $e:expr $(, $($rest:tt)*)?) => {
        $crate::__variables_fields!([$($head)*] [$($acc)* $(#[$m])* pub $f: u32,] $($($rest)*)?);
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variables_body {
    ($md:ident [$($f:ident)*]) => {
        Self { $($f),* }
    };
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident [ $n:expr ] = | $i:ident | $e:expr $(, $($rest:tt)*)?) => {{
        let $f: Vec<u32> = (1..=$n).map(|$i: usize| $md.add($e)).collect();
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident : $t:ty [ $n:expr ] = | $i:ident | $e:expr $(, $($rest:tt)*)?) => {{
        let $f: $t = (1..=$n)
            .map(|$i: usize| $crate::declare::Declare::declare($e, &mut *$md))
            .collect();
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident : $t:ty = | $user_md:ident | $e:expr $(, $($rest:tt)*)?) => {{
        #[allow(unused_mut)]
        let mut $f: $t = {
            let $user_md: &mut $crate::ModelDescription = &mut *$md;
            $e
        };
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident = $e:expr $(, $($rest:tt)*)?) => {{
        let $f: u32 = $md.add($e);
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident : $t:ty = $e:expr $(, $($rest:tt)*)?) => {{
        let $f: $t = $crate::declare::Declare::declare($e, &mut *$md);
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
}

#[cfg(test)]
mod tests {
    use crate::ModelDescription;

    crate::variables! {
        /// A two-link table: per-link groups, a conditional entry, a second index, and code.
        struct Arm(modes: &[usize]) {
            torque[modes.len()] = |i| real(&format!("joint[{i}].torque"), "").input(0.0),
            tips: Vec<(u32, u32, Option<u32>)>[modes.len()] = |i| (
                real(&format!("link[{i}].tip.x"), "").output(vec![]),
                real(&format!("link[{i}].tip.y"), "").output(vec![]),
                (modes[i - 1] > 0).then(|| real(&format!("link[{i}].tip.deflection"), "").output(vec![])),
            ),
            q: Vec<Vec<u32>>[modes.len()] = |i| (1..=modes[i - 1])
                .map(|j| real(&format!("link[{i}].mode[{j}].q"), "").state_output(0.0))
                .collect::<Vec<_>>(),
            count: usize = |md| md.variables().len(),
            last = real("last", "").fixed(1.0),
        }
    }

    #[test]
    fn every_form_declares_in_entry_then_index_order() {
        let mut md = ModelDescription::new("A", "A", "");
        let a = Arm::declare(&mut md, &[0, 2]);
        assert_eq!(a.torque, vec![0, 1]);
        assert_eq!(a.tips, vec![(2, 3, None), (4, 5, Some(6))]);
        assert_eq!(a.q, vec![vec![], vec![7, 8]]);
        assert_eq!((a.count, a.last), (9, 9));
        let names: Vec<&str> = md.variables().iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names[4..7],
            ["link[2].tip.x", "link[2].tip.y", "link[2].tip.deflection"]
        );
        assert!(md.validate().is_ok());
    }
}
