"""The command line's own behaviour: errors of argparse are one line naming the command."""

import pytest

from viewinv.cli import build_parser, main


def _run(capsys, argv):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse refusals exit from parse_known_args
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["count", "line", "--bogus", "1"],
            "viewinv count: error: unrecognized arguments: --bogus 1",
        ),
        (["verify", "--fast"], "viewinv verify: error: unrecognized arguments: --fast"),
        (["--bogus", "count", "line"], "viewinv: error: unrecognized arguments: --bogus"),
        (["count", "line", "--points", "x"], "viewinv count: error: argument --points/-d: "),
        (["nosuch"], "viewinv: error: argument COMMAND: invalid choice: 'nosuch'"),
        (
            ["invariants", "line", "--further-seconds", "-1"],
            "viewinv invariants: error: argument --further-seconds: must be finite and "
            "non-negative, got '-1'",
        ),
    ],
)
def test_argument_errors_are_one_line_naming_the_command(capsys, argv, message):
    status, out, err = _run(capsys, argv)
    assert status == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1, err


def test_every_command_has_a_parser_of_its_own():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    assert set(commands) >= {"count", "demo", "derive", "invariants", "locate", "verify"}
    for name, sub in commands.items():
        assert sub.prog == f"viewinv {name}"
        assert sub.get_default("_parser") is sub
