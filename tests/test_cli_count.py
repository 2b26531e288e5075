"""``viewinv count``: presets, files written from the documented format, and bad input."""

import json

import pytest

from viewinv.cli import main
from viewinv.symbolic.presets import PRESETS, get_preset


def run(capsys, *argv):
    """Exit status, stdout and stderr of ``viewinv count ARGV`` (argparse's refusals exit)."""
    try:
        code = main(["count", *argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_json_has_the_documented_keys(capsys):
    code, out, _ = run(capsys, "line", "--points", "4", "--json")
    assert code == 0
    data = json.loads(out)
    for key in (
        "scenario",
        "points",
        "count",
        "upper_bound",
        "lower_bound",
        "certified",
        "method",
        "seconds",
    ):
        assert key in data
    assert (data["scenario"], data["points"], data["count"]) == ("line", 4, 4)
    assert data["upper_bound"] == data["lower_bound"] == 4 and data["certified"] is True


def test_certificate_point_is_printed_on_request(capsys):
    _, out, _ = run(capsys, "line", "-d", "2", "--json", "--certificate")
    point = json.loads(out)["closure"]["point"]
    assert len(point["coordinates"]) == 2 and len(point["coordinates"][0]) == 3
    assert len(point["unknowns"]) == 1


def test_certificate_point_is_in_the_plain_output_too(capsys):
    _, out, _ = run(capsys, "line", "-d", "2", "--json", "--certificate")
    point = json.loads(out)["closure"]["point"]
    code, plain, _ = run(capsys, "line", "-d", "2", "--certificate")
    assert code == 0
    (r,) = point["unknowns"]
    assert f"unknowns: r = {r}" in plain
    for i, values in enumerate(point["coordinates"], 1):
        assert f"point {i:<5} (x, y, z) = ({', '.join(map(str, values))})" in plain
    _, without, _ = run(capsys, "line", "-d", "2")
    assert str(r) not in without


def test_human_output_names_count_bounds_method_and_certificate(capsys):
    code, out, _ = run(capsys, "three-views")
    assert code == 0
    assert "invariants    0   certified" in out
    assert "upper bound   0   = N - rank 9" in out
    assert "lie-closure" in out and "certificate" in out


def test_list_names_every_preset(capsys):
    code, out, _ = run(capsys, "--list")
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == len(PRESETS)
    for line, (name, preset) in zip(lines, PRESETS.items(), strict=True):
        assert line.split()[0] == name
        assert f"  {preset.formula}  " in line
        assert line.endswith(get_preset(name).description)


NEW_USER_FILE = """
name = "camera on a line with an unknown focal length"
coordinates = ["x", "y", "z"]
points = 5

[[view]]
unknowns = ["r", "f"]
measurements = ["f*x/(z - r)", "f*y/(z - r)"]

[[invariant]]
catalog = "x/y"
measured = "m1/m2"
"""


def test_a_file_written_from_the_format_gives_the_right_count(tmp_path, capsys):
    path = tmp_path / "focal.toml"
    path.write_text(NEW_USER_FILE)
    code, out, _ = run(capsys, str(path), "--json")
    data = json.loads(out)
    assert code == 0
    assert (data["count"], data["lower_bound"], data["certified"]) == (5, 5, True)


def test_points_option_overrides_the_file(tmp_path, capsys):
    path = tmp_path / "focal.toml"
    path.write_text(NEW_USER_FILE)
    _, out, _ = run(capsys, str(path), "--points", "2", "--json")
    assert json.loads(out)["count"] == 2


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = ["sin(x)"]',
            "view 1, measurements[0]: function calls are not allowed: 'sin(x)'",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = ["x + q"]',
            "view 1, measurements[0]: undeclared name (declared: x): 'q'",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = ["x**10**10"]',
            "exponent must be an integer literal: '10**10'",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = []',
            "view 1: measurements must be a non-empty list",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = ["__import__(\'os\')"]',
            "function calls are not allowed",
        ),
        ('coordinates = ["x"]', "at least one [[view]]"),
        ('coordinates = ["x", "x"]\n[[view]]\nmeasurements = ["x"]', "repeated name(s) ['x']"),
        ('coordinates = ["x"]\nviews = 1', "unknown field(s) ['views']"),
        (
            'coordinates = ["x"]\npoints = 0\n[[view]]\nmeasurements = ["x"]',
            "points must be a positive integer, got 0",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nunknowns = ["r"]\nmeasurements = ["x", "2"]',
            "view 1, measurements[1]: '2' is a constant",
        ),
        (
            'coordinates = ["x"]\n[[view]]\nmeasurements = ["x"]\n[[invariant]]\ncatalog = "x"',
            "needs both 'catalog' and 'measured'",
        ),
        ('coordinates = ["x"\n', "not valid TOML"),
    ],
)
def test_bad_files_give_one_line_naming_file_field_and_text(tmp_path, capsys, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    code, out, err = run(capsys, str(path))
    assert code == 2 and out == ""
    assert err.startswith(f"viewinv count: error: {path}")
    assert message in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_points_zero_and_huge_are_refused(capsys):
    code, _, err = run(capsys, "line", "--points", "0")
    assert code == 2
    assert (
        err == "viewinv count: error: argument --points/-d: must be a positive integer, got '0'\n"
    )
    code, _, err = run(capsys, "line", "--points", "100000000")
    assert code == 2 and "more than the limit" in err


def test_missing_file_and_unknown_preset(tmp_path, capsys):
    code, _, err = run(capsys, str(tmp_path / "nope.toml"))
    assert code == 2 and "cannot read scenario file" in err
    code, _, err = run(capsys, "no-such-preset")
    assert code == 2 and "neither a preset" in err


def test_a_wrong_candidate_is_rejected_and_the_count_is_not_certified(tmp_path, capsys):
    path = tmp_path / "wrong.toml"
    path.write_text(NEW_USER_FILE.replace('catalog = "x/y"', 'catalog = "x/z"'))
    code, out, _ = run(capsys, str(path), "--json", "--no-search")
    data = json.loads(out)
    assert code == 0
    assert data["count"] == 5 and data["lower_bound"] == 0 and data["certified"] is False
    assert data["invariants"]["rejected"] == ["invariant 1"]
    # With the search (the default) the wrong candidate stays rejected, and the
    # search's own invariants certify the count.
    code, out, _ = run(capsys, str(path), "--json")
    data = json.loads(out)
    assert data["invariants"]["rejected"] == ["invariant 1"]
    assert data["lower_bound"] == 5 and data["certified"] is True
    assert data["invariants"]["origins"] == {"invariant 1": "file", "I1": "search"}


@pytest.mark.parametrize(
    ("path", "count"),
    [
        ("examples/line.toml", 3),
        ("examples/line-unknown-focal.toml", 4),
        ("examples/plane-observer.toml", 0),
        ("examples/line-unknown-roll.toml", 3),
    ],
)
def test_shipped_examples(capsys, path, count):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    _, out, _ = run(capsys, str(root / path), "--json")
    assert json.loads(out)["count"] == count


def test_a_directory_is_refused_with_a_plain_message(tmp_path, capsys):
    code, _, err = run(capsys, str(tmp_path))
    assert (
        code == 2
        and err.strip() == f"viewinv count: error: {tmp_path}: is a directory, not a scenario file"
    )


def test_a_constant_candidate_does_not_raise_the_lower_bound(tmp_path, capsys):
    path = tmp_path / "constant.toml"
    path.write_text(
        NEW_USER_FILE.replace(
            'catalog = "x/y"\nmeasured = "m1/m2"', 'catalog = "1"\nmeasured = "1"'
        )
    )
    _, out, _ = run(capsys, str(path), "--json", "--no-search")
    data = json.loads(out)
    assert data["lower_bound"] == 0 and data["invariants"]["rejected"] == ["invariant 1"]


def test_an_unknown_no_measurement_uses_is_pointed_out(tmp_path, capsys):
    path = tmp_path / "unused.toml"
    path.write_text(
        'coordinates = ["x", "y"]\n[[view]]\nunknowns = ["r"]\nmeasurements = ["x/y"]\n'
    )
    code, out, _ = run(capsys, str(path))
    assert code == 0 and "note          unknown(s) r appear in no measurement" in out


def test_three_views_show_the_factored_determinant(capsys):
    _, out, _ = run(capsys, "three-views")
    assert "determinant   of D, D', ... per point (Eq. 21) = -6*x - y + 3*z;" in out
    _, out, _ = run(capsys, "three-views-colinear", "--json")
    assert json.loads(out)["determinant"] == "0"
    _, out, _ = run(capsys, "line", "--json")
    assert json.loads(out)["determinant"] is None
