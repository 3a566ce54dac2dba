"""The generated Rust (tools/codegen/README.md) is what its generator writes today: each
generator is run into memory and compared byte for byte with the committed file."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_generated_mass_matrix_and_bias_are_up_to_date():
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "codegen" / "generate.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stdout + run.stderr
