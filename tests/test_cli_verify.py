"""``viewinv verify``: table, JSON schema, progress on a terminal only, exit status."""

import dataclasses
import io
import json

import pytest
import sympy

from viewinv import proofs
from viewinv.cli import main
from viewinv.proofs import CLAIMS
from viewinv.proofs.claim_catalog_angle import catalog_angle_certificate

REDUCED = 3  # the default claims, with claim 1 checked for d = 1..3 only


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_verify_runs_the_default_claims_and_prints_a_table(capsys):
    assert main(["verify", "--max-points", str(REDUCED)]) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    header = next(line for line in lines if line.startswith("#  claim"))
    assert header.split() == ["#", "claim", "equations", "result", "seconds", "evidence"]
    rows = [line for line in lines if line[:1].isdigit()]
    assert [row.split()[0] for row in rows] == [str(c.number) for c in CLAIMS]
    assert all(" PASS " in row for row in rows)
    assert f"all {len(CLAIMS)} claims passed" in out
    assert err == ""  # not a terminal: no progress bar


def test_verify_json_schema(capsys):
    assert main(["verify", "--json", "--max-points", "2"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    data = json.loads(out)
    assert set(data) == {
        "viewinv",
        "claims_registered",
        "passed",
        "max_points",
        "seconds",
        "claims",
    }
    assert data["passed"] is True and data["max_points"] == 2
    assert data["claims_registered"] == len(data["claims"]) == len(CLAIMS)
    keys = {
        "number": int,
        "key": str,
        "title": str,
        "claim": str,
        "equations": str,
        "method": str,
        "passed": bool,
        "summary": str,
        "seconds": float,
        "checks": list,
        "tables": list,
        "argument": list,
        "illustration": str,
    }
    for claim in data["claims"]:
        assert set(claim) == set(keys)
        for key, kind in keys.items():
            assert isinstance(claim[key], kind), (claim["key"], key)
        for check in claim["checks"]:
            assert set(check) == {"name", "equation", "passed", "evidence"}
            assert check["passed"] is True
        for table in claim["tables"]:
            assert set(table) == {"title", "columns", "rows"}
            assert all(len(row) == len(table["columns"]) for row in table["rows"])
    assert [c["number"] for c in data["claims"]] == list(range(1, len(CLAIMS) + 1))


def test_verify_exits_non_zero_when_a_claim_fails(capsys, monkeypatch):
    x, y = sympy.symbols("x y")
    (catalog,) = [c for c in CLAIMS if c.key == "catalog-angle"]
    wrong = dataclasses.replace(catalog, run=lambda d: catalog_angle_certificate(tan_theta=x / y))
    monkeypatch.setattr(proofs, "CLAIMS", (wrong,))
    assert main(["verify", "--max-points", "1"]) == 1
    out, _ = capsys.readouterr()
    assert " FAIL " in out
    assert (
        "claim 2 FAILED: -p^T i / p^T j = the catalog formula (Eq. 24): residual -2*x/y (not 0)"
        in out
    )
    assert "1 of 1 claims FAILED" in out
    assert main(["verify", "--json", "--max-points", "1"]) == 1
    assert json.loads(capsys.readouterr().out)["passed"] is False


def test_progress_bar_goes_to_a_terminal_only(capsys, monkeypatch):
    monkeypatch.setattr(proofs, "CLAIMS", CLAIMS[1:3])
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert main(["verify", "--max-points", "1"]) == 0
    text = terminal.getvalue()
    assert "verify [" in text and "0/2 claim 2 (catalog-angle)" in text and "2/2 done" in text
    assert text.endswith("\r")  # the bar is cleared at the end
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert main(["verify", "--json", "--max-points", "1"]) == 0
    assert terminal.getvalue() == ""


@pytest.mark.parametrize("command", ["verify", "derive"])
@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("0", "argument --max-points: must be a positive integer, got '0'"),
        ("many", "argument --max-points: must be a positive integer, got 'many'"),
        ("100000", "argument --max-points: '100000' is more than the limit 400"),
    ],
)
def test_bad_max_points_is_one_line_and_exit_2(capsys, tmp_path, command, value, message):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--max-points", value, *(["--out", str(tmp_path)] * (command == "derive"))])
    assert exit_info.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"viewinv {command}: error: {message}\n"
    assert not any(tmp_path.iterdir())  # refused before anything ran or was written
