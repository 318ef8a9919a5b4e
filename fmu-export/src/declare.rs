//! Declaring an FMU's variables once: the [`variables!`](crate::variables) macro and the
//! constructors its entries use.
//!
//! Each entry of `variables!` is `name = <variable>,` (one variable, its value reference a
//! `u32` field) or `name[count] = |i| <variable>,` (one variable per `i` in `1..=count`, a
//! `Vec<u32>` field), where `<variable>` starts from [`real`], [`integer`] or [`boolean`] and
//! chains the [`ScalarVariable`] builder: `.input(start)`, `.output(dependencies)`,
//! `.state_output(start)`, `.derivative_of(state, dependencies)`, `.fixed(start)`,
//! `.tunable(start)`, `.calculated_parameter()`, `.unit(..)`, `.min(..)`, `.max(..)`,
//! `.positive()`. Entries may use the references declared above them (dependencies, the
//! state of a derivative). The macro writes a struct of the value references and its
//! `declare(md, ...)`, which adds the variables to a [`ModelDescription`] in entry order:
//! value references are the order of declaration, so appending entries keeps the old ones.

pub use model_description::{BaseUnit, ModelDescription, ScalarVariable, Value};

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
    ($md:ident [$($acc:ident)*] $(#[$m:meta])* $f:ident = $e:expr $(, $($rest:tt)*)?) => {{
        let $f: u32 = $md.add($e);
        $crate::__variables_body!($md [$($acc)* $f] $($($rest)*)?)
    }};
}
