"""Every snippet of docs/USAGE.md runs as written.

Each ```python block is run by the venv's Python, each ```sh block by bash, in a fresh
process from the repository root (as a user who pasted it there would), with the venv's
bin/ first on PATH. A snippet passes when it exits with 0; the snippets print what they
computed and end with a check of their own where the result has a known property.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
USAGE = ROOT / "docs" / "USAGE.md"


def snippets():
    """(id, language, code) for every runnable block, the id from the nearest heading."""
    heading, count, out = "top", {}, []
    fence = re.compile(r"^```(python|sh)\s*$")
    lines = USAGE.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            heading = re.sub(r"[^a-z0-9]+", "-", line.lstrip("#").strip().lower()).strip("-")
        m = fence.match(line)
        if m:
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            count[heading] = count.get(heading, 0) + 1
            out.append((f"{heading}-{count[heading]}", m.group(1), "\n".join(lines[i + 1 : j]) + "\n"))
            i = j
        i += 1
    return out


SNIPPETS = snippets()


def test_usage_has_a_snippet_per_importer():
    ids = " ".join(s[0] for s in SNIPPETS)
    for topic in ("fmpy", "ssp", "ecospy", "fmucontainer", "third-party", "fmi-sim", "sweep", "tuning"):
        assert topic in ids, f"docs/USAGE.md has no runnable snippet under a heading about {topic}"


@pytest.mark.parametrize("lang,code", [s[1:] for s in SNIPPETS], ids=[s[0] for s in SNIPPETS])
def test_snippet_runs(lang, code):
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    cmd = [sys.executable, "-c", code] if lang == "python" else ["bash", "-euo", "pipefail", "-c", code]
    p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"exit {p.returncode}\n--- stdout\n{p.stdout[-3000:]}\n--- stderr\n{p.stderr[-3000:]}"
