//! The names of the controller's choice enums (gait source, joint output, QP solvers), written
//! once per enum: [`named_choices`] gives it `NAMES`, `name` and `parse` from one list, which the
//! FMU's String parameters, their descriptions in modelDescription.xml and every error message
//! use.

/// `named_choices!(Enum { Variant => "name", ... })`: the enum's `NAMES` (in the order given),
/// `name(self)` and `parse(&str)`.
macro_rules! named_choices {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// The name of every choice.
            pub const NAMES: [&'static str; [$($name),+].len()] = [$($name),+];

            /// The name this choice is selected by.
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }

            /// The choice named `name` (one of [`Self::NAMES`]).
            pub fn parse(name: &str) -> Option<Self> {
                match name {
                    $($name => Some($ty::$variant),)+
                    _ => None,
                }
            }
        }
    };
}

pub(crate) use named_choices;
