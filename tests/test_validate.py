"""The one validation layer (``numeric/_validate.py``): its checks, and that nothing goes around it.

The core and its applications refuse bad arguments with these helpers only,
so each condition has one wording; the command line's argument types
(``commands/_args.py``) ask the same ``*_problem`` functions.
"""

import argparse
import ast
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from viewinv.applications.demos import run_demo
from viewinv.applications.plotting import check_plot_path, figure_path_problem
from viewinv.applications.scenes import (
    interstellar_scene,
    perturb_bearings,
    random_unit_vectors,
    runway_beacons,
    runway_lights,
    runway_scene,
    train_beacons,
    train_scene,
)
from viewinv.applications.stars import (
    StarCatalog,
    StarTable,
    parallax2position,
    radec2unit,
    select_stars,
)
from viewinv.commands import _args
from viewinv.errors import ClaimError, TooLargeError, ViewinvError
from viewinv.numeric import (
    Z_AXIS,
    BruteForceIndex,
    CircularIndex,
    KVectorIndex,
    Line,
    angle_difference,
    bearing2invariant,
    catalog2invariant,
    identify_and_locate,
    invariant_sigma,
    invariant_windows,
    orthonormal_basis,
    position_crb,
    prepare_catalog,
    refine_position,
    wrap_interval,
)
from viewinv.numeric._validate import (
    EPS,
    as_bool,
    as_choice,
    as_finite,
    as_integer,
    as_interval,
    as_pair,
    as_positive,
    as_prior,
    as_probability,
    as_real,
    as_seed,
    as_vectors,
    as_weights,
    bool_problem,
    choice_problem,
    direction_problem,
    interval_problem,
    prior_problem,
    probability_problem,
    readonly,
    real_problem,
    seed_problem,
)
from viewinv.proofs.exact import vector_identity_check
from viewinv.proofs.settings import max_points_problem, validate_max_points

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
                where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name
                found.append(f"{where}:{node.lineno}")
    return found


#: Every package whose refusals must be ViewinvErrors.  Errors of other kinds
#: stay: AssertionError guards that cannot fire in symbolic/model.py and
#: symbolic/closure.py; ZeroDivisionError for a division by zero in the exact
#: arithmetic of symbolic/count.py and symbolic/flintfield.py (as Python's own
#: numbers); RuntimeError in commands/derive.py (caught there, one line).
PACKAGES = ("numeric", "applications", "symbolic", "proofs", "src/viewinv")


def test_no_package_raises_a_plain_value_or_type_error():
    files = [path for package in PACKAGES for path in sorted((ROOT / package).rglob("*.py"))]
    assert len(files) > 40
    assert all(any(p.is_relative_to(ROOT / package) for p in files) for package in PACKAGES)
    assert [hit for path in files for hit in _plain_raises(path)] == []


def test_the_guard_sees_a_plain_raise(tmp_path):
    path = tmp_path / "plain.py"
    path.write_text("def f(x):\n    if x:\n        raise TypeError(x)\n    raise ValueError(x)\n")
    assert sorted(_plain_raises(path)) == ["plain.py:3", "plain.py:4"]


# --- the review's follow-up: inputs that escaped as numpy's errors or were silently wrong

RNG_MESSAGE = (
    "rng must be a numpy.random.Generator (numpy.random.default_rng(seed)) or RandomState, got int"
)
SEED_MESSAGE = "seed must be an integer >= 0, got {}"
SEED_KIND_MESSAGE = (
    "seed must be an integer >= 0, a numpy Generator, SeedSequence or BitGenerator, or None, got {}"
)
BOUNDS_MESSAGE = (
    "interval bounds must be numbers with lo < inf and hi > -inf, or both NaN (no interval), "
    "got lo=nan, hi=1.0 at query 0"
)
SIGNED_MESSAGE = "signed must be True or False, got 'no'"
POINTS = np.array([[1.0, 0.0, 5.0], [0.0, 2.0, 3.0], [-1.0, -1.0, 8.0]])


def _one_star() -> StarCatalog:
    table = StarTable(
        hip=[1, 2], ra=[0.1, 2.0], dec=[0.2, -0.5], parallax=[100.0, 50.0],
        parallax_error=[1.0, 1.0], magnitude=[1.0, 2.0],
    )  # fmt: skip
    return select_stars(table)


REVIEW_CASES = [
    (lambda: train_scene(seed=-1), SEED_MESSAGE.format(-1)),
    (lambda: train_scene(seed=1.5), SEED_KIND_MESSAGE.format(1.5)),
    (lambda: runway_scene(seed=-1), SEED_MESSAGE.format(-1)),
    (lambda: runway_scene(seed="7"), SEED_KIND_MESSAGE.format("'7'")),
    (lambda: interstellar_scene(_one_star(), seed=-1), SEED_MESSAGE.format(-1)),
    (lambda: interstellar_scene(_one_star(), seed=True), SEED_KIND_MESSAGE.format(True)),
    (lambda: run_demo("train", seed=-1), SEED_MESSAGE.format(-1)),
    (lambda: run_demo("runway", seed=1.5), SEED_KIND_MESSAGE.format(1.5)),
    (lambda: train_beacons(pole_offsets=(1,)), "pole_offsets must be a pair of finite positive numbers, got (1,)"),
    (lambda: train_beacons(pole_offsets=(4.0, -1.0)), "pole_offsets must be a pair of finite positive numbers, got (4.0, -1.0)"),
    (lambda: runway_beacons(elevations=(0.1,)), "elevations must be a pair of finite numbers, got (0.1,)"),
    (lambda: runway_beacons(elevations=(0.0, 2.0)), "elevations must be (low, high) with -pi/2 < low < high < pi/2, got (0.0, 2.0)"),
    (lambda: runway_beacons(lateral=(150.0, np.nan)), "lateral must be a pair of finite positive numbers, got (150.0, nan)"),
    (lambda: runway_beacons(length=-1.0), "length must be finite and positive, got -1.0"),
    (lambda: random_unit_vectors(-1, np.random.default_rng(0)), "n must be an integer >= 0, got -1"),
    (lambda: random_unit_vectors(1.5, np.random.default_rng(0)), "n must be an integer >= 0, got 1.5"),
    (lambda: random_unit_vectors(2, 0), RNG_MESSAGE),
    (lambda: perturb_bearings([[0.0, 0.0, 1.0]], 1e-3, 0), RNG_MESSAGE),
    (lambda: radec2unit([1, 2], [1, 2, 3]), "ra and dec must have broadcastable shapes, got (2,) and (3,)"),
    (lambda: parallax2position([1, 2], [1, 2, 3], [1.0, 1.0]), "ra and dec must have broadcastable shapes, got (2,) and (3,)"),
    (lambda: angle_difference([1, 2], [1, 2, 3]), "a and b must have broadcastable shapes, got (2,) and (3,)"),
    (lambda: position_crb(np.ones((2, 3, 3)), [1.0, 2.0, 3.0], 1e-3), "points and position must have broadcastable shapes, got (2,) and (3,)"),
    (lambda: refine_position(POINTS - [0.0, 0.0, 1.0], POINTS, Z_AXIS, 1e-3, s0=[1.0, 2.0]), "s0 must be a scalar or broadcastable to the frames' shape (), got shape (2,)"),
    (lambda: wrap_interval(np.nan, 1.0), BOUNDS_MESSAGE),
    (lambda: BruteForceIndex([0.5]).query(np.nan, 1.0), BOUNDS_MESSAGE),
    (lambda: KVectorIndex([0.5]).query(np.nan, 1.0), BOUNDS_MESSAGE),
    (lambda: identify_and_locate(POINTS - [0.0, 0.0, 1.0], POINTS, signed="no"), SIGNED_MESSAGE),
    (lambda: identify_and_locate(POINTS - [0.0, 0.0, 1.0], prepare_catalog(POINTS), signed="no"), SIGNED_MESSAGE),
    (lambda: prepare_catalog(POINTS, signed="no"), SIGNED_MESSAGE),
    (lambda: catalog2invariant(POINTS, signed="no"), SIGNED_MESSAGE),
    (lambda: bearing2invariant(POINTS, signed=2), "signed must be True or False, got 2"),
    (lambda: vector_identity_check("Eq. 9", "(9)", [1], [1, 2]), "Eq. 9: both sides must have the same number of components, got vectors of lengths 1 and 2"),
]  # fmt: skip


def test_the_proof_helpers_refuse_with_a_claim_error():
    with pytest.raises(ClaimError):
        vector_identity_check("Eq. 9", "(9)", [1], [1, 2])


def test_what_the_new_checks_accept_still_works():
    a = train_scene(seed=np.int64(3), position=300.0)
    b = train_scene(seed=3, position=300.0)
    assert np.array_equal(a.bearings, b.bearings)
    assert train_scene(seed=None, position=300.0).position == 300.0
    assert random_unit_vectors(np.int64(2), np.random.default_rng(0)).shape == (2, 3)
    assert random_unit_vectors(0, np.random.default_rng(0)).shape == (0, 3)
    assert len(runway_beacons(n_beacons=0)[0]) == 0
    assert prepare_catalog(POINTS, signed=np.bool_(False)).signed is False
    assert radec2unit([0.0, 1.0], 0.0).shape == (2, 3)
    assert seed_problem(np.random.default_rng(0)) is None  # default_rng takes a Generator too
    # both bounds NaN: an observation without an invariant, no candidates (identify relies on it)
    assert BruteForceIndex([0.5]).query_batch([np.nan], [np.nan]).counts.tolist() == [0]
    assert KVectorIndex([0.5]).query(-np.inf, 0.0).tolist() == [0]


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        (None, None), (0, None), (np.uint8(5), None), (-1, "must be an integer >= 0, got -1"),
        (np.int64(-2), "must be an integer >= 0, got -2"),
        (2.0, SEED_KIND_MESSAGE.format(2.0).removeprefix("seed ")),
        (False, SEED_KIND_MESSAGE.format(False).removeprefix("seed ")),
        (np.bool_(True), SEED_KIND_MESSAGE.format(True).removeprefix("seed ")),
        ([1, 2], SEED_KIND_MESSAGE.format([1, 2]).removeprefix("seed ")),
        (np.random.SeedSequence, SEED_KIND_MESSAGE.format(np.random.SeedSequence).removeprefix("seed ")),
    ],
)  # fmt: skip
def test_seed_problem_takes_none_or_a_non_negative_integer(value, reason):
    assert seed_problem(value) == reason
    if reason is not None:
        with pytest.raises(ViewinvError) as err:
            as_seed(value)
        assert str(err.value) == f"seed {reason}"


@pytest.mark.parametrize(
    "make",
    [
        lambda: np.random.default_rng(5),
        lambda: np.random.SeedSequence(5),
        lambda: np.random.PCG64(5),
    ],
    ids=["Generator", "SeedSequence", "BitGenerator"],
)
def test_the_numpy_seed_objects_pass_through_unchanged(make):
    seed = make()
    assert seed_problem(seed) is None and as_seed(seed) is seed
    # all three start the stream of default_rng(5), so the scene is the one of seed 5
    scene = train_scene(seed=make(), position=300.0)
    assert np.array_equal(scene.bearings, train_scene(seed=5, position=300.0).bearings)


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        (True, None), (np.bool_(False), None), (np.array(True), None),
        (1, None), (0, None), (np.int8(1), None), (np.array(0), None),
        (2, "must be True or False, got 2"), (-1, "must be True or False, got -1"),
        (1.0, "must be True or False, got 1.0"), (np.array(2), "must be True or False, got 2"),
        (None, "must be True or False, got None"), ("no", "must be True or False, got 'no'"),
    ],
)  # fmt: skip
def test_bool_problem_takes_booleans_and_the_integers_0_and_1(value, reason):
    assert bool_problem(value) == reason


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        ((0.0, 0.0, 0.0), "must be non-zero, got [0, 0, 0]"),
        ((1.0, np.inf, 0.0), "must be three finite numbers, got [1, inf, 0]"),
        ((1.0, 0.0), "must be three finite numbers, got shape (2,)"),
        ("up", "must be three finite numbers, got 'up'"),
        ((0.0, 0.0, 1e-300), None),
    ],
)
def test_direction_problem_is_the_line_s_check(value, reason):
    assert direction_problem(value) == reason
    if reason is not None and reason.startswith("must be non-zero"):
        with pytest.raises(
            ViewinvError, match=r"^line direction must be non-zero, got \[0, 0, 0\]$"
        ):
            Line((0.0, 0.0, 0.0), value)


@pytest.mark.parametrize("value", [0, 1, 50, 400, 401, 10_000, 2.0, True])
def test_max_points_has_one_statement_of_its_bounds(value):
    reason = max_points_problem(value)
    if reason is None:
        assert validate_max_points(value) == value
        assert _args.max_points(str(value)) == value
        return
    kind = ViewinvError if reason.startswith("must") else TooLargeError
    with pytest.raises(kind) as err:
        validate_max_points(value)
    assert str(err.value) == f"max_points {reason}"
    if isinstance(value, int) and not isinstance(value, bool):
        with pytest.raises(argparse.ArgumentTypeError) as typed:
            _args.max_points(str(value))
        assert str(typed.value) == reason.replace(str(value), repr(str(value)))


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("x.gif", "must end in .png, .svg or .pdf, got 'x.gif'"),
        ("figure", "must end in .png, .svg or .pdf, got 'figure'"),
        (
            "/nonexistent/dir/x.png",
            "must be in an existing directory, got '/nonexistent/dir/x.png'",
        ),
    ],
)
def test_figure_path_type_gives_the_plotting_check_s_reason(text, reason):
    assert figure_path_problem(text) == reason
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.figure_path(text)
    assert str(err.value) == reason
    with pytest.raises(ViewinvError) as err:
        check_plot_path(text)
    assert str(err.value) == f"a figure path {reason}"


def test_figure_path_in_an_existing_directory_passes(tmp_path):
    assert _args.figure_path(str(tmp_path / "fig.PDF")) == str(tmp_path / "fig.PDF")
    assert figure_path_problem("fig.png") is None  # the working directory


def test_the_seed_and_direction_types_reuse_the_library_checks():
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.seed("-3")
    assert str(err.value) == seed_problem(-3).replace("-3", "'-3'")
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.direction("0,0,0")
    assert str(err.value) == direction_problem((0.0, 0.0, 0.0))
    assert _args.direction("1,0,0") == (1.0, 0.0, 0.0)


SWEEP_CASES = [
    (lambda: orthonormal_basis("abc"), "n must be an array of real numbers, got dtype <U3"),
    (lambda: CircularIndex([0.1]).query("a", 1.0), "query bounds must be an array of real numbers, got dtype <U1"),
    (lambda: BruteForceIndex([0.1]).query_batch(["a"], [1.0]), "query bounds must be an array of real numbers, got dtype <U1"),
    (lambda: invariant_windows(POINTS, POINTS, 1e-3), "catalog must be a Catalog (prepare_catalog), got ndarray"),
    (lambda: identify_and_locate(POINTS - [0.0, 0.0, 1.0], POINTS, line="z"), "line must be a viewinv Line, got str"),
    (lambda: catalog2invariant(POINTS, "z"), "line must be a viewinv Line, got str"),
    (lambda: bearing2invariant(POINTS, None), "line must be a viewinv Line, got NoneType"),
    (lambda: invariant_sigma(POINTS, 1e-3, "z"), "line must be a viewinv Line, got str"),
    (lambda: refine_position(POINTS - [0.0, 0.0, 1.0], POINTS, "z", 1e-3), "line must be a viewinv Line, got str"),
    (lambda: position_crb(POINTS, 0.0, 1e-3, line="z"), "line must be a viewinv Line, got str"),
    (lambda: select_stars(POINTS), "table must be a StarTable, got ndarray"),
]  # fmt: skip


SECOND_REVIEW_CASES = [
    (lambda: as_pair({1.0, 2.0}, "lateral"), "lateral must be a pair of finite numbers, got {1.0, 2.0} (a set has no order)"),
    (lambda: as_pair({"a": 1, "b": 2}, "lateral"), "lateral must be a pair of finite numbers, got {'a': 1, 'b': 2} (a dict is a mapping, not a sequence)"),
    (lambda: as_pair("12", "lateral"), "lateral must be a pair of finite numbers, got '12'"),
    (lambda: as_interval(frozenset({1.0, 2.0}), "view"), "view must be (near, far) with 0 <= near < far, got frozenset({1.0, 2.0}) (a frozenset has no order)"),
    (lambda: as_prior({5.0, 1.0}), "prior must be a pair (position, sigma), got {1.0, 5.0} (a set has no order)"),
    (lambda: as_pair(iter([1.0]), "lateral"), "lateral must be a pair of finite numbers, got (1.0,)"),
    (lambda: runway_beacons(lateral=(10**400, 40.0)), "lateral must be a pair of finite positive numbers, got (100000000000000000...0000000000000000000, 40.0)"),
    (lambda: as_real(10**400, "sigma"), "sigma must be finite, got an integer of 401 digits"),
    (lambda: as_real(-(10**400), "length", positive=True), "length must be finite and positive, got an integer of 401 digits"),
    (lambda: as_real(Fraction(10**400), "sigma"), "sigma must be finite, got a Fraction beyond the float range"),
    (lambda: as_probability(10**400, "p"), "p must be a probability in (0, 1], got 100000000000000000...0000000000000000000"),
    (lambda: Line(origin=(0, 0, 0), direction=[[1], [1, 2], 0]), "line direction must be an array of real numbers of one shape, got [[1], [1, 2], 0]"),
    (lambda: Line(origin=[[0], [0, 0], 0], direction=(0, 0, 1)), "line origin must be an array of real numbers of one shape, got [[0], [0, 0], 0]"),
    (lambda: as_vectors([[1, 2, 3], [1, 2]], "bearings"), "bearings must be an array of real numbers of one shape, got [[1, 2, 3], [1, 2]]"),
    (lambda: as_bool(np.array(3), "signed"), "signed must be True or False, got 3"),
    (lambda: as_bool(1.0, "signed"), "signed must be True or False, got 1.0"),
    (lambda: random_unit_vectors(2, np.random.Generator), RNG_MESSAGE.replace("got int", "got type")),
]  # fmt: skip


def test_a_ragged_direction_is_not_three_numbers():
    assert (
        direction_problem([[1], [1, 2], 0]) == "must be three finite numbers, got [[1], [1, 2], 0]"
    )


def test_an_iterator_pair_is_read_once():
    assert as_pair(iter([1, 2]), "p") == (1.0, 2.0)
    assert as_pair((x for x in (4, 4.5)), "pole_offsets", positive=True) == (4.0, 4.5)
    assert as_interval(iter([10, 200]), "view") == (10.0, 200.0)
    assert as_prior(iter([5.0, 0.5])) == (5.0, 0.5)
    assert as_pair(np.array([1.0, 2.0]), "p") == (1.0, 2.0)


@pytest.mark.parametrize("flag", [1, 0, np.int64(1), np.uint8(0), True, np.bool_(False)])
def test_signed_takes_0_and_1_as_it_used_to(flag):
    bearings = POINTS - [0.0, 0.0, 1.0]
    expected = bearing2invariant(bearings, Z_AXIS, signed=bool(flag))
    assert np.array_equal(bearing2invariant(bearings, Z_AXIS, signed=flag), expected)
    assert prepare_catalog(POINTS, signed=flag).signed is bool(flag)
    fix = identify_and_locate(bearings, POINTS, signed=flag, sigma=1e-6, min_matches=1)
    same = identify_and_locate(bearings, POINTS, signed=bool(flag), sigma=1e-6, min_matches=1)
    assert fix.catalog_index.tolist() == same.catalog_index.tolist() == [0, 1, 2]
    assert fix.position == same.position and fix.reason == same.reason == ""


def test_a_legacy_random_state_draws_what_it_would_draw_itself():
    # random_unit_vectors and perturb_bearings only call standard_normal(size)
    u = random_unit_vectors(3, np.random.RandomState(4))
    v = np.random.RandomState(4).standard_normal((3, 3))
    assert np.allclose(u, v / np.linalg.norm(v, axis=-1, keepdims=True), rtol=0, atol=4 * EPS)
    ell = perturb_bearings(np.tile([0.0, 0.0, 1.0], (5, 1)), 1e-3, np.random.RandomState(4))
    assert np.allclose(np.linalg.norm(ell, axis=-1), 1.0, rtol=0, atol=4 * EPS)
    ell_again = perturb_bearings(np.tile([0.0, 0.0, 1.0], (5, 1)), 1e-3, np.random.RandomState(4))
    assert np.array_equal(ell, ell_again)


def test_the_direction_type_shows_its_own_message_for_text_that_is_not_three_numbers():
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.direction("1,2")
    assert str(err.value) == "must be 3 finite numbers X,Y,Z, got '1,2'"
    with pytest.raises(argparse.ArgumentTypeError) as err:
        _args.direction("up")
    assert str(err.value) == "must be 3 finite numbers X,Y,Z, got 'up'"


@pytest.mark.parametrize(("call", "message"), REVIEW_CASES + SWEEP_CASES + SECOND_REVIEW_CASES)
def test_inputs_the_review_and_its_sweep_found_are_refused_by_name(call, message):
    with pytest.raises(ViewinvError) as err:
        call()
    assert str(err.value) == message
