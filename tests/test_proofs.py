"""Every claim of viewinv.proofs passes, and every claim fails when fed a wrong input."""

import ast
import dataclasses
import gc
import importlib
import re
import types
import weakref
from pathlib import Path

import pytest
import sympy

from viewinv import proofs
from viewinv.errors import ClaimError, TooLargeError, ViewinvError
from viewinv.proofs import CLAIMS, Certificate, Check, Claim, Table, run_all, settings
from viewinv.proofs.claim import collect_claims
from viewinv.proofs.claim_bearing_angle import bearing_angle_certificate
from viewinv.proofs.claim_catalog_angle import catalog_angle_certificate
from viewinv.proofs.claim_dlt import dlt_certificate, eq35_terms
from viewinv.proofs.claim_independence import independence_certificate
from viewinv.proofs.claim_lie_algebra import lie_algebra_certificate
from viewinv.proofs.claim_literature import literature_certificate
from viewinv.proofs.claim_nonlinear_paths import nonlinear_paths_certificate
from viewinv.proofs.claim_viewpoints import viewpoints_certificate
from viewinv.proofs.document import render_markdown, render_tex
from viewinv.proofs.exact import identity_check, rank_check, residual
from viewinv.proofs.notation import prose2markdown
from viewinv.proofs.settings import validate_max_points
from viewinv.symbolic.closure import EvaluationPoint, TemplateEvaluator
from viewinv.symbolic.derivation import Derivation
from viewinv.symbolic.model import build_model
from viewinv.symbolic.presets import get_preset

ROOT = Path(__file__).resolve().parents[1]
x, y, z, r = sympy.symbols("x y z r")
SMALL = 4  # points checked one by one in these tests; the default run uses 50


@pytest.fixture(scope="module")
def small_run():
    return run_all(SMALL)


def test_every_claim_passes_at_small_max_points(small_run):
    assert small_run.passed
    assert (
        [c.number for c in small_run.certificates]
        == [c.number for c in CLAIMS]
        == list(range(1, len(CLAIMS) + 1))
    )
    for cert, claim in zip(small_run.certificates, CLAIMS, strict=True):
        assert cert.passed, [(c.name, c.evidence) for c in cert.failed]
        assert (cert.number, cert.key, cert.title, cert.equations) == (
            claim.number,
            claim.key,
            claim.title,
            claim.equations,
        )
        assert cert.checks and all(isinstance(c, Check) for c in cert.checks)
        assert cert.seconds >= 0
        assert cert.claim.endswith(".")


def test_claim_1_table_has_rank_2d_plus_1_for_every_d(small_run):
    (table,) = small_run.certificates[0].tables
    assert [row[0] for row in table.rows] == list(range(1, SMALL + 1))
    for d, n, eq18, closure, dense, upper, lower, certified, _seed in table.rows:
        assert (n, eq18, closure, dense, upper, lower, certified) == (
            3 * d + 1,
            2 * d + 1,
            2 * d + 1,
            2 * d + 1,
            d,
            d,
            True,
        )


def test_claim_1_structural_checks_name_the_paper_identities(small_run):
    names = [c.name for c in small_run.certificates[0].checks]
    assert "[D, d/dr] = d/dz" in names
    assert "D - (z - r) d/dz = x d/dx + y d/dy" in names
    assert "brackets between different points vanish" in names
    assert "one-point matrix of d/dz, X, d/dr has rank 3" in names


# -- the checks can fail: one wrong input per claim ------------------------

WRONG_INPUTS = {
    "claim 1, D without the observer": (
        lambda: lie_algebra_certificate(2, generator=Derivation({x: x, y: y, z: z}, "D")),
        "[D, d/dr] = d/dz",
    ),
    "claim 2, tan(theta) = x/y": (
        lambda: catalog_angle_certificate(tan_theta=x / y),
        "-p^T i / p^T j = the catalog formula",
    ),
    "claim 3, a non-orthogonal attitude": (
        lambda: bearing_angle_certificate(attitude=sympy.diag(1, 2, 1)),
        "-u^T H^{-T} i / u^T H^{-T} j = the catalog formula (symbolic K, Cayley T)",
    ),
    "claim 4, z/y is not invariant": (
        lambda: independence_certificate(2, catalog=z / y),
        "the image formula equals the catalog formula for every r",
    ),
    "claim 4, a constant is not independent": (
        lambda: independence_certificate(2, catalog=sympy.Integer(1), measured=sympy.Integer(1)),
        "one-point gradient has rank 1 over Q(x, y, z)",
    ),
    "claim 5, colinear viewpoints given as generic": (
        lambda: viewpoints_certificate(2, viewpoints=((0, 0, 0), (0, 0, 1), (0, 0, 2))),
        "generic viewpoints: D, D', D'' have rank 3 (no invariant)",
    ),
    "claim 6, a tilted straight path": (
        lambda: nonlinear_paths_certificate(2, paths={"tilted": (("t",), ("t", "2*t", "3*t"))}),
        "tilted: engine count 0 for d = 1..2",
    ),
    "claim 7, Eq. 35 with the sign flipped": (
        lambda: dlt_certificate(
            2, eq35=lambda ell, p: (-eq35_terms(ell, p)[0], eq35_terms(ell, p)[1])
        ),
        "numerator term: Eq. 34 = Eq. 35",
    ),
    "claim 8, 2d - 2 for the unknown attitude": (
        lambda: literature_certificate(
            2, expected={"fixed-camera-unknown-attitude": lambda d: 2 * d - 2}
        ),
        "fixed-camera-unknown-attitude: certified count = the given formula for d = 1..2",
    ),
}


def test_every_claim_has_a_wrong_input():
    numbers = {int(re.match(r"claim (\d+), ", case).group(1)) for case in WRONG_INPUTS}
    assert numbers == {c.number for c in CLAIMS}


@pytest.mark.parametrize("case", list(WRONG_INPUTS), ids=list(WRONG_INPUTS))
def test_claim_fails_on_a_wrong_input(case):
    make, failing = WRONG_INPUTS[case]
    cert = make()
    assert cert.passed is False
    assert failing in [c.name for c in cert.failed]


def test_wrong_input_failure_reports_the_residual():
    cert = catalog_angle_certificate(tan_theta=x / y)
    (check,) = [c for c in cert.failed if c.name == "-p^T i / p^T j = the catalog formula"]
    assert check.evidence == "residual -2*x/y (not 0)"


# -- exact helpers and the certificate type --------------------------------


def test_identity_check_fails_on_a_wrong_identity():
    assert identity_check("ok", "-", (x**2 - y**2) / (x - y), x + y).passed is True
    wrong = identity_check("wrong", "-", (x**2 - y**2) / (x - y), x - y)
    assert wrong.passed is False
    assert wrong.evidence == "residual 2*y (not 0)"
    assert residual(x / (z - r) - x / (z - r), 0) == 0


def test_rank_check_is_exact_over_the_fraction_field():
    assert rank_check("rank 2", "-", [[x, y], [x**2, x * y]], (x, y), 1).passed is True
    assert rank_check("rank 2", "-", [[x, y], [x**2, x * y]], (x, y), 2).passed is False


def test_certificate_passed_is_computed_from_its_checks():
    good = Check("a", "Eq. 1", True, "ok")
    bad = Check("b", "Eq. 2", False, "residual 1 (not 0)")
    fields = dict(
        number=9,
        key="k",
        title="t",
        claim="c.",
        equations="e",
        method="m",
        summary="s",
        seconds=0.0,
    )
    assert Certificate(checks=(good,), **fields).passed is True
    assert Certificate(checks=(good, bad), **fields).passed is False
    assert Certificate(checks=(), **fields).passed is False
    with pytest.raises(TypeError):
        Certificate(checks=(good,), passed=True, **fields)
    with pytest.raises(dataclasses.FrozenInstanceError):
        Certificate(checks=(bad,), **fields).passed = True


def test_table_rows_must_match_the_columns():
    with pytest.raises(ClaimError) as info:
        Table("t", ("a", "b"), ((1,),))
    assert str(info.value) == "table 't': a row has 1 entries for 2 columns: (1,)"


@pytest.mark.parametrize(
    ("value", "error", "message"),
    [
        (0, ViewinvError, "max_points must be a positive integer, got 0"),
        ("3", ViewinvError, "max_points must be a positive integer, got '3'"),
        (True, ViewinvError, "max_points must be a positive integer, got True"),
        (10_000, TooLargeError, "max_points 10000 is more than the limit 400"),
    ],
)
def test_max_points_is_validated(value, error, message):
    with pytest.raises(error) as info:
        validate_max_points(value)
    assert str(info.value) == message


# -- the registry: one Claim per claim_* module -----------------------------


def _claim_module(name: str, *claims: Claim) -> types.ModuleType:
    module = types.ModuleType(f"viewinv.proofs.{name}")
    for k, claim in enumerate(claims):
        setattr(module, "CLAIM" if k == 0 else f"ALSO_{k}", claim)
    return module


def _entry(number: int, key: str) -> Claim:
    return Claim(number, key, f"title of {key}", "Eq. 1", lambda max_points: None)


def _claim_module_names() -> list[str]:
    folder = Path(proofs.__path__[0])
    return sorted(f"viewinv.proofs.{p.stem}" for p in folder.glob("claim_*.py"))


def test_every_claim_module_is_found_and_registers_its_claim():
    names = _claim_module_names()
    assert len(names) == len(CLAIMS)
    for name in names:
        module = importlib.import_module(name)
        assert module.CLAIM in CLAIMS
        assert f":mod:`{name}`" in proofs.__doc__  # the generated table


def test_collect_claims_orders_the_claims_by_number():
    claims = collect_claims(
        [_claim_module("claim_b", _entry(2, "b")), _claim_module("claim_a", _entry(1, "a"))]
    )
    assert [c.key for c in claims] == ["a", "b"]


BROKEN_REGISTRIES = {
    "a gap in the numbers": (
        [_claim_module("claim_a", _entry(1, "a")), _claim_module("claim_c", _entry(3, "c"))],
        "claim numbers must be 1..2 without gaps, got [1, 3] (missing [2])",
    ),
    "a number twice": (
        [_claim_module("claim_a", _entry(1, "a")), _claim_module("claim_b", _entry(1, "b"))],
        "claim number 1 is defined by 2 modules: viewinv.proofs.claim_a, viewinv.proofs.claim_b",
    ),
    "a key twice": (
        [_claim_module("claim_a", _entry(1, "a")), _claim_module("claim_b", _entry(2, "a"))],
        "claim key 'a' is defined by 2 modules: viewinv.proofs.claim_a, viewinv.proofs.claim_b",
    ),
    "a module without a claim": (
        [_claim_module("claim_a", _entry(1, "a")), _claim_module("claim_b")],
        "claim module viewinv.proofs.claim_b must define exactly one Claim, found 0 (none)",
    ),
    "a module with two claims": (
        [_claim_module("claim_a", _entry(1, "a"), _entry(2, "b"))],
        "claim module viewinv.proofs.claim_a must define exactly one Claim, found 2 "
        "(CLAIM, ALSO_1)",
    ),
}


@pytest.mark.parametrize("case", list(BROKEN_REGISTRIES), ids=list(BROKEN_REGISTRIES))
def test_a_broken_registry_is_a_claim_error_naming_the_modules(case):
    modules, message = BROKEN_REGISTRIES[case]
    with pytest.raises(ClaimError) as info:
        collect_claims(modules)
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ((0, "k", "t", "Eq. 1"), "claim 'k': number must be a positive integer, got 0"),
        ((True, "k", "t", "Eq. 1"), "claim 'k': number must be a positive integer, got True"),
        (
            (1, "Lie algebra", "t", "Eq. 1"),
            "claim 'Lie algebra': key must be lower-case words joined by hyphens, "
            "got 'Lie algebra'",
        ),
        ((1, "k", " ", "Eq. 1"), "claim 'k': title must be a non-empty string, got ' '"),
        ((1, "k", "t", ""), "claim 'k': equations must be a non-empty string, got ''"),
    ],
)
def test_a_malformed_claim_entry_is_refused(fields, message):
    with pytest.raises(ClaimError) as info:
        Claim(*fields, run=lambda max_points: None)
    assert str(info.value) == message
    with pytest.raises(ClaimError, match="run must be callable, got 'no'"):
        Claim(1, "k", "t", "Eq. 1", run="no")


def test_claim_modules_build_certificates_from_their_entry_and_settings_from_settings():
    shared = set(settings.__all__)
    for name in _claim_module_names():
        module = importlib.import_module(name)
        tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            source = (
                (node.module or "").rpartition(".")[2] if isinstance(node, ast.ImportFrom) else ""
            )
            if source.startswith("claim_"):  # relative or absolute: from a sibling claim
                names = {a.name for a in node.names}
                assert not names & shared, (
                    f"{module.__name__} imports {names & shared} from {node.module}"
                )
            if isinstance(node, ast.Call):
                called = node.func.id if isinstance(node.func, ast.Name) else ""
                called = node.func.attr if isinstance(node.func, ast.Attribute) else called
                assert called != "Certificate", f"{module.__name__}: use CLAIM.certificate(...)"


def test_a_claim_without_per_d_instances_still_checks_max_points():
    (catalog,) = [c for c in CLAIMS if c.key == "catalog-angle"]
    assert catalog.run(1).passed
    with pytest.raises(TooLargeError, match="max_points 10000 is more than the limit 400"):
        catalog.run(10_000)


def test_the_verify_page_describes_every_claim_in_order():
    page = (ROOT / "docs" / "verify.md").read_text(encoding="utf-8")
    section = page.split("# What `viewinv verify` checks", 1)[1]
    numbers = [int(n) for n in re.findall(r"^(\d+)\. \*\*", section, re.M)]
    assert numbers == [c.number for c in CLAIMS]


# -- the document ----------------------------------------------------------


def test_document_renders_every_claim_and_its_equations(small_run):
    md = render_markdown(small_run.certificates, SMALL)
    tex = render_tex(small_run.certificates, SMALL)
    for cert in small_run.certificates:
        assert f"## Claim {cert.number}: {prose2markdown(cert.title)} ({cert.equations})" in md
        assert f"Claim {cert.number}:" in tex
    assert "seconds" not in md and "FAILED" not in md
    assert tex.startswith(r"\documentclass") and tex.rstrip().endswith(r"\end{document}")
    assert render_markdown(small_run.certificates, SMALL) == md


def test_document_shows_a_failed_claim():
    cert = catalog_angle_certificate(tan_theta=x / y)
    md = render_markdown([cert], 1)
    assert "| 2. catalog clocking angle | Eqs. 22-24 | FAILED |" in md
    assert "residual -2*x/y (not 0)" in md


# -- a regression of the engine that the proofs rely on --------------------


def test_template_evaluator_cache_keeps_its_templates_alive():
    # The cache is keyed by id(); a template freed after evaluation would let a new one
    # reuse its id and silently get its columns.  The cache must hold the template.
    model = build_model(get_preset("line"))
    point = EvaluationPoint.draw(3, 1, 2, seed=0)
    ev = TemplateEvaluator(model, point)
    template = dataclasses.replace(model.generators[0])
    ref = weakref.ref(template)
    ev.columns(template)
    del template
    gc.collect()
    assert ref() is not None


def test_claim1_docstring_shows_the_certificate_argument_with_its_checkers():
    module = importlib.import_module("viewinv.proofs.claim_lie_algebra")
    doc = " ".join(module.__doc__.split())
    for paragraph in module.ARGUMENT:
        body = paragraph.split(": ", 1)[-1]
        assert body[1:] in doc
    for checker in ("locality_check", "containment_checks", "closure_checks", "rank_checks"):
        assert f":func:`{checker}`" in doc and callable(getattr(module, checker))
    assert tuple(lie_algebra_certificate(1).argument) == module.ARGUMENT
