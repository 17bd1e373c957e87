//! Every choice enum's names parse back to the choice of that name (the FMU's String parameters,
//! their descriptions and the error messages all use these names).

use animal_gaits::locomotion::JointOutput;
use animal_gaits::mpc::MpcSolver;
use animal_gaits::wbc::WbcSolver;
use animal_gaits::GaitChoice;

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
