"""The Rust Riccati solver (numerics::care, through `flexrobot-care` of spacerobot-study) against scipy."""

import subprocess

import numpy as np
import pytest
from conftest import ROOT
from scipy.linalg import solve_continuous_are

BIN = ROOT / "target" / "release" / "flexrobot-care"


@pytest.fixture(scope="module")
def care():
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "spacerobot-study", "--bin", "flexrobot-care"],
        cwd=ROOT,
        check=True,
    )
    return str(BIN)


def residual(a, b, q, r, p):
    """Relative residual of AᵀP + PA − PBR⁻¹BᵀP + Q = 0."""
    quad = p @ b @ np.linalg.solve(r, b.T) @ p
    res = a.T @ p + p @ a - quad + q
    return np.linalg.norm(res) / (
        np.linalg.norm(a.T @ p) + np.linalg.norm(p @ a) + np.linalg.norm(quad) + np.linalg.norm(q)
    )


def parse(lines, r, c):
    return np.array([[float(x) for x in lines.pop(0).split()] for _ in range(r)]).reshape(r, c)


def solve(care, a, b, q, r):
    n, m = b.shape
    text = f"{n} {m}\n" + "\n".join(" ".join(repr(float(x)) for x in mat.ravel()) for mat in (a, b, q, r))
    done = subprocess.run([care, "solve"], input=text, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return parse(done.stdout.splitlines(), n, n)


def test_actual_slow_and_fast_designs_match_scipy(care):
    lines = subprocess.run([care, "design"], capture_output=True, text=True, check=True).stdout.splitlines()
    names = []
    while lines:
        names.append(lines.pop(0))
        n, m = map(int, lines.pop(0).split())
        a, b, q, r, p = (
            parse(lines, n, n),
            parse(lines, n, m),
            parse(lines, n, n),
            parse(lines, m, m),
            parse(lines, n, n),
        )
        p_ref = solve_continuous_are(a, b, q, r)
        print(
            f"{names[-1]}: n={n} residual ours {residual(a, b, q, r, p):.1e}, scipy {residual(a, b, q, r, p_ref):.1e}, "
            f"|P - P_scipy|/|P_scipy| = {np.linalg.norm(p - p_ref) / np.linalg.norm(p_ref):.1e}"
        )
        assert residual(a, b, q, r, p) <= 1e-9
        assert np.linalg.norm(p - p_ref) <= 1e-8 * np.linalg.norm(p_ref)
        k = np.linalg.solve(r, b.T @ p)
        assert np.max(np.linalg.eigvals(a - b @ k).real) < 0
    assert names == ["virtual force (slow)", "fast subsystem"]


def test_random_stabilisable_systems(care):
    rng = np.random.default_rng(20211209)
    worst = 0.0
    for case in range(40):
        n, m = rng.integers(1, 11), rng.integers(1, 4)
        a = rng.normal(size=(n, n)) + (0.5 if case % 2 else -0.5) * np.eye(n)  # half of them unstable
        b = rng.normal(size=(n, m))
        c = rng.normal(size=(n, n))
        q = c @ c.T + 1e-3 * np.eye(n)
        d = rng.normal(size=(m, m))
        r = d @ d.T + np.eye(m)
        p = solve(care, a, b, q, r)
        worst = max(worst, residual(a, b, q, r, p))
        p_ref = solve_continuous_are(a, b, q, r)
        assert np.linalg.norm(p - p_ref) <= 1e-7 * np.linalg.norm(p_ref), case
    print(f"worst relative residual over 40 random systems: {worst:.1e}")
    assert worst <= 1e-9


def test_unstabilisable_system_is_an_error(care):
    a = np.diag([1.0, -1.0])  # the unstable mode is not reachable from b
    b = np.array([[0.0], [1.0]])
    text = "2 1\n" + "\n".join(" ".join(map(str, x.ravel())) for x in (a, b, np.eye(2), np.eye(1)))
    done = subprocess.run([care, "solve"], input=text, capture_output=True, text=True)
    assert done.returncode == 1 and "stabilis" in done.stdout
