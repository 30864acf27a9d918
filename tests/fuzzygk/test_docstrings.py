"""fuzzygk.docstrings: the shared parameter entries land at the head of Parameters."""

import inspect

import pytest

from fuzzygk.comparison.baselines import prm, rrt
from fuzzygk.comparison.baselines.hybrid_astar import hybrid_astar
from fuzzygk.comparison.peers import ompl_plan
from fuzzygk.docstrings import PARAMETERS, insert_parameters, shared_parameters


def _parameters(func):
    """The lines of ``func``'s Parameters section, in its cleaned docstring (Python 3.13's
    compiler strips the common indentation that earlier versions keep)."""
    lines = inspect.cleandoc(func.__doc__).split("\n")
    i = lines.index("Parameters")
    out = []
    for line in lines[i + 2 :]:
        if not line.strip():
            break
        out.append(line)
    return out


@pytest.mark.parametrize("func", [prm, rrt, ompl_plan])
def test_disc_planners_document_grid_start_goal_radius_first(func):
    head = "\n".join(PARAMETERS[n] for n in ("grid", "start, goal", "radius")).split("\n")
    params = _parameters(func)
    assert params[: len(head)] == head
    assert params[len(head)].startswith(("seed", "planner"))


def test_hybrid_astar_then_its_own_parameters():
    params = _parameters(hybrid_astar)
    assert params[:4] == (PARAMETERS["grid"] + "\n" + PARAMETERS["start, goal"]).split("\n")
    assert params[4] == "robot : fuzzygk.robot.Robot"


def test_insert_keeps_the_heading_indent_and_the_rest():
    doc = "Title.\n\n  Parameters\n  ----------\n  x : int\n      The x.\n"
    out = insert_parameters(doc, ["a : float\n    The a."])
    head = "Title.\n\n  Parameters\n  ----------\n"
    want = head + "  a : float\n      The a.\n  x : int\n      The x.\n"
    assert out == want


def test_unknown_name_and_missing_section_are_errors():
    with pytest.raises(KeyError):
        shared_parameters("nope")

    def undocumented():
        """No sections here."""

    with pytest.raises(ValueError, match="no Parameters section"):
        shared_parameters("grid")(undocumented)


def test_no_docstring_is_left_alone():
    def bare():
        pass

    assert shared_parameters("grid")(bare) is bare
    assert bare.__doc__ is None
