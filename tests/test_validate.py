"""The one validation layer (``numeric/_validate.py``): its checks, and that nothing goes around it.

The core and its applications refuse bad arguments with these helpers only,
so each condition has one wording; the command line's argument types
(``commands/_args.py``) ask the same ``*_problem`` functions.
"""

import argparse
import ast
from pathlib import Path

import numpy as np
import pytest

from viewinv.applications.scenes import runway_lights, train_beacons, train_scene
from viewinv.applications.stars import StarTable
from viewinv.commands import _args
from viewinv.errors import ViewinvError
from viewinv.numeric import prepare_catalog
from viewinv.numeric._validate import (
    as_choice,
    as_finite,
    as_integer,
    as_interval,
    as_positive,
    as_prior,
    as_real,
    as_weights,
    choice_problem,
    interval_problem,
    prior_problem,
    probability_problem,
    readonly,
    real_problem,
)

ROOT = Path(__file__).resolve().parent.parent

SCALAR_CASES = [
    # (call, value, the reason it gives, or None when accepted)
    (lambda v: real_problem(v), np.float64(np.nan), "must be finite, got nan"),
    (lambda v: real_problem(v), np.array(2.5), None),
    (lambda v: real_problem(v), True, "must be a number, got True"),
    (lambda v: real_problem(v, positive=True), np.int64(0), "must be finite and positive, got 0"),
    (lambda v: real_problem(v, non_negative=True), 0.0, None),
    (lambda v: real_problem(v, non_negative=True), -0.5, "must be finite and non-negative, got -0.5"),
    (lambda v: probability_problem(v), "0.5", "must be a probability in (0, 1], got '0.5'"),
    (lambda v: probability_problem(v), 1.0, None),
    (lambda v: interval_problem(v), (0.0, 0.0), "must be (near, far) with 0 <= near < far, got (0.0, 0.0)"),
    (lambda v: interval_problem(v), (0.0, np.inf), "must be (near, far) with 0 <= near < far, got (0.0, inf)"),
    (lambda v: interval_problem(v), 3.0, "must be (near, far) with 0 <= near < far, got 3.0"),
    (lambda v: interval_problem(v), (-1.0, 2.0), "must be (near, far) with 0 <= near < far, got (-1.0, 2.0)"),
    (lambda v: prior_problem(v), (1.0, 2.0, 3.0), "must be a pair (position, sigma), got (1.0, 2.0, 3.0)"),
    (lambda v: prior_problem(v), (np.nan, 1.0), "must be a finite position and a finite positive sigma, got (nan, 1.0)"),
    (lambda v: prior_problem(v), np.array([4.0, 0.5]), None),
    (lambda v: choice_problem(v, ("nan", "raise")), ["nan"], "must be one of ('nan', 'raise'), got ['nan']"),
    (lambda v: choice_problem(v, ("nan", "raise")), "raise", None),
]  # fmt: skip


@pytest.mark.parametrize(("call", "value", "reason"), SCALAR_CASES)
def test_each_scalar_check_states_the_condition_and_the_value(call, value, reason):
    assert call(value) == reason


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: as_real("1", "sigma"), "sigma must be a number, got '1'"),
        (lambda: as_integer(2.0, "n", minimum=0), "n must be an integer >= 0, got 2.0"),
        (
            lambda: as_interval((2, 1), "heights", low="low", high="high"),
            "heights must be (low, high)",
        ),
        (lambda: as_prior(5.0), "prior must be a pair (position, sigma), got 5.0"),
        (lambda: as_choice(None, "index", ["sorted"]), "index must be one of ['sorted'], got None"),
    ],
)
def test_the_as_functions_raise_the_reason_with_the_argument_name(call, message):
    with pytest.raises(ViewinvError) as err:
        call()
    assert str(err.value).startswith(message)


def test_accepted_values_come_back_as_plain_python_numbers():
    assert as_interval(np.array([1, 5]), "view") == (1.0, 5.0)
    assert type(as_interval(np.array([1, 5]), "view")[0]) is float
    assert as_prior(np.array([4.0, 0.5])) == (4.0, 0.5)
    assert as_real(np.array(2.5), "x") == 2.5 and type(as_real(np.float32(2), "x")) is float


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: as_finite([[0.0, 1.0], [np.nan, 2.0]], "s0"), "s0 must be finite, got s0[1, 0] = nan"),
        (lambda: as_finite(np.inf, "s0"), "s0 must be finite, got inf"),
        (lambda: as_positive(-2.0, "sigma", (3,)), "sigma must be finite and positive, got -2.0"),
        (lambda: as_positive([1.0, 0.0, 1.0], "sigma", (3,)), "sigma must be finite and positive, got sigma[1] = 0"),
        (lambda: as_positive([1.0, 1.0], "sigma", (3,)), "sigma must be broadcastable to shape (3,), got shape (2,)"),
        (lambda: as_positive(0.0, "sigma", (3,), per="bearing", at="bearing"), "sigma must be finite and positive, got 0.0 at bearing 0"),
        (lambda: as_weights([1.0, 1.0], "w", (3,), per="point", at="row"), "w must be a scalar or one value per point (3), got shape (2,)"),
        (lambda: as_weights("a", "w", (3,)), "w must be an array of real numbers, got dtype <U1"),
    ],
)  # fmt: skip
def test_array_checks_name_the_first_bad_entry(call, message):
    with pytest.raises(ViewinvError) as err:
        call()
    assert str(err.value) == message


def test_the_three_array_checks_accept_exactly_what_their_condition_says():
    x = np.array([-1.0, 0.0, 2.0, np.inf, np.nan])
    for k, value in enumerate(x):
        finite, positive, non_negative = np.isfinite(value), value > 0, value >= 0
        for check, ok in (
            (lambda v: as_finite(v, "x"), finite),
            (lambda v: as_positive(v, "x", (1,)), finite and positive),
            (lambda v: as_weights(v, "x", (1,)), finite and non_negative),
        ):
            if ok:
                assert check(x[k : k + 1]).tolist() == [value]
            else:
                with pytest.raises(ViewinvError):
                    check(x[k : k + 1])


def test_readonly_copies_and_freezes():
    source = np.array([1, 2, 3])
    frozen = readonly(source, np.float64)
    source[0] = 7
    assert frozen.tolist() == [1.0, 2.0, 3.0] and not frozen.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        frozen[0] = 0.0


def test_the_command_line_types_give_the_library_s_reason_for_the_typed_text():
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.prior("3,0")
    assert str(err.value) == "must be a finite position and a finite positive sigma, got '3,0'"
    assert str(err.value).removesuffix("'3,0'") == prior_problem((3.0, 0.0)).removesuffix(
        "(3.0, 0.0)"
    )
    with pytest.raises(argparse.ArgumentTypeError, match="must be 2 finite numbers N,N, got '3'"):
        _args.prior("3")
    assert _args.prior("-2.5,1e-3") == (-2.5, 1e-3)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: prepare_catalog([[1.0, 0.0, 0.0]], index=["sorted"]), "index must be one of"),
        (lambda: train_beacons(heights=(1.0, np.inf)), "heights must be (low, high) with 0 <= low"),
        (lambda: train_beacons(heading="east"), "heading must be a number, got 'east'"),
        (lambda: train_scene(view=(1.0, 2.0, 3.0)), "view must be (near, far) with 0 <= near"),
        (lambda: runway_lights(light_height=np.nan), "light_height must be finite, got nan"),
        (
            lambda: StarTable(hip=["a"], ra=[0.0], dec=[0.0], parallax=[1.0], parallax_error=[1.0], magnitude=[1.0]),
            "star table column hip must be an array of integers, got dtype <U1",
        ),
        (
            lambda: StarTable(hip=[1], ra=["x"], dec=[0.0], parallax=[1.0], parallax_error=[1.0], magnitude=[1.0]),
            "star table column ra must be an array of real numbers, got dtype <U1",
        ),
    ],
)  # fmt: skip
def test_inputs_that_once_escaped_as_plain_errors_are_refused_by_name(call, message):
    with pytest.raises(ViewinvError) as err:
        call()
    assert str(err.value).startswith(message)


def _plain_raises(path: Path) -> list[str]:
    """``file:line`` of each ``raise ValueError(...)``/``raise TypeError(...)`` in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            name = getattr(node.exc.func, "id", None)
            if name in {"ValueError", "TypeError"}:
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


def test_the_core_and_the_applications_raise_no_plain_value_or_type_error():
    files = sorted((ROOT / "numeric").glob("*.py")) + sorted((ROOT / "applications").glob("*.py"))
    assert len(files) > 10
    assert [hit for path in files for hit in _plain_raises(path)] == []
