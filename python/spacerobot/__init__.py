"""Co-simulation tools for the FlexibleSpaceRobot and IfsmController FMUs (FMPy)."""

from pathlib import Path

#: The repository this package is installed from (editable, by `make setup`).
REPO = Path(__file__).resolve().parents[2]
#: Where `make fmus` writes the FMUs: the scripts' default FMUs.
DIST = REPO / "dist"
PLANT_FMU = str(DIST / "FlexibleSpaceRobot.fmu")
CONTROLLER_FMU = str(DIST / "IfsmController.fmu")
