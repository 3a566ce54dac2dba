#!/usr/bin/env python3
"""The lint that keeps facts in one place (`make lint`, and so CI).

Four rules over the files git tracks:

- ``stale-path``: every repository path cited in code, comments and docs exists, from the
  repository's root or from a folder above the citing file (a crate's files may cite
  ``src/...`` from the crate's folder).
- ``measured-figure``: no measured figure in a Rust comment (``//``, ``///``, ``//!``) or a
  Python comment or docstring. Figures live in ``docs/`` and are cited from there. What
  counts as measured is what only a run can give: a percentage with decimals, a time in
  micro- or nanoseconds, a count of instructions or executions, a number in scientific
  notation with a decimal mantissa, or a number right after the word "measured". Limits,
  tolerances and the paper's values (``1e-8``, ``±20 %``, ``0.01 s``) are choices, not
  measurements, and pass.
- ``long-function``: no Python function longer than ``MAX_LINES`` lines (Rust's limit is
  clippy's ``too_many_lines``, configured in ``clippy.toml`` with the same number).
- ``unsafe-code``: every crate root except those at the C boundary (the exporter, the
  importer, the conformance kit, the fuzzing harness) declares ``#![forbid(unsafe_code)]``.

Usage: ``tools/factlint.py [ROOT]``; prints ``file:line: rule: message`` per finding and
exits 1 if there is any.
"""

from __future__ import annotations

import ast
import io
import re
import subprocess
import sys
import tokenize
from dataclasses import dataclass
from pathlib import Path

# The limit of a function's length, in lines from its first to its last (Python here,
# Rust in clippy.toml): a function that fits on a screen and a half is read in one go.
MAX_LINES = 100

# Files whose text is not ours to keep short: generated straight-line code.
GENERATED = ("flexrobot/src/generated/",)

# The crates that may hold `unsafe`, the C boundary: the exporter of the FMI 2.0 and 3.0 C
# ABI (the layer), the importer (fmi-import, what the engine calls through), and the two
# drivers of raw C calls by design: the conformance kit (fmi-conformance) and the fuzzing
# harness.
UNSAFE_ALLOWED = ("fmi2-export", "importer", "conformance", "fuzz")

CITED_SUFFIXES = "rs|py|md|toml|c|h|sh|json|xml|txt|png|html|gif|csv|ssv|ssd"

MEASURED = (
    ("a percentage with decimals", re.compile(r"\d+\.\d+\s?%")),
    ("a time in micro- or nanoseconds", re.compile(r"\b\d+(?:\.\d+)?\s?(?:µs|us|ns)\b")),
    (
        "a count of instructions or executions",
        re.compile(r"\b\d[\d,.]*k?\s+(?:instructions|executions|exec/s|loops/s|runs/s)\b"),
    ),
    ("a number with a decimal mantissa and an exponent", re.compile(r"\b\d\.\d+e[-+]?\d+\b")),
    (
        "a number after 'measured'",
        re.compile(r"\bmeasured\b:?(?:\s+[^\s\d]\S*){0,3}\s+[~≈(]?\d+(?:\.\d+)?(?![.\d])"),
    ),
)


@dataclass(frozen=True)
class Finding:
    path: str
    line: int
    rule: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.rule}: {self.message}"


def tracked(root: Path) -> list[str]:
    """The files git tracks under `root`."""
    out = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True)
    return out.stdout.split()


def stale_paths(files: list[str], texts: dict[str, str]) -> list[Finding]:
    """Repository paths cited in `texts` that are neither a tracked file nor a folder."""
    known, dirs = set(files), set()
    for f in files:
        parts = f.split("/")
        dirs.update("/".join(parts[:i]) for i in range(1, len(parts)))
    top = sorted({f.split("/")[0] for f in files if "/" in f} - {".ci"})
    if not top:
        return []
    roots = "|".join(map(re.escape, top))
    pattern = re.compile(rf"(?<![\w./-])((?:{roots})/[\w./-]*\w\.(?:{CITED_SUFFIXES}))\b")
    found = []
    for f, text in texts.items():
        bases = [""] + ["/".join(f.split("/")[:i]) + "/" for i in range(1, f.count("/") + 1)]
        for m in pattern.finditer(text):
            cited = m.group(1)
            if any(c in cited for c in "*<{") or any(b + cited in known or b + cited in dirs for b in bases):
                continue
            line = text.count("\n", 0, m.start()) + 1
            found.append(Finding(f, line, "stale-path", f"cites {cited}, which does not exist"))
    return found


def rust_comments(text: str) -> list[tuple[int, str]]:
    """(line, text) of each Rust comment: whole-line ones and trailing `// ...`."""
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        stripped = line.lstrip()
        if stripped.startswith("//"):
            out.append((n, stripped))
            continue
        k = line.find(" // ")
        if k >= 0 and line.count('"', 0, k) % 2 == 0:
            out.append((n, line[k + 1 :]))
    return out


def python_comments(text: str) -> list[tuple[int, str]]:
    """(line, text) of each Python comment and each line of a docstring."""
    out = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.COMMENT:
                out.append((tok.start[0], tok.string))
        tree = ast.parse(text)
    except (SyntaxError, tokenize.TokenError):
        return out
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                doc = body[0].value
                if isinstance(doc.value, str):
                    out.extend((doc.lineno + i, s) for i, s in enumerate(doc.value.splitlines()))
    return out


def measured_figures(texts: dict[str, str]) -> list[Finding]:
    """Comments (Rust, Python) that state a measured figure."""
    found = []
    for f, text in texts.items():
        if f.startswith(GENERATED):
            continue
        if f.endswith(".rs"):
            comments = rust_comments(text)
        elif f.endswith(".py"):
            comments = python_comments(text)
        else:
            continue
        for line, comment in comments:
            for what, pattern in MEASURED:
                m = pattern.search(comment)
                if m:
                    message = f"{what} in a comment ({m.group(0)!r}): put the figure in docs/ and cite it"
                    found.append(Finding(f, line, "measured-figure", message))
                    break
    return found


def long_functions(texts: dict[str, str]) -> list[Finding]:
    """Python functions longer than MAX_LINES lines."""
    found = []
    for f, text in texts.items():
        if not f.endswith(".py"):
            continue
        try:
            tree = ast.parse(text)
        except SyntaxError as e:
            found.append(Finding(f, e.lineno or 1, "long-function", f"does not parse: {e.msg}"))
            continue
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                n = node.end_lineno - first + 1
                if n > MAX_LINES:
                    message = f"`{node.name}` has {n} lines (at most {MAX_LINES}): split it at its seams"
                    found.append(Finding(f, node.lineno, "long-function", message))
    return found


def crate_roots(files: list[str]) -> list[str]:
    """The root source file of every library and binary of every Cargo package."""
    packages = [f.rsplit("/", 1)[0] if "/" in f else "" for f in files if f.endswith("Cargo.toml")]
    roots = []
    for pkg in packages:
        prefix = f"{pkg}/" if pkg else ""
        for f in files:
            rel = f[len(prefix) :] if f.startswith(prefix) else None
            if rel is None or any(f.startswith(f"{p}/") for p in packages if p != pkg and p.startswith(prefix)):
                continue
            if rel in ("src/lib.rs", "src/main.rs") or re.fullmatch(r"src/bin/[^/]+\.rs", rel):
                roots.append(f)
    return roots


def unsafe_code(files: list[str], texts: dict[str, str]) -> list[Finding]:
    """Crate roots outside UNSAFE_ALLOWED without `#![forbid(unsafe_code)]`."""
    found = []
    for f in crate_roots(files):
        if f.startswith(tuple(f"{a}/" for a in UNSAFE_ALLOWED)):
            continue
        if "#![forbid(unsafe_code)]" not in texts.get(f, ""):
            found.append(Finding(f, 1, "unsafe-code", "a crate root without #![forbid(unsafe_code)]"))
    return found


def lint(root: Path, files: list[str] | None = None) -> list[Finding]:
    """Every finding of the four rules over `files` (default: what git tracks)."""
    files = tracked(root) if files is None else files
    texts = {}
    for f in files:
        if f.endswith((".rs", ".py", ".md", ".toml", ".sh")) or f == "Makefile":
            try:
                texts[f] = (root / f).read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError):
                continue
    cited = {f: t for f, t in texts.items() if "/corpus/" not in f}
    return stale_paths(files, cited) + measured_figures(texts) + long_functions(texts) + unsafe_code(files, texts)


def main(argv: list[str]) -> int:
    root = Path(argv[1] if len(argv) > 1 else ".").resolve()
    findings = lint(root)
    for finding in findings:
        print(finding)
    if findings:
        print(f"factlint: {len(findings)} finding(s)", file=sys.stderr)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
