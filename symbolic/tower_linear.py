r"""A point of the tower resolved linearly: ratios of its linear factors in the set's field.

A later point of a cross-section is often determined by linear conditions
over the earlier ones.  Four conics: with the first three fixed, the mixed
coefficients :math:`\Delta_{ij4}` of :math:`\det(s Q_i + t Q_j + u Q_4)`
(:math:`i \le j \le 3`) are six linear forms in the fourth conic's
coefficients, and the set holds invariants whose restrictions are their
ratios times polynomials in the earlier points.  Let :math:`\pi_1, \dots`
be the irreducible factors of the restricted set's members that involve the
point ``i`` with degree 1 and no later point.  When the lattice of exponent
vectors of Laurent monomials of the set, with no factor of a later point and
no other factor of point ``i``, contains :math:`e_a - e_b`, then
:math:`\pi_a / \pi_b = c_a`, where :math:`c_a = G_a L_a` with an auxiliary
:math:`G_a` (a Laurent monomial of the set) and :math:`L_a` a product of
factors of earlier points: :math:`\pi_a - c_a \pi_b = 0` is linear in the
point's coordinates :math:`x`.  When ``len(x)`` of them are independent (an
exact rank at a rational probe point, a lower bound of the generic rank),
Cramer's rule gives each coordinate by a relation of degree 1,
:math:`\det(M)\, x_j - \det(M_j) = 0`, whose coefficients are polynomials in
the :math:`c_a` and the earlier coordinates.  The relations are returned with
:math:`c_a` written out as :math:`G_a L_a`: rational functions of the
auxiliaries and the earlier coordinates, which is what the tower certificate
checks (:func:`~viewinv.symbolic.tower.check_tower`); nothing here is part of
the proof.
"""

import flint
import sympy

from .flintfield import FlintRational, coefficients_in, flint_context

__all__ = ["linear_point"]


def _own_degree(poly, own) -> int:
    """The total degree of ``poly`` in the generators ``own`` (indices)."""
    return max((sum(int(m[j]) for j in own) for m in poly.monoms()), default=0)


def _pivot(row, start: int, stop: int) -> int:
    return next(q for q in range(start, stop) if row[q])


def _combination(v, basis, start: int, stop: int):
    """Integer coefficients of ``basis`` rows (echelon in ``start:stop``) giving ``v``, or None."""
    v = list(v)
    t = [0] * len(basis)
    for r, row in enumerate(basis):
        p = _pivot(row, start, stop)
        x = v[p - start]
        if x == 0:
            continue
        if x % row[p]:
            return None
        c = x // row[p]
        t[r] = c
        for q in range(start, stop):
            v[q - start] -= c * row[q]
    return t if not any(v) else None


def _bareiss_det(matrix):
    """The determinant of a square matrix of flint polynomials (fraction-free, exact divisions)."""
    a = [list(row) for row in matrix]
    n = len(a)
    sign, prev = 1, None
    for k in range(n - 1):
        if a[k][k].is_zero():
            swap = next((r for r in range(k + 1, n) if not a[r][k].is_zero()), None)
            if swap is None:
                return a[0][0] * 0
            a[k], a[swap] = a[swap], a[k]
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                num = a[i][j] * a[k][k] - a[i][k] * a[k][j]
                a[i][j] = num if prev is None else num / prev
        prev = a[k][k]
    return a[n - 1][n - 1] * sign


def linear_point(i, own, table, free, gen_symbols, point, member_values, first_symbol, base):
    """Degree-1 relations of point ``i``'s coordinates, or None when they are not found.

    The members involving only the first ``base`` points and point ``i`` are tried first:
    the ratios then involve no factor of the points in between (shorter relations); then
    every member.

    Parameters
    ----------
    i : int
        The point (its coordinates' suffix).
    own : list of int
        The indices in ``free`` of the point's coordinates.
    table : tuple
        ``(factors, rows, constants, levels)`` of the restricted set
        (:func:`~viewinv.symbolic.tower._factor_table`, the last point of each factor).
    free : list of sympy.Symbol
        The section's free coordinates (the factors' generators).
    gen_symbols : list of sympy.Symbol
        The set's members, in the order of ``rows``.
    point, member_values : list of fmpq
        A rational probe point of the section and the members' values there.
    first_symbol : int
        The number of the first auxiliary symbol (``G<first_symbol>``).
    base : int
        The points tried first with point ``i`` (those the general elimination resolved).

    Returns
    -------
    tuple or None
        ``(auxiliaries, relations)``: ``(symbol, constant, exponents)`` triples and
        ``(coordinate index, (constant term, coefficient))`` sympy expressions in the
        auxiliaries and the earlier coordinates.
    """
    _, rows, _, levels = table
    near = [
        j for j, row in enumerate(rows) if all(levels[k] <= base or levels[k] == i for k in row)
    ]
    tries = (near, list(range(len(rows)))) if len(near) < len(rows) else (near,)
    for members in tries:
        chosen = _chosen_ratios(i, own, table, point, member_values, members)
        if chosen is not None:
            return _cramer(own, table, free, gen_symbols, chosen, first_symbol)
    return None


def _chosen_ratios(i, own, table, point, member_values, members):
    """``len(own)`` ratios of linear factors whose equations are independent at the probe, or None.

    Each is ``(a, b, lower exponents, member exponents, constant)``: ``pi_a / pi_b`` equals
    the Laurent monomial of the members (exponents over every member, zero outside
    ``members``) divided by ``constant`` and by the earlier factors' product.
    """
    factors, all_rows, all_constants, levels = table
    rows = [all_rows[j] for j in members]
    n, m = len(factors), len(rows)
    lin = [k for k in range(n) if levels[k] == i and _own_degree(factors[k], own) == 1]
    if len(lin) < len(own) + 1:
        return None
    blocked = [k for k in range(n) if levels[k] > i or (levels[k] == i and k not in lin)]
    order = blocked + lin + [k for k in range(n) if levels[k] < i]
    z, nl = len(blocked), len(lin)
    grid = [[rows[j].get(k, 0) for k in order] + [int(j == t) for t in range(m)] for j in range(m)]
    hnf = [[int(x) for x in row] for row in flint.fmpz_mat(grid).hnf().tolist()]
    basis = [row for row in hnf if not any(row[:z]) and any(row[z : z + nl])]
    # The largest class of linear factors whose ratios lie in the lattice.
    best = []
    for b in range(nl):
        ratios = []
        for a in range(nl):
            if a == b:
                continue
            v = [int(t == a) - int(t == b) for t in range(nl)]
            t = _combination(v, basis, z, z + nl)
            if t is not None:
                full = [
                    sum(c * row[q] for c, row in zip(t, basis, strict=True))
                    for q in range(len(order) + m)
                ]
                ratios.append((lin[a], lin[b], full))
        if len(ratios) > len(best):
            best = ratios
    if len(best) < len(own):
        return None
    at: dict = {}  # the earlier factors' values at the probe, as they are needed
    # The ratios' values at the probe, and their equations' rank there.
    chosen, probe_rows = [], []
    for a, b, full in best:
        lower_exps = {order[q]: full[q] for q in range(z + nl, len(order)) if full[q]}
        ys = full[len(order) :]
        constant = flint.fmpq(1)
        value = flint.fmpq(1)
        for j, y in zip(members, ys, strict=True):
            constant *= all_constants[j] ** y
            value *= member_values[j] ** y
        g_value = value / constant
        lower_value = flint.fmpq(1)
        for k, e in lower_exps.items():
            if k not in at:
                at[k] = factors[k](*point)
            lower_value *= at[k] ** e
        c_value = g_value / lower_value  # pi_a / pi_b = G * prod(lower ** -e)
        # the coefficients of pi_a - c pi_b in the point's coordinates, the earlier ones at the
        # probe (the factors are linear in them: a difference of two values each)
        base = [point[t] if t not in own else 0 for t in range(len(point))]
        row = []
        for j in own:
            unit = [point[t] if t not in own else int(t == j) for t in range(len(point))]
            da = factors[a](*unit) - factors[a](*base)
            db = factors[b](*unit) - factors[b](*base)
            row.append(da - c_value * db)
        trial = flint.fmpq_mat([*probe_rows, row])
        if trial.rank() > len(probe_rows):
            probe_rows.append(row)
            every = [0] * len(all_rows)
            for j, y in zip(members, ys, strict=True):
                every[j] = y
            chosen.append((a, b, lower_exps, every, constant))
        if len(chosen) == len(own):
            break
    if len(chosen) < len(own):
        return None
    return chosen


def _cramer(own, table, free, gen_symbols, chosen, first_symbol):
    """The relations of the point's coordinates from the chosen ratios (Cramer's rule)."""
    factors = table[0]
    ctx = factors[0].context()
    # Cramer's rule with the ratios as symbols c_1, c_2, ...
    csyms = [sympy.Symbol(f"_c{t}") for t in range(len(chosen))]
    big = flint_context([*free, *csyms])
    bgens = big.gens()
    used = {k for a, b, *_rest in chosen for k in (a, b)}
    lift = {k: factors[k].compose(*bgens[: len(free)], ctx=big) for k in used}
    unit_keys = {j: tuple(int(q == s) for q in range(len(own))) for s, j in enumerate(own)}
    rows_m, consts = [], []
    for t, (a, b, *_rest) in enumerate(chosen):
        eq = lift[a] - bgens[len(free) + t] * lift[b]
        parts = coefficients_in(eq, own)
        rows_m.append([parts.get(unit_keys[j], big.constant(0)) for j in own])
        consts.append(parts.get(tuple(0 for _ in own), big.constant(0)))
    det = _bareiss_det(rows_m)
    if det.is_zero():
        return None
    auxiliaries, relations = [], []
    subs = {}
    for t, (_a, _b, lower_exps, ys, constant) in enumerate(chosen):
        g = sympy.Symbol(f"G{first_symbol + t}")
        auxiliaries.append(
            (
                g,
                sympy.Rational(int((1 / constant).p), int((1 / constant).q)),
                tuple((s, int(y)) for s, y in zip(gen_symbols, ys, strict=True) if y),
            )
        )
        lower_expr = sympy.Mul(
            *(
                FlintRational(factors[k], ctx.constant(1)).to_sympy(free) ** (-e)
                for k, e in lower_exps.items()
            )
        )
        subs[csyms[t]] = g * lower_expr
    all_syms = [*free, *csyms]
    one = big.constant(1)
    det_expr = FlintRational(det, one).to_sympy(all_syms).xreplace(subs)
    for s, j in enumerate(own):
        replaced = [[*row[:s], -consts[r], *row[s + 1 :]] for r, row in enumerate(rows_m)]
        num = _bareiss_det(replaced)
        num_expr = FlintRational(num, one).to_sympy(all_syms).xreplace(subs)
        relations.append((j, (-num_expr, det_expr)))
    return tuple(auxiliaries), tuple(relations)
