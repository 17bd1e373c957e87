"""The FMU's choice names as read from modelDescription.xml descriptions (no FMU binary needed)."""

from types import SimpleNamespace

import pytest

from animal_gaits_verify.fmu_choices import (
    CHOICE_PARAMETERS, REPOSITORY_MODEL_DESCRIPTION, check_choice, choice_names, repository_choices,
)


def test_names_are_the_words_outside_the_parentheses():
    description = "Gait source after the rise: walk (a slow gait, or a fast one), trot (fixed) or stand (hold)"
    assert choice_names(description) == ("walk", "trot", "stand")
    assert choice_names("Joint command: held (the torque)") == ("held",)


@pytest.mark.parametrize("description", ["no head here", "What: Not A Name (x)", "What: "])
def test_a_description_that_lists_no_names_is_refused(description):
    with pytest.raises(ValueError):
        choice_names(description)


def test_the_repository_model_description_lists_every_choice_with_its_start_value():
    import xml.etree.ElementTree as ET

    assert REPOSITORY_MODEL_DESCRIPTION.is_file()
    choices = repository_choices()
    assert set(choices) == set(CHOICE_PARAMETERS)
    root = ET.parse(REPOSITORY_MODEL_DESCRIPTION).getroot()
    for v in root.iter("ScalarVariable"):
        if v.get("name") in choices:
            start = v.find("String").get("start")
            assert start in choices[v.get("name")], v.get("name")


def test_an_unknown_choice_names_the_accepted_ones():
    variables = {"joint_output": SimpleNamespace(description="Joint command: held (x) or pd (y)")}
    check_choice("joint_output", "pd", variables)
    with pytest.raises(ValueError, match=r"joint_output = 'hold': expected held or pd"):
        check_choice("joint_output", "hold", variables)
