"""The portable release: the FMUs `make dist` writes, each platform's binary run or checked.

`make test-dist` runs this file (`make test` leaves it out: its dist/ holds host-only FMUs):
- win64: our conformance tests and our native master (tools/closed-loop), both built for
  x86_64-pc-windows-gnu, run the shipped DLLs under wine (`/usr/lib/wine/wine64`), with a
  test-only stand-in for Windows' bcryptprimitives.dll, which Wine 8 lacks
  (tests/wine/bcryptprimitives.c); FMPy's remoting (linux64 client, win64 server) too;
- linux64: the master, built for glibc 2.17, runs the shipped shared objects under the
  loader of Debian 11 (glibc 2.31, a debootstrap into $(TOOLS)/bullseye, `OLD_USERLAND`), where the
  host build cannot load; the newest symbol version is checked;
- darwin64: checked, not run (no macOS here): both architectures, exports, imports,
  minimum OS;
- aarch64-linux (FMI 3.0 only): the master built for aarch64 (glibc 2.17) runs the shipped
  shared objects under qemu-user with Debian's arm64 glibc (`qemu-aarch64-static -L
  /usr/aarch64-linux-gnu`), compared with x86_64; the newest symbol version is checked;
- the FMI 3.0 FMUs ship the FMI 2.0 ones' libraries (the darwin ones as thin slices);
- every binary exports exactly the 44 fmi2* and the 75 fmi3* functions; FMPy's validation
  and fmutool -check pass on the portable FMUs of both versions.

The cross builds need `make test-dist`'s environment (the Makefile's CROSS_ENV).
"""

import io
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import lief
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "dist"
TARGET = ROOT / "target"
FMUS = ("FlexibleSpaceRobot", "IfsmController")
WINE = "/usr/lib/wine/wine64"
WINDOWS = "x86_64-pc-windows-gnu"
GLIBC_217 = "x86_64-unknown-linux-gnu.2.17"
# The platform table of packaging (the one place that lists them), one block per platform.
_BLOCKS = [b for b in (ROOT / "packaging/src/platform.rs").read_text().split("    Platform {")[1:] if "extension:" in b]


def _field(block, name):
    return re.search(rf'{name}: "([^"]+)"', block, re.S).group(1)


# FMI 2.0 folder -> its fields (platforms FMI 2.0 names).
PLATFORMS = {
    m.group(1): {"extension": _field(b, "extension"), "minimum_os": _field(b, "minimum_os")}
    for b in _BLOCKS
    if (m := re.search(r'folder: Some\("([^"]+)"\)', b))
}
# FMI 3.0 platform tuple -> its fields.
TUPLES = {
    t: {"extension": _field(b, "extension"), "minimum_os": _field(b, "minimum_os")}
    for b in _BLOCKS
    for t in re.findall(r'tuple: "([^"]+)"', b)
}
AARCH64_GLIBC_217 = "aarch64-unknown-linux-gnu.2.17"
QEMU = ["qemu-aarch64-static", "-L", "/usr/aarch64-linux-gnu"]
# The output that stays within the integrator's tolerance over the horizon (2 s).
COORDINATES = ("q_b", "q0", "q1", "q2")
ROTORS = ("qm1", "qm2")
POSITIONS = COORDINATES + ROTORS


def run(cmd, **kwargs):
    """Runs a command; on failure, the test fails showing its output."""
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{' '.join(map(str, cmd))}: exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    return done.stdout


def cargo(*args, cwd=ROOT, env=None):
    return run([os.environ.get("CARGO", "cargo"), *args], cwd=cwd, env=env, timeout=1800)


def zigbuild(*args):
    """cargo-zigbuild, from the target directory (see packaging/src/compile.rs)."""
    TARGET.mkdir(exist_ok=True)
    return cargo("zigbuild", "--manifest-path", ROOT / "Cargo.toml", *args, cwd=TARGET)


@pytest.fixture(scope="session")
def binaries(tmp_path_factory):
    """(FMU, platform folder or FMI 3.0 tuple) -> its binary, extracted from dist/<FMU>.fmu
    (FMI 2.0 folders) and dist/fmi3/<FMU>.fmu (tuples)."""
    out = {}
    for fmu in FMUS:
        for path, folders in [(DIST / f"{fmu}.fmu", PLATFORMS), (DIST / "fmi3" / f"{fmu}.fmu", TUPLES)]:
            assert path.exists(), f"{path} is missing: run `make dist`"
            folder = tmp_path_factory.mktemp(fmu)
            with zipfile.ZipFile(path) as z:
                z.extractall(folder)
            for platform, p in folders.items():
                out[fmu, platform] = folder / "binaries" / platform / f"{fmu}.{p['extension']}"
    return out


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """The environment for wine: its own prefix ($WINEPREFIX, which `make test-dist` sets to
    $(TOOLS)/wine; else .tools/wine), quiet, with the test-only bcryptprimitives.dll
    stand-in in the prefix's system32, where Windows keeps the real one (FMPy's loader does
    not search PATH for an FMU's dependencies)."""
    assert Path(WINE).exists(), f"{WINE} is missing: apt-get install wine64"
    prefix = Path(os.environ.get("WINEPREFIX", ROOT / ".tools/wine"))
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all")
    system32 = prefix / "drive_c/windows/system32"
    if not system32.exists():
        run([WINE, "wineboot", "--init"], env=env, timeout=300)
    c_file = ROOT / "tests/wine/bcryptprimitives.c"
    run(["x86_64-w64-mingw32-gcc", "-shared", "-O2", "-o", system32 / "bcryptprimitives.dll", c_file, "-ladvapi32"])
    return env


@pytest.fixture(scope="session")
def masters():
    """tools/closed-loop built for Windows, for glibc 2.17 and for aarch64 (glibc 2.17)."""
    cargo("build", "--release", "--quiet", "-p", "closed-loop", "--target", WINDOWS)
    zigbuild("--release", "--quiet", "-p", "closed-loop", "--target", GLIBC_217)
    zigbuild("--release", "--quiet", "-p", "closed-loop", "--target", AARCH64_GLIBC_217)
    return {
        "win64": TARGET / WINDOWS / "release/closed-loop.exe",
        "linux64": TARGET / "x86_64-unknown-linux-gnu/release/closed-loop",
        "aarch64-linux": TARGET / "aarch64-unknown-linux-gnu/release/closed-loop",
    }


@pytest.fixture(scope="session")
def old_userland():
    """Debian 11's root file system and a command prefix running a program with its loader."""
    root = Path(os.environ.get("OLD_USERLAND", ROOT / ".tools/bullseye"))
    libs = [root / "lib/x86_64-linux-gnu", root / "usr/lib/x86_64-linux-gnu"]
    loader = libs[0] / "ld-linux-x86-64.so.2"
    assert loader.exists(), f"{loader} is missing: `make test-dist` debootstraps Debian 11 into {root}"
    return [loader, "--library-path", ":".join(map(str, libs))]


def closed_loop(prefix, master, binaries, platform, env=None):
    """The 10 s closed loop of tools/closed-loop on one platform's binaries, as a record array."""
    out = run(
        [*prefix, master, binaries["FlexibleSpaceRobot", platform], binaries["IfsmController", platform]],
        env=env,
        timeout=600,
    )
    return np.genfromtxt(io.StringIO(out), delimiter=",", names=True)


@pytest.fixture(scope="session")
def runs(binaries, masters, wine, old_userland):
    """The closed loop: linux64 natively (glibc here), linux64 under Debian 11's loader
    (glibc 2.31, the same binaries), win64 under wine, and the FMI 3.0 FMUs' aarch64-linux
    binaries under qemu-user (Debian's arm64 glibc, the version of this machine's)."""
    return {
        "linux64": closed_loop([], masters["linux64"], binaries, "linux64"),
        "debian11": closed_loop(old_userland, masters["linux64"], binaries, "linux64"),
        "win64": closed_loop([WINE], masters["win64"], binaries, "win64", env=wine),
        "aarch64-linux": closed_loop(QEMU, masters["aarch64-linux"], binaries, "aarch64-linux"),
    }


def relative_difference(a, b, t_max=np.inf):
    """Per output: max |a - b| over t <= t_max, relative to the output's range max |b|."""
    m = b["time"] <= t_max + 1e-12
    return {
        n: np.max(np.abs(a[n][m] - b[n][m])) / np.max(np.abs(b[n][m]))
        for n in b.dtype.names[1:]
        if np.max(np.abs(b[n][m])) > 0
    }


def exported(path):
    """The exported function names of an ELF, PE or (per architecture) Mach-O library."""
    if lief.is_macho(str(path)):
        fat = lief.MachO.parse(str(path))  # kept: its slices die with it
        return [sorted(s.name.removeprefix("_") for s in m.exported_symbols) for m in fat]
    binary = lief.parse(str(path))
    if isinstance(binary, lief.PE.Binary):
        return [sorted(e.name for e in binary.get_export().entries)]
    return [sorted(f.name for f in binary.exported_functions)]


def test_every_fmu_and_the_ssp_carry_every_platform():
    assert list(TUPLES) == ["x86_64-linux", "aarch64-linux", "x86_64-windows", "x86_64-darwin", "aarch64-darwin"]
    for fmu in FMUS:
        for path, folders in [(DIST / f"{fmu}.fmu", PLATFORMS), (DIST / "fmi3" / f"{fmu}.fmu", TUPLES)]:
            with zipfile.ZipFile(path) as z:
                found = sorted(n for n in z.namelist() if n.startswith("binaries/"))
            assert found == sorted(f"binaries/{f}/{fmu}.{p['extension']}" for f, p in folders.items())
    with zipfile.ZipFile(DIST / "FlexibleSpaceRobot_IFSM.ssp") as z:
        for fmu in FMUS:
            assert z.read(f"resources/{fmu}.fmu") == (DIST / f"{fmu}.fmu").read_bytes()


@pytest.mark.parametrize("platform", [*PLATFORMS, *TUPLES])
@pytest.mark.parametrize("fmu", FMUS)
def test_exports_exactly_the_fmi2_and_fmi3_functions(binaries, fmu, platform):
    reference = exported(binaries[fmu, "linux64"])[0]
    assert sum(n.startswith("fmi2") for n in reference) == 44
    assert sum(n.startswith("fmi3") for n in reference) == 75 and len(reference) == 44 + 75
    for names in exported(binaries[fmu, platform]):
        assert names == reference


@pytest.mark.parametrize("fmu", FMUS)
def test_fmi3_ships_the_fmi2_binaries(binaries, fmu):
    """One library per platform: the FMI 3.0 FMU's x86_64-linux and x86_64-windows binaries
    are the FMI 2.0 FMU's linux64 and win64 ones, byte for byte; its darwin ones are the
    two architectures of the universal darwin64 binary."""
    for fmi2, fmi3 in [("linux64", "x86_64-linux"), ("win64", "x86_64-windows")]:
        assert binaries[fmu, fmi2].read_bytes() == binaries[fmu, fmi3].read_bytes()
    universal = sorted(exported(binaries[fmu, "darwin64"]))
    thin = sorted(names for t in ("x86_64-darwin", "aarch64-darwin") for names in exported(binaries[fmu, t]))
    assert len(universal) == 2 and thin == universal


@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
@pytest.mark.parametrize("fmu", FMUS)
def test_linux_needs_at_most_glibc_2_17(binaries, fmu, platform):
    so = lief.parse(str(binaries[fmu, platform]))
    versions = {
        tuple(int(x) for x in a.name.removeprefix("GLIBC_").split("."))
        for r in so.symbols_version_requirement
        for a in r.get_auxiliary_symbols()
        if a.name.startswith("GLIBC_")
    }
    assert max(versions) <= (2, 17), sorted(versions)
    loaders = {"ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}
    assert set(so.libraries) <= {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", *loaders}


@pytest.mark.parametrize("fmu", FMUS)
def test_win64_imports_only_windows_own_dlls(binaries, fmu):
    dll = lief.parse(str(binaries[fmu, "win64"]))
    imports = {i.name.lower() for i in dll.imports}
    system = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "bcryptprimitives.dll"}
    assert {i for i in imports if not i.startswith("api-ms-win-")} <= system, imports
    assert "processprng" in {e.name.lower() for i in dll.imports for e in i.entries}  # hence Windows 10


@pytest.mark.parametrize("fmu", FMUS)
def test_darwin64_is_universal_and_needs_only_libsystem(binaries, fmu):
    """Both architectures; each links libSystem alone, binds every undefined symbol to it,
    names itself by file name (not by build path) and declares the documented minimum OS."""
    fat = lief.MachO.parse(str(binaries[fmu, "darwin64"]))
    minos = {}
    for m in fat:
        arch = {lief.MachO.Header.CPU_TYPE.X86_64: "x86_64", lief.MachO.Header.CPU_TYPE.ARM64: "arm64"}[
            m.header.cpu_type
        ]
        version = m.build_version.minos if m.has_build_version else m.version_min.version
        minos[arch] = ".".join(map(str, version[:2]))
        own = lief.MachO.LoadCommand.TYPE.ID_DYLIB
        (name,) = [lib.name for lib in m.libraries if lib.command == own]
        assert re.fullmatch(r"@rpath/[^/]+\.dylib", name), name
        assert [lib.name for lib in m.libraries if lib.command != own] == ["/usr/lib/libSystem.B.dylib"]
        unbound = [s.name for s in m.imported_symbols if s.binding_info.library.name != "/usr/lib/libSystem.B.dylib"]
        assert unbound == []
    assert set(minos) == {"x86_64", "arm64"}
    for arch, version in minos.items():
        assert f"macOS {version} ({arch})" in PLATFORMS["darwin64"]["minimum_os"]


def test_linux64_runs_under_debian_11_where_the_host_build_cannot(runs, masters, old_userland):
    """The portable shared objects load and step under glibc 2.31's own loader; the host
    build (`cargo build --release`, glibc of this machine) does not load there."""
    assert runs["debian11"]["time"][-1] == 10.0
    host = TARGET / "release/libfmu_plant.so"
    assert host.exists(), "make test-dist builds the host shared objects first"
    done = subprocess.run([*map(str, old_userland), masters["linux64"], host, host], capture_output=True, text=True)
    assert done.returncode != 0 and "GLIBC_2." in done.stderr and "not found" in done.stderr, done.stderr


def test_win64_closed_loop_agrees_with_linux64_for_2_s(runs):
    """To the integrator's tolerance (rtol 1e-8) for every output of both FMUs, positions
    to 1e-9, over the first 2 s. (Measured: see docs/CONFORMANCE.md, section 9.)"""
    d = relative_difference(runs["win64"], runs["linux64"], t_max=2.0)
    worst = max(d, key=d.get)
    print(f"win64 vs linux64, 0-2 s: worst {worst} {d[worst]:.2e}, positions {max(d[n] for n in POSITIONS):.2e}")
    assert d[worst] <= 1e-8 and max(d[n] for n in POSITIONS) <= 1e-9


def test_win64_closed_loop_differs_from_linux64_in_the_last_digits_for_10_s(runs):
    """Over 10 s the sliding-mode loop amplifies last-bit differences of the math library
    (sin, pow, ...) where it switches: Windows' msvcrt, glibc 2.31 and glibc 2.36 all differ,
    and how much one output grows is chaotic (win64's difference is 3-100x glibc 2.31's,
    depending on the output). The bound is what a user could notice: the coordinates q_b,
    q0, q1, q2 within 1e-5 of their range (1e-7 rad on the joints: the paper's tracking level
    is 0.0199 rad), the motor rotors within 1e-4 (they carry the fixed-time law's
    chattering, which the law's half-step prediction from the measured rates feeds: the
    same difference appears between two plant tolerances, fmu-controller/tests/accuracy.rs),
    every output within 1e-2 of its range. Measured: docs/CONFORMANCE.md, section 9."""
    d_win = relative_difference(runs["win64"], runs["linux64"])
    d_glibc = relative_difference(runs["debian11"], runs["linux64"])
    worst = max(d_win, key=d_win.get)
    positions = ", ".join(f"{n} {d_win[n]:.1e} ({d_glibc[n]:.1e})" for n in POSITIONS)
    print(f"0-10 s, positions, win64 (glibc 2.31): {positions}")
    print(f"0-10 s: win64 worst {worst} {d_win[worst]:.2e}; glibc 2.31 {d_glibc[worst]:.2e}")
    assert max(d_win[n] for n in COORDINATES) <= 1e-5, {n: d_win[n] for n in POSITIONS}
    assert max(d_win[n] for n in ROTORS) <= 1e-4, {n: d_win[n] for n in POSITIONS}
    assert d_win[worst] <= 1e-2, (worst, d_win[worst])


def test_aarch64_linux_closed_loop_runs_under_qemu_and_matches_x86_64(runs):
    """The FMI 3.0 FMUs' aarch64-linux binaries, driven by tools/closed-loop built for
    aarch64 and run by qemu-user, over the paper's 10 s: within the bounds the win64 loop
    keeps (docs/CONFORMANCE.md, section 9: the loop amplifies last-bit differences of the
    math library)."""
    arm, x86 = runs["aarch64-linux"], runs["linux64"]
    assert arm["time"][-1] == 10.0 and arm.shape == x86.shape
    d = relative_difference(arm, x86)
    worst = max(d, key=d.get)
    print(
        f"aarch64 vs x86_64, 0-10 s: worst {worst} {d[worst]:.2e}; positions "
        + ", ".join(f"{n} {d[n]:.1e}" for n in POSITIONS)
    )
    assert max(d[n] for n in COORDINATES) <= 1e-5 and max(d[n] for n in ROTORS) <= 1e-4
    assert d[worst] <= 1e-2, (worst, d[worst])


def test_win64_passes_the_conformance_tests_under_wine(binaries, wine):
    """fmu-plant/tests/conformance.rs and fmu-controller/tests/conformance.rs, built for
    Windows and run by wine (cargo's runner) on the shipped DLLs and on Windows builds of
    the fault-injection variant."""
    injected = TARGET / "fault-injection"
    cargo(
        "build",
        "--quiet",
        "--lib",
        "-p",
        "fmu-plant",
        "-p",
        "fmu-controller",
        "--target",
        WINDOWS,
        "--features",
        "fmu-plant/fault-injection,fmu-controller/fault-injection",
        "--target-dir",
        injected,
    )
    env = dict(wine, CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUNNER=WINE)
    for fmu, lib in [("FlexibleSpaceRobot", "FMU_PLANT"), ("IfsmController", "FMU_CONTROLLER")]:
        env[f"{lib}_LIBRARY"] = str(binaries[fmu, "win64"])
        env[f"{lib}_FAULT_INJECTION_LIBRARY"] = str(injected / WINDOWS / "debug" / f"{lib.lower()}.dll")
    out = cargo(
        "test",
        "--release",
        "--quiet",
        "--target",
        WINDOWS,
        "-p",
        "fmu-plant",
        "-p",
        "fmu-controller",
        "--test",
        "conformance",
        env=env,
    )
    results = re.findall(r"test result: ok\. (\d+) passed; (\d+) failed", out)
    assert len(results) == 2 and all(int(p) >= 19 and f == "0" for p, f in results), out


def test_linux64_gives_fmpy_the_host_builds_results(binaries, tmp_path):
    """FMPy on the portable plant and on the same FMU with the host build's shared object:
    bit-identical (zig links against glibc 2.17's symbols; the code is the same)."""
    from fmpy import simulate_fmu

    host = tmp_path / "host.fmu"
    with zipfile.ZipFile(DIST / "FlexibleSpaceRobot.fmu") as src, zipfile.ZipFile(host, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "binaries/linux64/FlexibleSpaceRobot.so":
                data = (TARGET / "release/libfmu_plant.so").read_bytes()
            dst.writestr(item, data)
    kwargs = dict(stop_time=2.0, output_interval=1e-2, start_values={"delta11": 0.01}, output=["q1", "delta11"])
    portable, built_here = (simulate_fmu(str(f), **kwargs) for f in (DIST / "FlexibleSpaceRobot.fmu", host))
    assert portable.tobytes() == built_here.tobytes()


@pytest.mark.parametrize("fmu", [*FMUS, *(f"fmi3/{f}" for f in FMUS)])
def test_fmpy_validate_and_fmutool_check_pass(fmu):
    path = str(DIST / f"{fmu}.fmu")
    for tool, args in [("fmpy", ["validate", path]), ("fmutool", ["-input", path, "-check"])]:
        exe = Path(sys.executable).with_name(tool)
        assert exe.exists() or shutil.which(tool), f"{tool} missing: pip install -r tests/requirements.txt"
        run([exe, *args], timeout=300)


REMOTE_SIMULATION = """
import json, sys
from fmpy import simulate_fmu
r = simulate_fmu(
    sys.argv[1], stop_time=1.0, output_interval=1e-2, start_values={"delta11": 0.01}, output=["q1", "delta11"]
)
print(json.dumps({n: r[n].tolist() for n in ("q1", "delta11")}))
"""


def test_fmpy_remoting_runs_win64_from_linux64_once_wine_cannot_see_the_lock_file(wine, tmp_path):
    """FMPy's experimental remoting (fmpy.util.add_remoting(fmu, "linux64", "win64")) on the
    plant without its linux64 binary. Its linux64 client starts `wine64 server_tcp.exe <dll>
    <lock file>`, holds the lock file open and connects over TCP. The Windows server stops
    as soon as it can open the lock file with no sharing (CreateFileA, share mode 0), which
    on Windows fails while the client lives; wine emulates share modes among wine processes
    only, so it succeeds at once: the server stops after answering its first call and the
    client waits for the next answer forever (the hang). Given a `wine64` that drops the lock
    file argument, the same FMU simulates under FMPy and agrees with linux64 to within the
    integrator's tolerance; the client ends the server at fmi2FreeInstance."""
    from fmpy.util import add_remoting

    fmu = tmp_path / "remote.fmu"
    with zipfile.ZipFile(DIST / "FlexibleSpaceRobot.fmu") as src, zipfile.ZipFile(fmu, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith(("binaries/linux64/", "binaries/darwin64/")):
                dst.writestr(item, src.read(item))
    add_remoting(str(fmu), "linux64", "win64")
    shim = tmp_path / "bin" / "wine64"
    shim.parent.mkdir()
    shim.write_text(f'#!/bin/sh\nexec {WINE} "$1" "$2"  # without the lock file\n')
    shim.chmod(0o755)
    env = dict(wine, PATH=f"{shim.parent}:{os.environ['PATH']}")
    remote = json.loads(run([sys.executable, "-c", REMOTE_SIMULATION, fmu], env=env, timeout=300).splitlines()[-1])
    local = json.loads(run([sys.executable, "-c", REMOTE_SIMULATION, DIST / "FlexibleSpaceRobot.fmu"]).splitlines()[-1])
    for name in remote:
        a, b = np.array(remote[name]), np.array(local[name])
        assert len(a) == len(b) == 101
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(b)), name
