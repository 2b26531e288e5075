"""The Coq proofs: the source scanner and the Print Assumptions audit (no coqc needed),
and, when ``coqc`` is on PATH, the same check as ``viewinv verify --formal`` in CI."""

import json
import re
import shutil
from pathlib import Path

import pytest

from viewinv.cli import main
from viewinv.proofs.formal import (
    ALLOWED_AXIOMS,
    COQ_DIR,
    THEOREMS,
    FormalError,
    FormalTheorem,
    TheoremResult,
    parse_assumptions,
    project_files,
    run_formal,
    scan_development,
    scan_source,
)

COQC = shutil.which("coqc")
needs_coqc = pytest.mark.skipif(
    COQC is None,
    reason="coqc is not on PATH (install Coq with `apt-get install coq`); the formal proofs "
    "are not checked in this run",
)

BAD_ADMITTED = """From Coq Require Import Reals.
Open Scope R_scope.
Lemma half_done (x : R) : x = x.
Proof. admit. Admitted.
"""

BAD_AXIOM = """From Coq Require Import Reals.
Open Scope R_scope.
Axiom everything_is_zero : forall x : R, x = 0.
Theorem uses_it (x : R) : x = 0.
Proof. apply everything_is_zero. Qed.
"""

GOOD = """(* An Axiom, admit and Admitted inside a comment (* even nested *) are harmless. *)
From Coq Require Import Reals String.
Open Scope R_scope.
Definition note := "Parameter in a string"%string.
Theorem fine (x : R) : x + 0 = x.
Proof. ring. Qed.
"""

READ_OUTPUT = """Axioms:
ClassicalDedekindReals.sig_forall_dec
  : forall P : nat -> Prop,
    (forall n : nat, {P n} + {~ P n}) ->
    {n : nat | ~ P n} + {forall n : nat, P n}
FunctionalExtensionality.functional_extensionality_dep
  : forall (A : Type) (B : A -> Type) (f g : forall x : A, B x),
    (forall x : A, f x = g x) -> f = g"""


def _project(tmp_path: Path, **files: str) -> Path:
    for name, text in files.items():
        (tmp_path / f"{name}.v").write_text(text, encoding="utf-8")
    lines = ["-R . ViewInv", *(f"{name}.v" for name in files)]
    (tmp_path / "_CoqProject").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return tmp_path


# -- no coqc needed -------------------------------------------------------


def test_scanner_refuses_admitted_and_admit():
    findings = scan_source(BAD_ADMITTED, "Bad.v")
    assert [(f.line, f.word) for f in findings] == [(4, "admit"), (4, "Admitted")]
    assert str(findings[0]) == "Bad.v:4: 'admit'"


def test_scanner_refuses_an_extra_axiom_and_parameters():
    assert [f.word for f in scan_source(BAD_AXIOM)] == ["Axiom"]
    text = "Parameter c : nat.\nParameters a b : nat.\nConjecture k : True.\nUnset  Guard Checking."
    assert [f.word for f in scan_source(text)] == [
        "Parameter",
        "Parameters",
        "Conjecture",
        "Unset Guard Checking",
    ]


def test_scanner_ignores_comments_strings_and_longer_names():
    assert scan_source(GOOD) == ()
    assert scan_source("Lemma admitted_ok : True. Proof. exact I. Qed. Check Axiomatic.") == ()


def test_the_committed_development_is_clean():
    assert scan_development(COQ_DIR) == ()
    files = project_files(COQ_DIR)
    assert files[0] == "Common.v"
    assert {t.file for t in THEOREMS} <= set(files)


def _coq_statement(theorem: FormalTheorem) -> str:
    source = (COQ_DIR / theorem.file).read_text(encoding="utf-8")
    match = re.search(rf"(?:Theorem|Corollary|Lemma)\s+{theorem.name}\b(.*?)Proof\.", source, re.S)
    assert match, f"{theorem.name} is not stated in {theorem.file}"
    return match.group(1)


def test_for_every_d_is_said_exactly_of_the_statements_about_catalogs():
    # A statement about lists of points (catalogs, data, clocks) is for every d; one about a
    # single point must not say so.
    about_lists = re.compile(
        r"\b(catalog|list|clocks|data|view_invariant|pixel_invariant|equal_pixels|visible)\b"
        r"|\w+_d\b"
    )
    for theorem in THEOREMS:
        lists = bool(about_lists.search(_coq_statement(theorem)))
        assert bool(re.search(r"\bevery d\b", theorem.statement)) == lists, theorem.name


def test_the_count_viewpoints_bridge_and_pixels_are_listed():
    names = {t.name for t in THEOREMS}
    assert {
        "exactly_d_independent",
        "invariant_gradient_in_span",
        "clock_gradients_independent",
        "viewpoints_noncolinear_d",
        "viewpoints_noncolinear_lines_d",
        "pixel_function_whole_lines",
        "pixel_invariant_factors",
    } <= names
    assert len(names) == len(THEOREMS) == 35
    assert {t.file for t in THEOREMS} == set(project_files(COQ_DIR)) - {"Common.v"}


def test_project_file_errors_name_the_problem(tmp_path):
    with pytest.raises(FormalError, match="no _CoqProject"):
        project_files(tmp_path)
    (tmp_path / "_CoqProject").write_text("-R . Other\nA.v\n", encoding="utf-8")
    with pytest.raises(FormalError, match=r"-R \. ViewInv"):
        project_files(tmp_path)
    (tmp_path / "_CoqProject").write_text("-R . ViewInv\nMissing.v\n", encoding="utf-8")
    with pytest.raises(FormalError, match=r"'Missing\.v', which is not a file"):
        project_files(tmp_path)


def test_parse_assumptions_reads_names_and_refuses_other_output():
    assert parse_assumptions(READ_OUTPUT) == (
        "ClassicalDedekindReals.sig_forall_dec",
        "FunctionalExtensionality.functional_extensionality_dep",
    )
    assert parse_assumptions("Closed under the global context\n") == ()
    with pytest.raises(FormalError, match="unexpected Print Assumptions output"):
        parse_assumptions("Error: uses_it not a defined object.")
    with pytest.raises(FormalError, match="unexpected line"):
        parse_assumptions("Axioms:\n!! strange")


def test_only_the_standard_reals_axioms_pass_the_audit():
    theorem = THEOREMS[0]
    allowed = parse_assumptions(READ_OUTPUT)
    assert TheoremResult(theorem, 1.0, allowed, READ_OUTPUT).passed
    extra = (*allowed, "Bad.everything_is_zero")
    audit = TheoremResult(theorem, 1.0, extra, "")
    assert not audit.passed
    assert audit.disallowed == ("Bad.everything_is_zero",)
    assert audit.summary == "rests on Bad.everything_is_zero"
    admitted = TheoremResult(theorem, 1.0, ("ViewInv.Bad.half_done",), "")
    assert not admitted.passed
    assert all(
        a.split(".")[-2] in {"ClassicalDedekindReals", "FunctionalExtensionality"}
        for a in ALLOWED_AXIOMS
    )


def test_verify_formal_without_coqc_says_how_to_install(monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))  # an empty folder: no coqc
    assert main(["verify", "--formal", "--max-points", "1"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and "apt-get install coq" in err and "coqc" in err


# -- with coqc: the same check as CI --------------------------------------


@pytest.fixture(scope="module")
def verify_formal_json():
    import contextlib
    import io

    before = sorted(p.name for p in COQ_DIR.iterdir())
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(["verify", "--formal", "--json", "--max-points", "1"])
    after = sorted(p.name for p in COQ_DIR.iterdir())
    return status, json.loads(buffer.getvalue()), before, after


@needs_coqc
def test_verify_formal_passes_with_only_the_standard_axioms(verify_formal_json):
    status, data, before, after = verify_formal_json
    assert status == 0
    assert after == before  # built in a temporary directory: nothing written into proofs/coq/
    checked = data["formal"]
    assert checked["passed"] is True and checked["findings"] == []
    assert checked["checked_by"].startswith("Coq ") and checked["coq_version"][0].isdigit()
    assert [t["name"] for t in checked["theorems"]] == [t.name for t in THEOREMS]
    for theorem in checked["theorems"]:
        assert theorem["passed"] and theorem["disallowed"] == []
        assert set(theorem["axioms"]) <= ALLOWED_AXIOMS
        assert theorem["print_assumptions"].startswith(("Axioms:", "Closed under"))
        assert theorem["checked_by"] == checked["checked_by"]
    assert all(f["passed"] for f in checked["files"])


@needs_coqc
def test_run_formal_refuses_an_admitted_lemma(tmp_path):
    folder = _project(tmp_path, Bad=BAD_ADMITTED)
    result = run_formal(folder, [FormalTheorem("half_done", "Bad.v", "-", "-")])
    assert not result.passed
    assert [f.word for f in result.findings] == ["admit", "Admitted"]
    (audit,) = result.theorems
    assert any(a.endswith("half_done") for a in audit.disallowed)


@needs_coqc
def test_run_formal_refuses_an_extra_axiom(tmp_path):
    folder = _project(tmp_path, Bad=BAD_AXIOM)
    result = run_formal(folder, [FormalTheorem("uses_it", "Bad.v", "-", "-")])
    assert not result.passed
    (audit,) = result.theorems
    assert any(a.endswith("everything_is_zero") for a in audit.disallowed)
    assert "everything_is_zero" in audit.output


@needs_coqc
def test_run_formal_accepts_a_clean_file_and_reports_a_broken_one(tmp_path):
    good_dir = tmp_path / "good"
    good_dir.mkdir()
    good = _project(good_dir, Good=GOOD)
    result = run_formal(good, [FormalTheorem("fine", "Good.v", "-", "-")])
    assert result.passed, result.to_json()
    broken_dir = tmp_path / "broken"
    broken_dir.mkdir()
    broken = _project(broken_dir, Broken=GOOD.replace("ring.", "reflexivity."))
    failed = run_formal(broken, [FormalTheorem("fine", "Broken.v", "-", "-")])
    assert not failed.passed
    assert not failed.files[0].passed and failed.files[0].message
    assert failed.theorems[0].error == "not checked: compilation failed"


def test_format_formal_has_one_row_per_theorem_and_names_failures():
    from viewinv.commands.verify import format_formal
    from viewinv.proofs.formal import FileResult, Finding, FormalRun

    allowed = parse_assumptions(READ_OUTPUT)
    audits = (
        TheoremResult(THEOREMS[0], 2.5, allowed, READ_OUTPUT),
        TheoremResult(THEOREMS[1], 2.5, (*allowed, "Bad.extra"), ""),
    )
    run = FormalRun(
        "8.99.0",
        (FileResult("Invariant.v", 2.5, True),),
        audits,
        (Finding("Invariant.v", 7, "admit"),),
        3.0,
    )
    text = format_formal(run)
    rows = [line for line in text.splitlines() if line.lstrip().startswith("F")]
    assert [row.split()[1] for row in rows] == [THEOREMS[0].name, THEOREMS[1].name]
    assert " PASS " in rows[0] and " FAIL " in rows[1]
    assert "checked by Coq 8.99.0" in rows[0] and "2.50" in rows[0]
    assert "formal FAILED: forbidden word at Invariant.v:7: 'admit'" in text
    assert f"formal FAILED: {THEOREMS[1].name}: rests on Bad.extra" in text
    assert text.endswith(
        "formal proofs FAILED: 1 of 2 theorems, 1 files compiled by Coq 8.99.0 (3.0 s)"
    )
    assert not run.passed and run.to_json()["findings"] == ["Invariant.v:7: 'admit'"]
