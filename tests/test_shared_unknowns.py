"""Shared unknowns (``shared = [...]``): grammar, refusals, and what is counted."""

import pytest
import sympy

from viewinv.cli import main
from viewinv.errors import ScenarioError
from viewinv.symbolic.count import count_invariants
from viewinv.symbolic.scenario import scenario_from_dict

FRAME = {"unknowns": ["r", "f"], "measurements": ["f*x/(z - r)", "f*y/(z - r)"]}


def frames(shared, views=(FRAME, FRAME), **extra):
    data = {"coordinates": ["x", "y", "z"], "view": list(views), **extra}
    if shared is not None:
        data["shared"] = shared
    return scenario_from_dict(data, "frames.toml")


def test_views_sharing_an_unknown_become_one_view_with_one_symbol_for_it():
    s = frames(["f"])
    (view,) = s.views
    assert [u.name for u in view.unknowns] == ["r", "f", "r'"]
    assert len(view.measurements) == 4
    x, z, f, r2 = sympy.symbols("x z f r'")
    assert view.measurements[2] == f * x / (z - r2)
    assert s.shared == ("f",) and s.groups == ((1, 2),)


def test_without_shared_the_views_stay_apart_and_their_unknowns_primed():
    s = frames(None)
    assert [[u.name for u in v.unknowns] for v in s.views] == [["r", "f"], ["r'", "f'"]]
    assert s.groups == ()


def test_only_the_views_that_share_are_merged():
    other = {"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}
    s = frames(["f"], views=(FRAME, other, FRAME))
    assert s.groups == ((1, 3), (2,))
    assert [len(v.measurements) for v in s.views] == [4, 2]


def test_sharing_means_measured_together_and_the_count_says_what_it_counts():
    # Apart: only what each frame sees alone (the clocking angles); together, sharing f, the
    # catalog up to a shift and a scale of z and a scale of (x, y).
    assert count_invariants(frames(None), 3, search=False).upper_bound == 3
    assert count_invariants(frames(["f"]), 3, search=False).upper_bound == 6


@pytest.mark.parametrize(
    ("shared", "message"),
    [
        (["g"], "frames.toml: shared: 'g' is not an unknown of any view"),
        (["x"], "frames.toml: shared: 'x' is a coordinate; only unknowns of views can be shared"),
        ("f", "frames.toml: shared must be a list of names, got 'f'"),
        (["f", "f"], "frames.toml: shared: repeated name(s) ['f']"),
        (["m1"], "'m1' is reserved"),
    ],
)
def test_misused_shared_names_are_one_line_errors(shared, message):
    with pytest.raises(ScenarioError) as err:
        frames(shared)
    assert message in str(err.value)


def test_a_name_shared_by_one_view_only_is_refused():
    other = {"unknowns": ["r"], "measurements": ["x/(z - r)", "y/(z - r)"]}
    with pytest.raises(ScenarioError) as err:
        frames(["f"], views=(FRAME, other))
    assert str(err.value) == (
        "frames.toml: shared: 'f' is an unknown of view 1 only; a shared unknown takes one value "
        "in several views, so list it in the unknowns of at least two"
    )


def test_a_shared_constant_is_refused():
    with pytest.raises(ScenarioError, match="'c' is a constant"):
        frames(["c"], constants={"c": 2})


def test_the_count_prints_which_views_are_measured_together(capsys):
    assert main(["count", "examples/line-two-frames-shared-focal.toml", "-d", "2"]) == 0
    out = capsys.readouterr().out
    assert (
        "shared        f: views 1, 2 of the file are measured together (one view of the count)"
        in out
    )
    assert "invariants    5   certified" in out
