"""Generate flexrobot/src/generated/{lagrangian,mass_solve}.rs: D(x) and h(x, ẋ) of Eq. (9) as
straight-line Rust, derived symbolically from the kinetic energy (Eq. (6), docs/MODEL.md), and
the solve of D ẍ = b unrolled over D's structural nonzeros.

    .venv/bin/python tools/codegen/generate.py            # rewrite the Rust files
    .venv/bin/python tools/codegen/generate.py --check    # exit 1 if one differs (tests/test_codegen.py)

The derivation (see README.md beside this file):

1. Every link point is u_k(s) = Σ_a f_a(s) g_a(x), f = [1, s, φ_k1, φ_k2] (the generalised
   particles of docs/MODEL.md). Their velocities ġ_a are written in the moving unit vectors
   e(θ_j), n(θ_j) (θ0 = q0, θ1 = q0 + q1, θ2 = q0 + q1 + q2), so that every dot product is a
   cosine or sine of a *relative* angle (q1, q2, q1 + q2): the trigonometric identities are
   exact by construction and q0 drops out (rotation invariance).
2. T = ½ J0 q̇0² + ½ Σ_k Σ_ab M^k_ab ġ_a·ġ_b − ½ |U̇|²/m, U̇ = Σ_k Σ_a m^k_a ġ_a, with the link
   integrals M^k_ab = ρ_k ∫ f_a f_b ds and m^k_a = M^k_0a as symbols (their values come from
   `kinematics::LinkIntegrals`). The sine modes give M^k_23 = ∫φ1φ2 = 0 and m^k_3 = ∫φ2 = 0
   exactly; they are used here (`dynamics.rs` tests that LinkIntegrals has them).
3. D_ij = ∂²T/∂ẋi∂ẋj and h_i = Σ_k ẋ_k ∂p_i/∂x_k − ∂T/∂x_i with p = ∂T/∂ẋ (Lagrange,
   Eq. (9) without the elastic and applied forces).
4. Each entry, expanded, is a polynomial in q_b, δ, ẋ and (cos, sin) of q1, q2, q1 + q2 whose
   coefficients depend on the parameters only: these are computed once per parameter set
   (`coefficients`), the monomials at every evaluation (`mass_and_bias`) after common-
   subexpression elimination. h is written in the absolute angular rates θ̇_j instead of
   q̇0, q̇1, q̇2 (its centripetal terms are squares of single rates): 92 monomials instead of 220.
5. D ẍ = b is solved by a Cholesky factorisation written out for the structural nonzeros of D
   (8 of its 28 off-diagonal entries are exactly zero), in a greedy minimum-degree order.
"""

import argparse
import pathlib
import sys

import sympy as sp

ROOT = pathlib.Path(__file__).resolve().parents[2]
GENERATED = ROOT / "flexrobot" / "src" / "generated"
COMMAND = "python tools/codegen/generate.py"

# x in the order of flexrobot::state (QB, Q0, Q1, Q2, DELTA..DELTA+4).
X = sp.symbols("q_b q0 q1 q2 d11 d12 d21 d22")
XD = sp.symbols("v_qb v_q0 v_q1 v_q2 v_d11 v_d12 v_d21 v_d22")
QB, Q0, Q1, Q2, D11, D12, D21, D22 = X
L0, L1, J0, M_TOTAL = sp.symbols("l0 l1 j0 m")
# cos and sin of the relative angles, computed once per evaluation.
C1, S1, C2, S2, C12, S12 = sp.symbols("c1 s1 c2 s2 c12 s12")
TRIG = {
    sp.cos(Q1): C1,
    sp.sin(Q1): S1,
    sp.cos(Q2): C2,
    sp.sin(Q2): S2,
    sp.cos(Q1 + Q2): C12,
    sp.sin(Q1 + Q2): S12,
}
# The absolute angular rates θ̇0, θ̇1, θ̇2 replace q̇0, q̇1, q̇2 in h: its centripetal terms are then
# squares of single rates, which more than halves its monomials.
W = sp.symbols("w0 w1 w2")
ABSOLUTE_RATES = {XD[1]: W[0], XD[2]: W[1] - W[0], XD[3]: W[2] - W[1]}
# What the entries are polynomials in (everything else is a parameter).
STATE = (QB, D11, D12, D21, D22, XD[0]) + W + XD[4:] + (C1, S1, C2, S2, C12, S12)


def link_integral(k, a, b):
    """M^k_ab (k = 0, 1 for links B1, B2) as a symbol `mass{k}[(a, b)]`, a ≤ b; zero where the
    sine modes make it vanish."""
    a, b = min(a, b), max(a, b)
    if (a, b) in ((2, 3), (0, 3)):  # ∫φ1φ2 = 0, ∫φ2 = 0
        return sp.S.Zero
    return sp.Symbol(f"mass{k}[({a}, {b})]")


# θ_j and θ̇_j.
THETA = (Q0, Q0 + Q1, Q0 + Q1 + Q2)
THETA_DOT = (XD[1], XD[1] + XD[2], XD[1] + XD[2] + XD[3])


class Phasor:
    """A plane vector Σ_j (α_j e(θ_j) + β_j n(θ_j)), n = e rotated by +90°."""

    def __init__(self, terms=None):
        self.terms = dict(terms or {})  # (j, "e" | "n") -> coefficient

    def __add__(self, other):
        out = dict(self.terms)
        for key, c in other.terms.items():
            out[key] = out.get(key, 0) + c
        return Phasor(out)

    def scaled(self, s):
        return Phasor({key: c * s for key, c in self.terms.items()})

    def dot(self, other):
        """e_i·e_j = n_i·n_j = cos(θi − θj), e_i·n_j = sin(θi − θj), n_i·e_j = sin(θj − θi)."""
        total = 0
        for (i, di), ca in self.terms.items():
            for (j, dj), cb in other.terms.items():
                if di == dj:
                    f = sp.cos(THETA[i] - THETA[j])
                elif di == "e":
                    f = sp.sin(THETA[i] - THETA[j])
                else:
                    f = sp.sin(THETA[j] - THETA[i])
                total += ca * cb * f
        return total


def rate(c):
    """ċ for a c linear in x."""
    return sum(sp.diff(c, X[i]) * XD[i] for i in range(8))


def velocity(c, j, direction):
    """d/dt of c·e(θ_j) (direction "e") or c·n(θ_j) ("n"): e' = n, n' = −e."""
    if direction == "e":
        return Phasor({(j, "e"): rate(c), (j, "n"): c * THETA_DOT[j]})
    return Phasor({(j, "n"): rate(c), (j, "e"): -c * THETA_DOT[j]})


def particle_velocities():
    """ġ_a of both links (docs/MODEL.md, table of generalised particles)."""
    base = velocity(L0 + QB, 0, "e")
    return [
        [base, velocity(1, 1, "e"), velocity(D11, 1, "n"), velocity(D12, 1, "n")],
        [base + velocity(L1, 1, "e"), velocity(1, 2, "e"), velocity(D21, 2, "n"), velocity(D22, 2, "n")],
    ]


def kinetic_energy():
    """T of Eq. (6) with r0 = −U/m eliminated (Eq. (3))."""
    t = sp.Rational(1, 2) * J0 * XD[1] ** 2
    momentum = Phasor()
    for k, g in enumerate(particle_velocities()):
        for a in range(4):
            for b in range(4):
                t += sp.Rational(1, 2) * link_integral(k, a, b) * g[a].dot(g[b])
            momentum = momentum + g[a].scaled(link_integral(k, 0, a))
    return sp.expand(t - momentum.dot(momentum) / (2 * M_TOTAL))


def relative_trig(e):
    e = e.subs(TRIG)
    assert not e.free_symbols & {Q0, Q1, Q2}, e.free_symbols
    return e


def mass_and_bias():
    """Upper triangle of D (row-major) and h, as expanded expressions in STATE."""
    t = kinetic_energy()
    p = [sp.diff(t, XD[i]) for i in range(8)]
    d = [relative_trig(sp.expand(sp.diff(p[i], XD[j]))) for i in range(8) for j in range(i, 8)]
    h = [sum(sp.diff(p[i], X[k]) * XD[k] for k in range(8)) - sp.diff(t, X[i]) for i in range(8)]
    return d, [relative_trig(sp.expand(e.subs(ABSOLUTE_RATES))) for e in h]


def with_coefficients(exprs):
    """Each expression as Σ k[i]·monomial with the parameter-only coefficients k[i]."""
    coefficients = {}
    out = []
    for e in exprs:
        total = sp.S.Zero
        if e != 0:
            for powers, c in sp.Poly(e, *STATE).terms():
                c = sp.factor(c)
                if not c.is_number:
                    sign = -1 if c.could_extract_minus_sign() else 1
                    c = sign * c
                    if c not in coefficients:
                        coefficients[c] = sp.Symbol(f"k[{len(coefficients)}]")
                    c = sign * coefficients[c]
                total += c * sp.prod([s**n for s, n in zip(STATE, powers)])
        out.append(total)
    return out, list(coefficients)


# The tangent (directional derivative) of every polynomial variable along a direction of the
# state: d{name} for q_b, δ, ẋ (in the absolute rates: dw_j = Σ dq̇), and for the cosines and
# sines the chain rule through their angles (dq12 = dq1 + dq2).
DQ1, DQ2, DQ12 = sp.symbols("dq1 dq2 dq12")
TANGENT = {s: sp.Symbol(f"d{s.name}") for s in (QB, D11, D12, D21, D22, XD[0]) + W + XD[4:]}
TANGENT.update({C1: -S1 * DQ1, S1: C1 * DQ1, C2: -S2 * DQ2, S2: C2 * DQ2, C12: -S12 * DQ12, S12: C12 * DQ12})


def tangent(e):
    """The directional derivative Σ_s ∂e/∂s · ds of a polynomial in STATE (exact: the chain
    rule on the same expanded entry the model evaluates)."""
    return sp.expand(sum(sp.diff(e, s) * ds for s, ds in TANGENT.items()))


def rust(e):
    """Rust source of an expression of symbols, numbers, +, ·, integer powers."""
    if e.is_Symbol:
        return e.name
    if e.is_Integer:
        return f"{int(e)}.0"
    if e.is_Rational:
        return f"({e.p}.0 / {e.q}.0)"
    if e.is_Add:
        return rust_sum(e)
    if e.is_Mul:
        return rust_product(e)
    if e.is_Pow and e.exp.is_Integer and e.exp > 0:
        return " * ".join([factor_rust(e.base)] * int(e.exp))
    raise ValueError(f"cannot print {e!r}")


def rust_sum(e):
    """`rust` of a sum: its terms in sympy's canonical order, a negative one after " - "."""
    terms = sorted(e.args, key=sp.default_sort_key)
    out = rust(terms[0])
    for term in terms[1:]:
        if term.could_extract_minus_sign():
            out += " - " + factor_rust(-term)
        else:
            out += " + " + factor_rust(term)
    return out


def rust_product(e):
    """`rust` of a product: a leading "-", then numerator factors, then "/" and each
    denominator factor (negative powers and the denominators of rationals)."""
    if e.could_extract_minus_sign():
        return "-" + factor_rust(-e)
    numerator, denominator = [], []
    for f in sorted(e.args, key=sp.default_sort_key):
        if f.is_Pow and f.exp.is_negative:
            denominator.append(f.base ** (-f.exp))
        elif f.is_Rational and not f.is_Integer:
            if f.p != 1:
                numerator.append(sp.Integer(f.p))
            denominator.append(sp.Integer(f.q))
        else:
            numerator.append(f)
    num = " * ".join(factor_rust(f) for f in numerator) or "1.0"
    if not denominator:
        return num
    return f"{num} / " + " / ".join(factor_rust(f) for f in denominator)


def factor_rust(e):
    """`rust(e)`, parenthesised where it is an operand of · or /."""
    s = rust(e)
    return f"({s})" if (e.is_Add or e.is_Mul or e.is_Pow or s.startswith("-")) else s


HEADER = f"""\
// @generated by `{COMMAND}` (sympy {sp.__version__}) from the Lagrangian of
// docs/MODEL.md; do not edit. tests/test_codegen.py regenerates it and compares byte for byte.
"""


UPPER = [(i, j) for i in range(8) for j in range(i, 8)]


def prologue(exprs):
    """The `let`s that read x and ẋ and compute the angles' cosines and sines."""
    used = set().union(*(e.free_symbols for e in exprs)) | {Q1, Q2}
    lines = [f"    let {s.name} = x[{i}];" for i, s in enumerate(X) if s in used]
    lines += [f"    let {s.name} = x_dot[{i}];" for i, s in enumerate(XD) if s in used]
    return lines + [
        "    let w0 = x_dot[1];",
        "    let w1 = w0 + x_dot[2];",
        "    let w2 = w1 + x_dot[3];",
        "    let (s1, c1) = sin_cos(q1);",
        "    let (s2, c2) = sin_cos(q2);",
        "    let c12 = c1 * c2 - s1 * s2;",
        "    let s12 = s1 * c2 + c1 * s2;",
    ]


def body(exprs):
    """The straight-line evaluation of the upper triangle of D and of h (`exprs`: those 36
    entries, then h's 8) after common-subexpression elimination, into `d` and `h`."""
    temporaries, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"))
    d_exprs, h_exprs = reduced[: len(UPPER)], reduced[len(UPPER) :]
    lines = [f"    let {t.name} = {rust(e)};" for t, e in temporaries]
    lines += ["    let mut d = Mat8::zeros();"]
    for (i, j), e in zip(UPPER, d_exprs):
        if e == 0:
            continue
        lines.append(f"    d[({i}, {j})] = {rust(e)};")
        if i != j:
            lines.append(f"    d[({j}, {i})] = d[({i}, {j})];")
    lines += ["    let h = Vec8::from(["]
    lines += [f"        {rust(e)}," for e in h_exprs]
    return lines + ["    ]);", "    (d, h)", "}", ""]


def render_lagrangian(exprs, coefficients):
    """lagrangian.rs for the entries `exprs` of D's upper triangle and h (in the
    coefficients `coefficients`)."""
    lines = [HEADER]
    lines += [
        "//! D(x) and h(x, ẋ) of Eq. (9) as straight-line code (tools/codegen/README.md).",
        "//!",
        "//! [`coefficients`] depend on the parameters only; [`mass_and_bias`] evaluates the",
        "//! polynomial entries in q_b, δ, ẋ and the cosines and sines of q1, q2 and q1 + q2 (h",
        "//! in the absolute angular rates w_j = θ̇_j instead of q̇0, q̇1, q̇2).",
        "",
        "#![allow(clippy::all)]",
        "",
        "use crate::state::{Mat8, Vec8};",
        "use crate::trig::sin_cos;",
        "use nalgebra::Matrix4;",
        "",
        "/// Number of parameter-only coefficients of [`mass_and_bias`].",
        f"pub const N_COEFFICIENTS: usize = {len(coefficients)};",
        "",
        "/// The coefficients for the base length l0, link-1 length l1, base inertia j0, total",
        "/// mass m and the link integrals M^k_ab = ρ_k ∫ f_a f_b ds of links B1, B2",
        "/// (`kinematics::LinkIntegrals::mass`).",
        "pub fn coefficients(",
        "    l0: f64,",
        "    l1: f64,",
        "    j0: f64,",
        "    m: f64,",
        "    [mass0, mass1]: [&Matrix4<f64>; 2],",
        ") -> [f64; N_COEFFICIENTS] {",
        "    [",
    ]
    lines += [f"        {rust(c)}," for c in coefficients]
    lines += [
        "    ]",
        "}",
        "",
        "/// D(x) and h(x, ẋ) for the coefficients `k` of the robot's parameters.",
        "#[inline]",
        "pub fn mass_and_bias(k: &[f64; N_COEFFICIENTS], x: &Vec8, x_dot: &Vec8) -> (Mat8, Vec8) {",
    ]
    lines += prologue(exprs) + body(exprs)
    return "\n".join(lines)


def render_tangent(exprs):
    """lagrangian_tangent.rs: the directional derivatives of the same entries `exprs`."""
    tangents = [tangent(e) for e in exprs]
    lines = [HEADER]
    lines += [
        "//! The directional derivatives dD and dh of D(x) and h(x, ẋ) (Eq. (9)) along a",
        "//! direction (dx, dẋ), as straight-line code: sympy's derivative of each polynomial entry",
        "//! that `lagrangian::mass_and_bias` evaluates, by the chain rule through the cosines and",
        "//! sines (tools/codegen/README.md). Exact up to rounding; no difference quotient.",
        "",
        "#![allow(clippy::all)]",
        "",
        "use super::lagrangian::N_COEFFICIENTS;",
        "use crate::state::{Mat8, Vec8};",
        "use crate::trig::sin_cos;",
        "",
        "/// dD and dh at (x, ẋ) along (dx, dẋ), for the coefficients `k` of the robot's parameters.",
        "#[inline]",
        "pub fn mass_and_bias_tangent(",
        "    k: &[f64; N_COEFFICIENTS],",
        "    x: &Vec8,",
        "    x_dot: &Vec8,",
        "    dx: &Vec8,",
        "    dx_dot: &Vec8,",
        ") -> (Mat8, Vec8) {",
    ]
    used = set().union(*(e.free_symbols for e in tangents))
    lines += prologue(tangents)
    lines += [f"    let {TANGENT[s].name} = dx[{i}];" for i, s in enumerate(X) if TANGENT.get(s) in used]
    lines += [f"    let {TANGENT[s].name} = dx_dot[{i}];" for i, s in enumerate(XD) if TANGENT.get(s) in used]
    lines += [
        "    let dq1 = dx[2];",
        "    let dq2 = dx[3];",
        "    let dq12 = dq1 + dq2;",
        "    let dw0 = dx_dot[1];",
        "    let dw1 = dw0 + dx_dot[2];",
        "    let dw2 = dw1 + dx_dot[3];",
    ]
    lines += body(tangents)
    return "\n".join(lines)


def elimination_order(nonzero):
    """Greedy minimum degree on the graph of D's structural nonzeros (ties: lowest index)."""
    graph = {i: {j for j in range(8) if j != i and nonzero(i, j)} for i in range(8)}
    order = []
    while graph:
        v = min(graph, key=lambda i: (len(graph[i]), i))
        neighbours = graph.pop(v)
        for a in neighbours:
            graph[a] |= neighbours - {a}
            graph[a].discard(v)
        order.append(v)
    return order


def render_solve(d):
    """mass_solve.rs: D ẍ = b by a Cholesky factorisation unrolled over the structural
    nonzeros of the upper triangle `d` of D, in a fill-reducing order."""
    zero = {(i, j) for (i, j), e in zip(UPPER, d) if e == 0}
    order = elimination_order(lambda i, j: (min(i, j), max(i, j)) not in zero)
    # l[(i, j)], i after j in the order: the factor's structural nonzeros.
    l_nonzero = set()
    for n, j in enumerate(order):
        for i in order[n + 1 :]:
            if (min(i, j), max(i, j)) not in zero or any(
                (i, k) in l_nonzero and (j, k) in l_nonzero for k in order[:n]
            ):
                l_nonzero.add((i, j))
    lines = [HEADER]
    lines += [
        "//! The solve of D ẍ = b (Eq. (9)) by a Cholesky factorisation D = L Lᵀ unrolled over the",
        "//! structural nonzeros of D (its zeros are exact: tools/codegen/README.md), in the",
        "//! fill-reducing elimination order "
        + ", ".join(["q_b", "q0", "q1", "q2", "δ11", "δ12", "δ21", "δ22"][v] for v in order)
        + ".",
        "",
        "#![allow(clippy::all)]",
        "",
        "use crate::state::{Mat8, Vec8};",
        "",
        "/// ẍ with D ẍ = b, or `None` if D is not positive definite. Reads the lower triangle of D.",
        "#[inline]",
        "pub fn solve(d: &Mat8, b: &Vec8) -> Option<Vec8> {",
    ]

    def lname(i, j):
        return f"l{i}{j}"

    for n, j in enumerate(order):
        terms = "".join(f" - {lname(j, k)} * {lname(j, k)}" for k in order[:n] if (j, k) in l_nonzero)
        lines.append(f"    let s = d[({j}, {j})]{terms};")
        lines.append("    if !(s > 0.0) {")
        lines.append("        return None;")
        lines.append("    }")
        lines.append(f"    let {lname(j, j)} = s.sqrt();")
        lines.append(f"    let r{j} = 1.0 / {lname(j, j)};")
        for i in order[n + 1 :]:
            if (i, j) not in l_nonzero:
                continue
            a = f"d[({max(i, j)}, {min(i, j)})]" if (min(i, j), max(i, j)) not in zero else "0.0"
            terms = "".join(
                f" - {lname(i, k)} * {lname(j, k)}" for k in order[:n] if (i, k) in l_nonzero and (j, k) in l_nonzero
            )
            value = f"({a}{terms})" if terms else a
            lines.append(f"    let {lname(i, j)} = {value} * r{j};")
    lines.append("    // L z = b, then Lᵀ ẍ = z.")
    for n, i in enumerate(order):
        terms = "".join(f" - {lname(i, k)} * z{k}" for k in order[:n] if (i, k) in l_nonzero)
        lines.append(f"    let z{i} = (b[{i}]{terms}) * r{i};")
    for n in reversed(range(8)):
        i = order[n]
        terms = "".join(f" - {lname(k, i)} * x{k}" for k in order[n + 1 :] if (k, i) in l_nonzero)
        lines.append(f"    let x{i} = (z{i}{terms}) * r{i};")
    lines.append("    Some(Vec8::from([" + ", ".join(f"x{i}" for i in range(8)) + "]))")
    lines += ["}", ""]
    return "\n".join(lines)


def render():
    """{file name: text} of every generated file."""
    d, h = mass_and_bias()
    exprs, coefficients = with_coefficients(d + h)
    return {
        "lagrangian.rs": render_lagrangian(exprs, coefficients),
        "lagrangian_tangent.rs": render_tangent(exprs),
        "mass_solve.rs": render_solve(d),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed file instead of writing it")
    args = parser.parse_args()
    for name, text in render().items():
        path = GENERATED / name
        if args.check:
            if not path.exists() or path.read_text() != text:
                sys.exit(f"{path.relative_to(ROOT)} differs from what {COMMAND} generates")
            print(f"{path.relative_to(ROOT)} is up to date")
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
