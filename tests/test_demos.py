"""The demo registry and the figure module, as the library sees them (no command line)."""

import inspect
import re
import sys
import tomllib
from pathlib import Path

import pytest

from viewinv.applications import plotting
from viewinv.applications.demos import (
    DEMO_ENTRIES,
    DEMOS,
    INTERSTELLAR_MAGNITUDE,
    Demo,
    DemoOption,
    run_demo,
)
from viewinv.errors import OptionalDependencyError, ViewinvError

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def test_demos_are_the_entries_by_unique_name():
    assert list(DEMOS) == [demo.name for demo in DEMO_ENTRIES]
    assert list(DEMOS.values()) == list(DEMO_ENTRIES)


@pytest.mark.parametrize("demo", DEMO_ENTRIES, ids=lambda d: d.name)
def test_each_entry_names_callables_and_keywords_its_run_takes(demo):
    assert isinstance(demo, Demo) and callable(demo.run) and callable(demo.plot)
    parameters = inspect.signature(demo.run).parameters
    assert next(iter(parameters)) == "seed"
    for keyword in [o.keyword for o in demo.options] + [k for k, _ in demo.figure_kwargs]:
        assert parameters[keyword].kind is inspect.Parameter.KEYWORD_ONLY, keyword
    flags = [o.flag for o in demo.options]
    assert len(set(flags)) == len(flags)


@pytest.mark.parametrize("demo", DEMO_ENTRIES, ids=lambda d: d.name)
def test_each_required_package_is_an_optional_dependency(demo):
    extras = tomllib.loads(PYPROJECT.read_text())["project"]["optional-dependencies"]
    offered = {
        re.split(r"[<>=!~ ]", dep)[0].replace("-", "_") for deps in extras.values() for dep in deps
    }
    assert set(demo.requires) <= offered


def test_the_interstellar_options_as_today():
    catalog, magnitude = DEMOS["interstellar"].options
    assert (catalog.flag, catalog.keyword, catalog.metavar, catalog.kind) == (
        "--catalog",
        "catalog_path",
        "hip2.dat",
        "path",
    )
    assert (magnitude.flag, magnitude.keyword, magnitude.metavar, magnitude.kind) == (
        "--magnitude",
        "max_magnitude",
        "HP",
        "number",
    )
    default = inspect.signature(DEMOS["interstellar"].run).parameters["max_magnitude"].default
    assert default == INTERSTELLAR_MAGNITUDE
    assert magnitude.help.endswith(f"(default {INTERSTELLAR_MAGNITUDE:g})")
    assert DEMOS["interstellar"].figure_kwargs == (("ambiguity_curve", True),)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (
            ("--n", "n", "N", "a count", "integer"),
            "a demo option's kind must be one of path, number, got 'integer'",
        ),
        (
            ("n", "n", "N", "a count", "number"),
            "a demo option's flag must start with '--', got 'n'",
        ),
    ],
)
def test_a_malformed_option_is_refused(fields, message):
    with pytest.raises(ViewinvError) as err:
        DemoOption(*fields)
    assert str(err.value) == message


def test_run_demo_runs_the_entry():
    assert run_demo("train", 4).seed == 4
    assert run_demo("runway", 1).name == "runway"


@pytest.mark.parametrize(
    ("name", "options", "message"),
    [
        ("tram", {}, "unknown demo 'tram'; demos: train, runway, interstellar"),
        (
            "runway",
            {"max_magnitude": 5.0},
            "the runway demo takes no option 'max_magnitude' (it takes none)",
        ),
        (
            "interstellar",
            {"distance_au": 5.0},
            "the interstellar demo takes no option 'distance_au' "
            "(it takes 'catalog_path', 'max_magnitude')",
        ),
    ],
)
def test_run_demo_refuses_an_unknown_demo_or_option(name, options, message):
    with pytest.raises(ViewinvError) as err:
        run_demo(name, 0, **options)
    assert str(err.value) == message


@pytest.mark.parametrize("path", ["fig.png", "fig.svg", "fig.pdf", "FIG.PNG", "out/fig.Pdf"])
def test_figure_path_of_a_known_type_passes(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()  # the directory must exist too
    assert plotting.check_plot_path(path) is None


@pytest.mark.parametrize("path", ["x.gif", "figure", "fig.png.txt"])
def test_figure_path_check_names_the_types_not_a_flag(path):
    with pytest.raises(ViewinvError) as err:
        plotting.check_plot_path(path)
    assert str(err.value) == f"a figure path must end in .png, .svg or .pdf, got {path!r}"


def test_without_matplotlib_the_library_says_what_to_install(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(OptionalDependencyError) as err:
        plotting.require_pyplot()
    assert str(err.value) == "matplotlib is required for plots: pip install 'viewinv[plot]'"
    with pytest.raises(OptionalDependencyError):
        plotting.plot_run(run_demo("train"), DEMOS["train"].plot, tmp_path / "t.png")
    assert not (tmp_path / "t.png").exists()


def test_plot_run_draws_with_the_function_it_is_given(tmp_path):
    pytest.importorskip("matplotlib")
    seen = []

    def draw(run, fig, axes):
        seen.append((run.name, len(axes)))
        axes[0].plot([0, 1], [0, 1])

    path = tmp_path / "line.svg"
    plotting.plot_run(run_demo("train"), draw, path)
    assert seen == [("train", 2)]
    assert path.read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: run_demo("train", -1), "seed must be an integer >= 0, got -1"),
        (
            lambda: run_demo("interstellar", 1.5),
            "seed must be an integer >= 0, a numpy Generator, SeedSequence or BitGenerator, or None, got 1.5",
        ),
        (lambda: run_demo("train", 0, for_figure="x"), "for_figure must be True or False, got 'x'"),
    ],
)
def test_bad_arguments_are_refused_before_any_work(call, message):
    # interstellar's seed is refused before the catalogue is read (no package needed here)
    with pytest.raises(ViewinvError) as info:
        call()
    assert str(info.value) == message


def test_interstellar_checks_its_figure_flag_before_reading_the_catalogue(tmp_path):
    with pytest.raises(ViewinvError, match="ambiguity_curve must be True or False, got 'no'"):
        DEMOS["interstellar"].run(0, catalog_path=tmp_path / "missing.dat", ambiguity_curve="no")
