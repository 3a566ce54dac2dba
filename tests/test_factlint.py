"""tools/factlint.py, the lint that keeps facts in one place, on constructed files: each rule
fires on what it exists to catch and stays quiet on what it must let pass."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("factlint", ROOT / "tools/factlint.py")
factlint = importlib.util.module_from_spec(_spec)
sys.modules["factlint"] = factlint  # dataclasses look their module up there
_spec.loader.exec_module(factlint)


def rules(tmp_path: Path, files: dict[str, str]) -> list[tuple[str, str]]:
    """(path, rule) of each finding over `files` written into a fresh git repository."""
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    subprocess.run(["git", "add", "."], cwd=tmp_path, check=True)
    return [(f.path, f.rule) for f in factlint.lint(tmp_path)]


CRATE = {"core/Cargo.toml": "[package]\n", "core/src/lib.rs": "#![forbid(unsafe_code)]\n"}


def test_a_clean_tree_passes(tmp_path):
    files = dict(CRATE)
    files["notes/RUNS.md"] = "See `core/src/lib.rs` and `notes/RUNS.md`; it ran 96.7 % of the draws.\n"
    files["core/src/step.rs"] = "/// Tolerance 1e-8, lengths within ±2 %, a 0.01 s step; measured with fmusim 0.8.0.\n"
    files["scripts/x.py"] = '"""A tool."""\n\n\ndef f():\n    """Within 1e-6 of the reference."""\n    return 1\n'
    assert rules(tmp_path, files) == []


def test_the_repository_passes():
    assert [str(f) for f in factlint.lint(ROOT)] == []


def test_a_cited_path_that_does_not_exist_fails(tmp_path):
    files = dict(CRATE)
    files["scripts/kept.py"] = ""
    files["core/src/a.rs"] = "//! Driven by `scripts/gone.py`, not `scripts/kept.py`, as in `src/lib.rs`.\n"
    assert rules(tmp_path, files) == [("core/src/a.rs", "stale-path")]


@pytest.mark.parametrize(
    "comment",
    [
        "// 96.7 % of the draws track",
        "/// one step takes 29 µs",
        "//! 28,255 instructions per step",
        "// energy drift 8.233e-8 over 10 s",
        "let x = 1; // measured 0.33 rad",
    ],
)
def test_a_measured_figure_in_a_rust_comment_fails(tmp_path, comment):
    files = dict(CRATE)
    files["core/src/a.rs"] = comment + "\n"
    assert rules(tmp_path, files) == [("core/src/a.rs", "measured-figure")]


def test_a_measured_figure_in_a_python_docstring_or_comment_fails(tmp_path):
    files = {
        "a.py": '"""The loop runs 4.4 loops/s."""\n',
        "b.py": "x = 1  # measured 2.00\n",
        "c.py": 'def f():\n    """Drift: 1.29e-9."""\n',
    }
    assert sorted(rules(tmp_path, files)) == [(f, "measured-figure") for f in ("a.py", "b.py", "c.py")]


def test_an_over_long_python_function_fails(tmp_path):
    body = "".join(f"    x{i} = {i}\n" for i in range(factlint.MAX_LINES))
    files = {"long.py": "def f():\n" + body, "short.py": "def g():\n" + body[: -len("    x99 = 99\n")]}
    assert rules(tmp_path, files) == [("long.py", "long-function")]


def test_a_crate_root_without_forbid_unsafe_fails(tmp_path):
    files = {
        "core/Cargo.toml": "[package]\n",
        "core/src/lib.rs": "pub fn f() {}\n",
        "core/src/bin/tool.rs": "#![forbid(unsafe_code)]\nfn main() {}\n",
        "fmi2-export/Cargo.toml": "[package]\n",
        "fmi2-export/src/lib.rs": "pub unsafe fn abi() {}\n",
    }
    assert rules(tmp_path, files) == [("core/src/lib.rs", "unsafe-code")]
