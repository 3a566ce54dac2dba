"""The package's layout:

- where the scripts find the FMUs without --plant / --controller (spacerobot.find_fmu):
  $SPACEROBOT_DIST alone if set, else ./dist, else the source tree's dist/; a missing FMU
  is an error that names every place looked at;
- importing the studies (reproduce, sweep, tune; what Dask workers import) loads no
  matplotlib: only drawing does;
- each FMU's documentation/index.html lists its inputs and outputs as its model
  description has them (generated from the same table) and every variable in its table.
"""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import spacerobot
from conftest import DIST, ROOT


def test_the_setting_wins_and_is_the_only_place_looked_at(tmp_path, monkeypatch):
    (tmp_path / spacerobot.PLANT_NAME).write_bytes(b"")
    monkeypatch.setenv("SPACEROBOT_DIST", str(tmp_path))
    assert spacerobot.plant_fmu() == str(tmp_path / spacerobot.PLANT_NAME)
    with pytest.raises(FileNotFoundError) as e:
        spacerobot.controller_fmu()  # not in the folder the setting names: no fallback
    assert str(tmp_path / spacerobot.CONTROLLER_NAME) in str(e.value) and "./dist" not in str(e.value)


def test_the_working_directory_before_the_source_tree(tmp_path, monkeypatch):
    monkeypatch.delenv("SPACEROBOT_DIST", raising=False)
    monkeypatch.chdir(tmp_path)
    assert spacerobot.plant_fmu() == str(DIST / spacerobot.PLANT_NAME)  # the source tree's (editable install)
    (tmp_path / "dist").mkdir()
    (tmp_path / "dist" / spacerobot.PLANT_NAME).write_bytes(b"")
    assert spacerobot.plant_fmu() == str(tmp_path / "dist" / spacerobot.PLANT_NAME)
    assert spacerobot.source_tree() == ROOT


def test_a_missing_fmu_is_a_usage_error_naming_where_it_looked(tmp_path):
    script = Path(sys.executable).parent / "spacerobot-reproduce"
    env = {"PATH": "/usr/bin:/bin", "SPACEROBOT_DIST": str(tmp_path / "nowhere")}
    p = subprocess.run([script, "--out", str(tmp_path)], capture_output=True, text=True, env=env)
    assert p.returncode == 2, p.stderr
    assert f"{tmp_path / 'nowhere' / spacerobot.PLANT_NAME}" in p.stderr and "make fmus" in p.stderr


def test_importing_the_studies_loads_no_matplotlib():
    code = "import sys, spacerobot.reproduce, spacerobot.sweep, spacerobot.tune; print('matplotlib' in sys.modules)"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "False"


@pytest.mark.parametrize("fmu", [spacerobot.PLANT_NAME, spacerobot.CONTROLLER_NAME])
def test_the_documentation_is_the_model_descriptions(fmu):
    from fmpy import read_model_description

    path = DIST / fmu
    md = read_model_description(str(path))
    with zipfile.ZipFile(path) as z:
        html = z.read("documentation/index.html").decode()
    for causality, label in (("input", "Inputs"), ("output", "Outputs")):
        names = [v.name for v in md.modelVariables if v.causality == causality]
        listed = re.search(rf"<p>{label} \((\d+)\): (.*?)\.</p>", html)
        assert listed, label
        assert int(listed.group(1)) == len(names)
        assert re.findall(r"<code>(.*?)</code>", listed.group(2)) == names
    rows = [r for r in re.findall(r"<tr><td><code>(.*?)</code></td>", html) if not r.startswith("binaries/")]
    assert rows == [v.name for v in md.modelVariables]
    assert "at the measured state." not in html.replace("not at the measured state.", "")
