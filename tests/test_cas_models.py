"""Models pasted from a computer algebra system: thousands of syntax nodes, read and counted.

The expressions are expanded here with sympy, written into a scenario file as text (as a
researcher would paste them) and read back through the safe parser.
"""

import ast
import dataclasses
import io
import json

import sympy

from viewinv.cli import main
from viewinv.symbolic import Candidate, count_invariants, load_scenario
from viewinv.symbolic.presets import cayley_rotation
from viewinv.symbolic.scenario import measurement_symbol, slot_symbol


def syntax_nodes(text: str) -> int:
    return sum(1 for _ in ast.walk(ast.parse(text, mode="eval")))


def write_scenario(path, coordinates, unknowns, measurements):
    lines = [f"coordinates = {json.dumps(coordinates)}", "[[view]]"]
    lines.append(f"unknowns = {json.dumps(unknowns)}")
    lines.append("measurements = [")
    lines += [f'    "{m}",' for m in measurements]
    lines.append("]")
    path.write_text("\n".join(lines) + "\n")
    return path


def projected_conic():
    r"""A crater rim: the general conic :math:`A x^2 + B x y + C y^2 + D x + E y = 1` seen through
    an unknown plane homography :math:`H` (8 entries, :math:`h_{33} = 1`).

    The image conic is :math:`\operatorname{adj}(H)^T Q \operatorname{adj}(H)`, expanded; its five
    coefficients divided by minus the constant one are the measurements.
    """
    coords = sympy.symbols("A B C D E")
    a, b, c, d, e = coords
    h = sympy.symbols("h1:9")
    H = sympy.Matrix([[h[0], h[1], h[2]], [h[3], h[4], h[5]], [h[6], h[7], 1]])
    Q = sympy.Matrix([[a, b / 2, d / 2], [b / 2, c, e / 2], [d / 2, e / 2, -1]])
    image = (H.adjugate().T * Q * H.adjugate()).applyfunc(sympy.expand)
    numerators = [image[0, 0], 2 * image[0, 1], image[1, 1], 2 * image[0, 2], 2 * image[1, 2]]
    denominator = sympy.expand(-image[2, 2])
    return coords, h, [n / denominator for n in numerators], numerators, denominator


def test_a_cas_expanded_projected_conic_is_read_exactly(tmp_path):
    coords, h, expected, numerators, denominator = projected_conic()
    texts = [f"({n})/({denominator})" for n in numerators]
    sizes = [syntax_nodes(t) for t in texts]
    assert min(sizes) > 700 and max(sizes) < 1100  # 746 to 1035 nodes: the old limit was 400
    path = write_scenario(
        tmp_path / "conic.toml", [str(s) for s in coords], [str(u) for u in h], texts
    )
    scenario = load_scenario(path)
    assert scenario.views[0].measurements == tuple(expected)
    assert scenario.unknowns == h


def calibrated_camera_model():
    """A camera at the origin, unknown attitude (Cayley a, b, c), a known calibration matrix K.

    ``K R p`` expanded, over the common denominator ``1 + a**2 + b**2 + c**2`` cleared: the
    measurements are two ratios of expanded polynomials, about 290 syntax nodes each.
    """
    a, b, c, x, y, z = sympy.symbols("a b c x y z")
    K = sympy.Matrix([[800, 0, 320], [0, 820, 240], [0, 0, 1]])
    p = K * cayley_rotation(a, b, c) * sympy.Matrix([x, y, z])
    p = p.applyfunc(lambda q: sympy.expand(sympy.cancel(q * (1 + a**2 + b**2 + c**2))))
    return K, [f"({p[0]})/({p[2]})", f"({p[1]})/({p[2]})"]


def angle_candidate(K):
    """cos^2 of the angle between two lines of sight, the known calibration undone (K^-1 m)."""
    slots = [[slot_symbol(sympy.Symbol(n), s) for n in "xyz"] for s in (0, 1)]
    rays = [
        K.inv() * sympy.Matrix([measurement_symbol(1, s), measurement_symbol(2, s), 1])
        for s in (0, 1)
    ]

    def cos2(u, v):
        return (u.dot(v)) ** 2 / (u.dot(u) * v.dot(v))

    catalog = cos2(sympy.Matrix(slots[0]), sympy.Matrix(slots[1]))
    return Candidate("angle between two lines of sight", 2, catalog, (cos2(*rays),), (1, 2))


def test_a_cas_expanded_camera_model_is_counted_with_its_formula(tmp_path):
    # The projected conic above has 5 coordinates and 8 unknowns; the kernel does not finish
    # it in minutes, so the certified count is shown on a CAS-size model whose invariants are
    # known: 2d - 3 angles between lines of sight (Christian & Crassidis 2021, ref. 10).
    K, texts = calibrated_camera_model()
    assert all(250 < syntax_nodes(t) < 450 for t in texts)
    scenario = load_scenario(
        write_scenario(tmp_path / "camera.toml", ["x", "y", "z"], ["a", "b", "c"], texts)
    )
    scenario = dataclasses.replace(scenario, candidates=(angle_candidate(K),))
    for d in (2, 3):
        result = count_invariants(scenario, d)
        assert (result.count, result.lower_bound, result.certified) == (2 * d - 3, 2 * d - 3, True)


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_progress_line_is_shown_on_a_terminal_only(monkeypatch, capsys, tmp_path):
    stream = Terminal()
    monkeypatch.setattr("sys.stderr", stream)
    monkeypatch.setattr("viewinv.commands._terminal.PROGRESS_DELAY", 0.0)
    assert main(["count", "line", "-d", "2"]) == 0
    shown = stream.getvalue()
    assert "\r\033[Kviewinv count: kernel derivations of the measurements ..." in shown
    assert "\r\033[Kviewinv count: Lie closure for 2 point(s) ..." in shown
    assert shown.endswith("\r\033[K")  # the line is cleared before the result is printed
    monkeypatch.undo()
    assert main(["count", "line", "-d", "2"]) == 0
    assert capsys.readouterr().err == ""


def conic_seen_along_a_line():
    """A crater rim on the ground seen by a camera of known attitude moving along a line.

    The paper's setting with conics for points: the camera centre is ``c0 + r w`` (unknown
    ``r``), its attitude a fixed Cayley rotation and its calibration known, so the plane
    homography ``H = K [R_1, R_2, -R c]`` is affine in ``r``; the image conic
    ``adj(H)^T Q adj(H)``, expanded, gives five measurements of about 355 syntax nodes.
    """
    coords = sympy.symbols("A B C D E")
    a, b, c, d, e = coords
    r = sympy.Symbol("r")
    R = cayley_rotation(sympy.Rational(1, 3), sympy.Rational(2, 7), sympy.Rational(-1, 5))
    K = sympy.Matrix([[800, 0, 320], [0, 800, 240], [0, 0, 1]])
    centre = sympy.Matrix([1, -4, 5]) + r * sympy.Matrix([2, 1, -1])
    H = K * sympy.Matrix.hstack(R[:, 0], R[:, 1], -R * centre)
    Q = sympy.Matrix([[a, b / 2, d / 2], [b / 2, c, e / 2], [d / 2, e / 2, -1]])
    image = (H.adjugate().T * Q * H.adjugate()).applyfunc(sympy.expand)
    numerators = [image[0, 0], 2 * image[0, 1], image[1, 1], 2 * image[0, 2], 2 * image[1, 2]]
    denominator = sympy.expand(-image[2, 2])
    return [str(s) for s in coords], [f"({n})/({denominator})" for n in numerators]


def test_a_cas_expanded_conic_on_a_line_is_counted(tmp_path):
    coords, texts = conic_seen_along_a_line()
    assert all(300 < syntax_nodes(t) < 450 for t in texts)
    scenario = load_scenario(write_scenario(tmp_path / "crater.toml", coords, ["r"], texts))
    for d in (1, 2):
        result = count_invariants(scenario, d, search=False)
        # 5 conic coefficients per crater, one unknown position along the line: 5d - 1 at
        # most, and the first-order cross-check agrees.
        assert (result.upper_bound, result.jacobian.value) == (5 * d - 1, 5 * d - 1)
        assert result.lower_bound is None and not result.certified
