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

#[cfg(test)]
mod tests {
    use crate::controller::GaitChoice;
    use crate::locomotion::JointOutput;
    use crate::mpc::MpcSolver;
    use crate::wbc::WbcSolver;

    fn round_trips<T: Copy + PartialEq + std::fmt::Debug>(
        names: &[&str],
        name: fn(T) -> &'static str,
        parse: fn(&str) -> Option<T>,
    ) {
        for n in names {
            let choice = parse(n).unwrap_or_else(|| panic!("{n} does not parse"));
            assert_eq!(name(choice), *n);
        }
        assert_eq!(parse("none of them"), None);
    }

    #[test]
    fn every_name_parses_to_the_choice_of_that_name() {
        round_trips(&GaitChoice::NAMES, GaitChoice::name, GaitChoice::parse);
        round_trips(&JointOutput::NAMES, JointOutput::name, JointOutput::parse);
        round_trips(&MpcSolver::NAMES, MpcSolver::name, MpcSolver::parse);
        round_trips(&WbcSolver::NAMES, WbcSolver::name, WbcSolver::parse);
        assert_eq!(GaitChoice::NAMES, ["stand", "trot", "motion_matching"]);
        assert_eq!(JointOutput::IntegratedPd.name(), "pd");
    }
}
