"""``viewinv locate`` end to end on CSV files."""

import json

import numpy as np
import pytest

from viewinv.applications.io_csv import read_catalog_csv, read_observations_csv
from viewinv.applications.scenes import perturb_bearings, random_unit_vectors
from viewinv.cli import main
from viewinv.numeric import Line, bearing2pixel

TRUE_POSITION = 37.25
SIGMA = 1e-5


def _scene(line=None, n_catalog=400, seen=(3, 50, 121, 200, 333, 7), n_spurious=2, seed=0):
    rng = np.random.default_rng(seed)
    line = line or Line([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    rho = rng.uniform(20.0, 200.0, n_catalog)
    phi = rng.uniform(0.0, 2 * np.pi, n_catalog)
    z = rng.uniform(-500.0, 500.0, n_catalog)
    catalog = line.from_line_frame(np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1))
    bearings = perturb_bearings(catalog[list(seen)] - line.point_at(TRUE_POSITION), SIGMA, rng)
    bearings = np.concatenate(
        [bearings * rng.uniform(0.5, 20.0, (len(seen), 1)), random_unit_vectors(n_spurious, rng)]
    )
    return catalog, bearings


def _write(tmp_path, catalog, bearings, ids=None):
    ids = ids or [f"S{i:03d}" for i in range(len(catalog))]
    cat = tmp_path / "catalog.csv"
    cat.write_text(
        "id,x,y,z\n"
        + "".join(
            f"{i},{x!r},{y!r},{z!r}\n" for i, (x, y, z) in zip(ids, catalog.tolist(), strict=True)
        )
    )
    obs = tmp_path / "obs.csv"
    obs.write_text("bx,by,bz\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in bearings.tolist()))
    return str(cat), str(obs)


def run_cli(capsys, *argv):
    try:
        code = main(["locate", *argv])
    except SystemExit as exc:  # an option refused by its argparse type
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_json_output_recovers_the_truth(tmp_path, capsys):
    catalog, bearings = _scene()
    cat, obs = _write(tmp_path, catalog, bearings)
    code, out, err = run_cli(
        capsys, "--catalog", cat, "--observations", obs, "--sigma", str(SIGMA), "--json"
    )
    assert code == 0 and err == ""
    result = json.loads(out)
    assert result["located"] is True
    assert abs(result["position"] - TRUE_POSITION) < 6 * result["sigma"]
    assert result["point"] == pytest.approx([0.0, 0.0, result["position"]], abs=1e-12)
    assert [(m["observation"], m["id"]) for m in result["matches"]] == [
        (0, "S003"),
        (1, "S050"),
        (2, "S121"),
        (3, "S200"),
        (4, "S333"),
        (5, "S007"),
    ]
    assert result["unmatched"] == [6, 7]
    assert result["ambiguous"] == []
    assert all(m["residual"] < 5 * SIGMA for m in result["matches"])


def test_line_options_and_human_table(tmp_path, capsys):
    line = Line([100.0, -20.0, 5.0], [1.0, 1.0, 0.2])
    catalog, bearings = _scene(line=line, seed=3)
    cat, obs = _write(tmp_path, catalog, bearings)
    args = ["--catalog", cat, "--observations", obs, "--sigma", str(SIGMA)]
    code, out, _ = run_cli(
        capsys, *args, "--line-origin", "100,-20,5", "--line-direction", "2,2,0.4"
    )
    assert code == 0
    assert out.splitlines()[0].startswith("position 37.25")
    assert "6 of 8 observations matched, 2 unmatched, 0 ambiguous" in out
    assert "observation  id    residual (rad)" in out and "S121" in out
    assert "unmatched: 6, 7" in out
    # the default line (z axis) does not explain these bearings
    code, out, err = run_cli(capsys, *args)
    assert code == 1 and out.startswith("no position")
    assert err == (
        "viewinv locate: no position: 0 of 8 observations agree on a position, "
        "fewer than --min-matches = 2\n"
    )


def test_not_located_json_has_nulls(tmp_path, capsys):
    catalog, _ = _scene()
    cat, obs = _write(tmp_path, catalog, random_unit_vectors(3, np.random.default_rng(9)))
    code, out, _ = run_cli(
        capsys, "--catalog", cat, "--observations", obs, "--sigma", "1e-6", "--json"
    )
    result = json.loads(out)
    assert code == 1 and result["located"] is False
    assert result["position"] is None and result["point"] == [None] * 3 and result["matches"] == []
    assert result["unmatched"] == [0, 1, 2]


def test_prior_and_min_matches(tmp_path, capsys):
    catalog, bearings = _scene(seen=(3,), n_spurious=0)
    cat, obs = _write(tmp_path, catalog, bearings)
    args = ["--catalog", cat, "--observations", obs, "--sigma", str(SIGMA), "--json"]
    code, out, err = run_cli(capsys, *args)
    assert code == 1  # one bearing is not enough by default
    assert err.startswith(
        "viewinv locate: no position: 1 observation, and a fix needs 2 that agree"
    )
    assert "give --min-matches 1 to accept it (with --prior S,SIGMA" in err
    code, out, _ = run_cli(capsys, *args, "--min-matches", "1", "--prior", f"{TRUE_POSITION + 1},3")
    assert code == 0 and json.loads(out)["matches"] == [
        {"observation": 0, "id": "S003", "residual": pytest.approx(0.0, abs=5 * SIGMA)}
    ]


@pytest.mark.parametrize(
    ("catalog_text", "message"),
    [
        ("", "catalog.csv: the file is empty, expected the header id,x,y,z"),
        (
            "name,x,y,z\nA,1,2,3\n",
            "catalog.csv:1: missing column id (the header must name id, x, y, z in any order; "
            "got 'name,x,y,z')",
        ),
        (
            "id,x,y\nA,1,2\n",
            "catalog.csv:1: missing column z (the header must name id, x, y, z in any order; "
            "got 'id,x,y')",
        ),
        ("id,x,y,z,X\nA,1,2,3,4\n", "catalog.csv:1: column x appears 2 times"),
        ("id,x,y,z\n", "catalog.csv: no catalog rows after the header id,x,y,z"),
        ("id,x,y,z\nA,1,2,3\nB,1,2\n", "catalog.csv:3: expected 4 fields (id,x,y,z), got 3"),
        ("id,x,y,z\nA,1,2,3\n\nB,1,abc,3\n", "catalog.csv:4: field y is not a number: 'abc'"),
        ("id,x,y,z\nA,1,2,nan\n", "catalog.csv:2: field z must be finite, got 'nan'"),
        ("id,x,y,z\nA,1,2,3\nA,4,5,6\n", "catalog.csv:3: id 'A' repeats the id of line 2"),
        ("id,x,y,z\n,1,2,3\n", "catalog.csv:2: field id is empty"),
    ],
)
def test_bad_catalog_files(tmp_path, capsys, catalog_text, message):
    cat = tmp_path / "catalog.csv"
    cat.write_text(catalog_text)
    obs = tmp_path / "obs.csv"
    obs.write_text("bx,by,bz\n1,0,0\n")
    code, out, err = run_cli(capsys, "--catalog", str(cat), "--observations", str(obs))
    assert code == 2 and out == ""
    assert err == f"viewinv locate: error: {tmp_path / message}\n"


@pytest.mark.parametrize(
    ("obs_text", "message"),
    [
        (
            "bx,by\n1,0\n",
            "obs.csv:1: missing column bz (the header must name bx, by, bz in any order; "
            "got 'bx,by')",
        ),
        ("bx,by,bz\n1,0,0\n0,0,0\n", "obs.csv:3: bearing must be non-zero, got 0,0,0"),
        ("bx,by,bz\n1,0,0\n1,inf,0\n", "obs.csv:3: field by must be finite, got 'inf'"),
        ("bx,by,bz\n1,0,0,4\n", "obs.csv:2: expected 3 fields (bx,by,bz), got 4"),
        ("\ufeffbx, by , bz\n\n1, 0, 0\n1,2,x\n", "obs.csv:4: field bz is not a number: 'x'"),
    ],
)
def test_bad_observation_files(tmp_path, capsys, obs_text, message):
    cat = tmp_path / "catalog.csv"
    cat.write_text("id,x,y,z\nA,1,2,3\n")
    obs = tmp_path / "obs.csv"
    obs.write_text(obs_text, encoding="utf-8")
    code, out, err = run_cli(capsys, "--catalog", str(cat), "--observations", str(obs))
    assert code == 2 and out == ""
    assert err == f"viewinv locate: error: {tmp_path / message}\n"


def test_missing_and_undecodable_files(tmp_path, capsys):
    obs = tmp_path / "obs.csv"
    obs.write_text("bx,by,bz\n1,0,0\n")
    code, _, err = run_cli(
        capsys, "--catalog", str(tmp_path / "none.csv"), "--observations", str(obs)
    )
    assert (
        code == 2
        and err
        == f"viewinv locate: error: {tmp_path / 'none.csv'}: no such file (the catalog CSV)\n"
    )
    bad = tmp_path / "latin.csv"
    bad.write_bytes(b"id,x,y,z\n\xe9,1,2,3\n")
    code, _, err = run_cli(capsys, "--catalog", str(bad), "--observations", str(obs))
    assert code == 2 and err.startswith(f"viewinv locate: error: {bad}: not UTF-8 text")


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--sigma", "0", "argument --sigma: must be finite and positive, got '0'"),
        ("--sigma", "abc", "argument --sigma: must be a number, got 'abc'"),
        (
            "--line-origin",
            "1,2",
            "argument --line-origin: must be 3 finite numbers X,Y,Z, got '1,2'",
        ),
        ("--line-direction", "0,0,0", "argument --line-direction: must be non-zero, got [0, 0, 0]"),
        (
            "--line-direction",
            "1,nan,0",
            "argument --line-direction: must be 3 finite numbers X,Y,Z, got '1,nan,0'",
        ),
        ("--prior", "5", "argument --prior: must be 2 finite numbers N,N, got '5'"),
        (
            "--prior",
            "5,-1",
            "argument --prior: must be a finite position and a finite positive sigma, got '5,-1'",
        ),
        (
            "--min-matches",
            "0",
            "argument --min-matches: must be a positive integer, got '0'",
        ),
    ],
)
def test_bad_options(tmp_path, capsys, option, value, message):
    cat, obs = _write(tmp_path, *_scene())
    code, out, err = run_cli(capsys, "--catalog", cat, "--observations", obs, option, value)
    assert code == 2 and out == ""
    assert err == f"viewinv locate: error: {message}\n"


def test_columns_are_found_by_name_in_any_order_and_others_ignored(tmp_path):
    cat = tmp_path / "catalog.csv"
    cat.write_text("Z, id ,mag,x,y\n3,A,5.5,1,2\n\n6,B,7.0,4,5\n")
    table = read_catalog_csv(cat)
    assert table.ids == ("A", "B") and table.lines == (2, 4)
    assert table.points.tolist() == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
    obs = tmp_path / "obs.csv"
    obs.write_text("t,bz,by,bx\n0.5,3,2,1\n")
    assert read_observations_csv(obs).tolist() == [[1.0, 2.0, 3.0]]


def test_readers_return_read_only_arrays(tmp_path):
    cat, obs = _write(tmp_path, *_scene())
    table = read_catalog_csv(cat)
    bearings = read_observations_csv(obs)
    assert len(table.ids) == 400 and table.points.shape == (400, 3) and bearings.shape == (8, 3)
    assert not table.points.flags.writeable and not bearings.flags.writeable


@pytest.mark.parametrize("sigma", ["0.015", "0.05", "0.1"])
def test_noise_too_large_for_the_train_is_not_located_not_a_crash(capsys, sigma):
    """The crash of issue 10: an empty re-check at sigma 0.015 to 0.1 on the train's files."""
    code, out, err = run_cli(
        capsys,
        "--catalog",
        "examples/train/catalog.csv",
        "--observations",
        "examples/train/observations.csv",
        "--line-origin",
        "0,0,1.5",
        "--line-direction",
        "1,0,0",
        "--sigma",
        sigma,
    )
    assert code == 1 and out.startswith("no position: ")
    assert err.startswith("viewinv locate: no position: ") and err.count("\n") == 1


def test_false_match_probability_in_table_and_json(tmp_path, capsys):
    catalog, bearings = _scene()
    cat, obs = _write(tmp_path, catalog, bearings)
    args = ["--catalog", cat, "--observations", obs, "--sigma", str(SIGMA)]
    code, out, _ = run_cli(capsys, *args)
    assert code == 0 and out.splitlines()[2].startswith("false-match probability ")
    code, out, _ = run_cli(capsys, *args, "--json")
    result = json.loads(out)
    assert 0 <= result["false_match_probability"] < 1e-3 and result["max_false_match"] == 1e-3
    assert result["reason"] == "" and result["catalog_on_line"] is None


def test_catalog_points_on_the_line_are_reported_and_skipped(tmp_path, capsys):
    catalog, bearings = _scene()
    catalog[[5, 9]] = [[0.0, 0.0, 12.0], [0.0, 0.0, -40.0]]  # on the z axis
    cat, obs = _write(tmp_path, catalog, bearings)
    args = ["--catalog", cat, "--observations", obs, "--sigma", str(SIGMA)]
    code, out, err = run_cli(capsys, *args, "--json")
    assert code == 0
    assert err == (
        f"viewinv locate: skipped 2 catalog points on the line, which have no invariant "
        f"(first: id S005, {cat}:7)\n"
    )
    assert json.loads(out)["catalog_on_line"] == {"count": 2, "first_id": "S005", "first_line": 7}


@pytest.mark.parametrize("value", ["0", "1.5", "nan", "x"])
def test_bad_max_false_match(tmp_path, capsys, value):
    cat, obs = _write(tmp_path, *_scene())
    code, out, err = run_cli(
        capsys, "--catalog", cat, "--observations", obs, "--max-false-match", value
    )
    assert code == 2 and out == ""
    assert (
        err
        == "viewinv locate: error: argument --max-false-match: must be a probability in (0, 1], "
        f"got {value!r}\n"
    )


def test_help_says_columns_are_found_by_name(capsys):
    with pytest.raises(SystemExit):
        main(["locate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "any order; other columns such as mag are ignored" in out and "--max-false-match" in out


# --------------------------------------------------------------------------- pixels and frames

K_TEXT = "800,0,320,0,800,240,0,0,1"
ROLL = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # camera +z along the line


def _ahead(catalog, position, count, rng):
    """``count`` catalog rows well in front of a camera at ``position`` looking along +z."""
    rows = np.flatnonzero(catalog[:, 2] - position > 50.0)
    return rng.choice(rows, count, replace=False)


def _pixels(catalog, rows, position, rng, K):
    true = catalog[rows] - [0.0, 0.0, position]
    uv, in_front = bearing2pixel(perturb_bearings(true, SIGMA, rng), K, ROLL)
    assert in_front.all()
    return uv


def test_pixels_through_K_and_T_from_flags_or_a_file(tmp_path, capsys):
    rng = np.random.default_rng(4)
    catalog, _ = _scene()
    K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    uv = _pixels(catalog, _ahead(catalog, TRUE_POSITION, 8, rng), TRUE_POSITION, rng, K)
    cat, _ = _write(tmp_path, catalog, np.ones((1, 3)))
    obs = tmp_path / "pixels.csv"
    obs.write_text("u,v\n" + "".join(f"{u!r},{v!r}\n" for u, v in uv.tolist()))
    args = ["--catalog", cat, "--observations", str(obs), "--sigma", str(SIGMA), "--pixels"]
    flags = ["--K", K_TEXT, "--T", ",".join(map(repr, ROLL.ravel().tolist()))]
    code, out, err = run_cli(capsys, *args, *flags, "--json")
    result = json.loads(out)
    assert code == 0 and err == "" and len(result["matches"]) == 8
    assert abs(result["position"] - TRUE_POSITION) < 6 * result["sigma"]
    camera = tmp_path / "camera.toml"
    camera.write_text(f"K = {K.tolist()}\nT = {ROLL.tolist()}\n")
    code, out, _ = run_cli(capsys, *args, "--camera", str(camera), "--json")
    assert code == 0 and json.loads(out)["position"] == result["position"]


@pytest.mark.parametrize(
    ("flags", "camera_text", "message"),
    [
        (
            ["--K", "800,0,320,1,800,240,0,0,1"],
            None,
            "--K: K must be upper triangular (Eq. 7), got K[1, 0] = 1",
        ),
        (["--T", "1,0,0,0,1,0,0,0,2"], None, "--T: T must be a rotation (max |T^T T - I| <= atol"),
        (
            [],
            "K = [[800, 0, 320], [0, 800, 240], [0, 0, 1]]\nT = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n",
            "camera.toml: T must be a proper rotation (det T = +1), got det T = -1",
        ),
        (
            [],
            "K = [[800, 0, 320], [0, 800, 240]]\nT = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n",
            "camera.toml: K must be a 3x3 matrix of numbers, row by row",
        ),
        ([], "K = [[800, 0, 320], [0, 800, 240], [0, 0, 1]]\n", "camera.toml: missing key T"),
        ([], "K = [[800, 0, 320], [0, 800, 240], [0, 0, 1]\n", "camera.toml: not a TOML file: "),
        (["--K", K_TEXT], None, "--pixels needs the camera: --camera FILE, or both --K and --T"),
    ],
)
def test_bad_cameras_are_one_line_and_exit_2(tmp_path, capsys, flags, camera_text, message):
    cat, _ = _write(tmp_path, *_scene())
    obs = tmp_path / "pixels.csv"
    obs.write_text("u,v\n320,240\n330,250\n")
    args = ["--catalog", cat, "--observations", str(obs), "--pixels"]
    if camera_text is not None:
        camera = tmp_path / "camera.toml"
        camera.write_text(camera_text)
        args += ["--camera", str(camera)]
    elif "--K" not in flags:
        args += ["--K", K_TEXT]
    if "--T" not in flags and camera_text is None and "needs the camera" not in message:
        args += ["--T", "1,0,0,0,1,0,0,0,1"]
    code, out, err = run_cli(capsys, *args, *flags)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert message in err and "Traceback" not in err


def _frames_file(tmp_path, catalog, positions, rng, name="frames.csv"):
    rows = []
    for frame, position in enumerate(positions, start=1):
        seen = _ahead(catalog, position, 6, rng)
        bearings = perturb_bearings(catalog[seen] - [0.0, 0.0, position], SIGMA, rng)
        rows += [f"{frame},{x!r},{y!r},{z!r}\n" for x, y, z in bearings.tolist()]
    path = tmp_path / name
    path.write_text("frame,bx,by,bz\n" + "".join(rows))
    return str(path)


def test_a_sequence_of_frames_is_tracked_one_row_each(tmp_path, capsys):
    rng = np.random.default_rng(5)
    catalog, _ = _scene()
    positions = [TRUE_POSITION + 3.0 * k for k in range(4)]
    cat, _ = _write(tmp_path, catalog, np.ones((1, 3)))
    obs = _frames_file(tmp_path, catalog, positions, rng)
    args = ["--catalog", cat, "--observations", obs, "--sigma", str(SIGMA), "--motion", "5"]
    code, out, err = run_cli(capsys, *args, "--json", "--unit", "m")
    documents = json.loads(out)
    assert code == 0 and err == "" and [d["frame"] for d in documents] == [1, 2, 3, 4]
    for d, position in zip(documents, positions, strict=True):
        assert d["verdict"] == "located" and abs(d["position"] - position) < 6 * d["sigma"]
        assert d["unit"] == "m"
    code, out, _ = run_cli(capsys, *args)
    lines = out.splitlines()
    assert lines[0] == "positions in catalog units along the line; 4 frames"
    assert [line.split()[:2] for line in lines[3:]] == [[str(f), "located"] for f in range(1, 5)]


def test_each_fix_is_the_prior_of_the_next_frame(tmp_path, capsys):
    """A second frame of one bearing is located only with the first frame's fix as its prior."""
    rng = np.random.default_rng(6)
    catalog, _ = _scene()
    cat, _ = _write(tmp_path, catalog, np.ones((1, 3)))
    first = perturb_bearings(
        catalog[list(_ahead(catalog, TRUE_POSITION, 8, rng))] - [0, 0, TRUE_POSITION], SIGMA, rng
    )
    single = perturb_bearings(
        catalog[[int(_ahead(catalog, TRUE_POSITION + 0.5, 1, rng)[0])]]
        - [0, 0, TRUE_POSITION + 0.5],
        SIGMA,
        rng,
    )
    obs = tmp_path / "frames.csv"
    obs.write_text(
        "frame,bx,by,bz\n"
        + "".join(f"1,{x!r},{y!r},{z!r}\n" for x, y, z in first.tolist())
        + "".join(f"2,{x!r},{y!r},{z!r}\n" for x, y, z in single.tolist())
    )
    args = ["--catalog", cat, "--observations", str(obs), "--sigma", str(SIGMA)]
    args += ["--motion", "1", "--min-matches", "1", "--json"]
    code, out, _ = run_cli(capsys, *args)
    documents = json.loads(out)
    assert (
        code == 0
        and abs(documents[1]["position"] - (TRUE_POSITION + 0.5)) < 6 * documents[1]["sigma"]
    )


@pytest.mark.parametrize(
    ("text", "extra", "message"),
    [
        (
            "frame,bx,by,bz\n2,0,0,1\n1,0,1,1\n",
            ["--motion", "1"],
            "frames.csv:3: frame 1 after frame 2: the rows must come in ascending order of frame",
        ),
        ("frame,bx,by\n1,0,0\n", ["--motion", "1"], "frames.csv:1: missing column bz"),
        (
            "frame,bx,by,bz\nx,0,0,1\n",
            ["--motion", "1"],
            "frames.csv:2: field frame is not an integer: 'x'",
        ),
        (
            "frame,bx,by,bz\n1,0,0,1\n2,0,1,1\n",
            [],
            "frames.csv has 2 frames (a frame column): give --motion S",
        ),
    ],
)
def test_bad_frame_files_are_one_line_naming_the_file_and_line(
    tmp_path, capsys, text, extra, message
):
    cat, _ = _write(tmp_path, *_scene())
    obs = tmp_path / "frames.csv"
    obs.write_text(text)
    code, out, err = run_cli(capsys, "--catalog", cat, "--observations", str(obs), *extra)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err
