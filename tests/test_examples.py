"""The worked example of the README runs, and its CSV files work with `viewinv locate`."""

import json
import runpy
import sys
from pathlib import Path

from viewinv.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_locate_train_example_runs_and_its_files_locate_the_train(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["locate_train.py", str(tmp_path)])
    runpy.run_path(str(ROOT / "examples" / "locate_train.py"), run_name="__main__")
    capsys.readouterr()
    code = main(
        [
            "locate",
            "--catalog",
            str(tmp_path / "catalog.csv"),
            "--observations",
            str(tmp_path / "observations.csv"),
            "--line-origin",
            "0,0,1.5",
            "--line-direction",
            "1,0,0",
            "--sigma",
            "2e-4",
            "--json",
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert abs(data["position"] - 250.0) < 5 * data["sigma"]
    assert data["unmatched"] == [10, 11]
    assert [m["id"] for m in data["matches"]] == [f"B{k:02d}" for k in range(2, 12)]
