"""Co-simulation tools for the FlexibleSpaceRobot and IfsmController FMUs (FMPy).

Where the scripts find the FMUs when no `--plant` / `--controller` (or `--fmu`) is given,
first match wins (`dist_dirs`):

1. the folder named by the environment variable SPACEROBOT_DIST, if it is set (and then
   only there: a setting that points at the wrong place is an error, not a fallback);
2. `dist/` in the current working directory;
3. `dist/` of the source tree the package is installed from (editable, by `make setup`):
   the nearest folder above the package that holds `python/pyproject.toml`.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The environment variable that names the folder of the FMUs.
DIST_VARIABLE = "SPACEROBOT_DIST"
PLANT_NAME = "FlexibleSpaceRobot.fmu"
CONTROLLER_NAME = "IfsmController.fmu"


def source_tree() -> Path | None:
    """The repository this package is installed from when installed editable, else None."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "python" / "pyproject.toml").is_file():
            return parent
    return None


def dist_dirs() -> list[tuple[str, Path]]:
    """(how it was chosen, folder) in search order: SPACEROBOT_DIST alone if set, else
    ./dist and the source tree's dist/."""
    setting = os.environ.get(DIST_VARIABLE)
    if setting:
        return [(f"${DIST_VARIABLE}", Path(setting))]
    dirs = [("./dist", Path.cwd() / "dist")]
    tree = source_tree()
    if tree is not None:
        dirs.append(("the source tree's dist/", tree / "dist"))
    return dirs


def find_fmu(name: str) -> str:
    """The path of the FMU file `name` (e.g. FlexibleSpaceRobot.fmu) in the first folder of
    `dist_dirs()` that has it; FileNotFoundError naming every place looked at otherwise."""
    dirs = dist_dirs()
    for _, folder in dirs:
        path = folder / name
        if path.is_file():
            return str(path)
    looked = "; ".join(f"{label}: {folder / name}" for label, folder in dirs)
    hint = "" if os.environ.get(DIST_VARIABLE) else f", or set {DIST_VARIABLE} to the folder that holds it"
    raise FileNotFoundError(
        f"{name} not found (looked in {looked}). Build it with `make fmus`{hint}, or pass its path as an argument."
    )


def plant_fmu() -> str:
    """The default plant FMU, FlexibleSpaceRobot.fmu (see `find_fmu`)."""
    return find_fmu(PLANT_NAME)


def controller_fmu() -> str:
    """The default controller FMU, IfsmController.fmu (see `find_fmu`)."""
    return find_fmu(CONTROLLER_NAME)


#: The help text of the scripts' FMU arguments.
FMU_HELP = f"default: found in ${DIST_VARIABLE}, ./dist or the source tree's dist/"


def fmu_argument(parser, path: str | None, default) -> str:
    """A script's FMU argument: `path` if given (it must exist), else `default()` (e.g.
    `plant_fmu`); either failure is the argparse parser's error, naming the path(s)."""
    if path is not None:
        if not Path(path).is_file():
            parser.error(f"{path}: no such FMU file")
        return path
    try:
        return default()
    except FileNotFoundError as e:
        parser.error(str(e))
