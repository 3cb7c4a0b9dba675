"""`flexhex fmu` against `flexhex simulate --plant linear` (issue 18, item 3).

Builds the FMU with the release binary, validates it with FMPy, compiles its C sources with
FMPy's CMake build (gcc), simulates it with ``fmpy.simulate_fmu`` on a force excitation and
compares fb/acc/dl with the noise-free signals of the library's linear plant, which
``flexhex simulate --plant linear --truth FILE`` writes (the measured dataset of ``simulate``
carries sensor noise and 16-bit ADC quantization; the truth file is the plant itself, driven
by the DAC's output ``fm``, which is also the FMU's input here).

FMPy's co-simulation loop records the outputs at ``t_k`` right after ``doStep`` and before it
sets the inputs of ``t_k``, so a feedthrough output (``fb``, ``acc``) in row k is computed with
``u[k-1]``. The excitation therefore holds each value for HOLD samples and fb/acc are
compared on the rows whose input equals the previous one; dl (no feedthrough) on every row.
A second run drives the FMU directly (set inputs, get outputs, doStep) and compares every row.

Run: python3 -m venv /tmp/fmpy-venv && /tmp/fmpy-venv/bin/pip install fmpy numpy pytest cmake
     cargo build --release -p flexhex-cli
     /tmp/fmpy-venv/bin/pytest tests/python/test_fmu.py   (FLEXHEX_BIN overrides the binary)
"""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.build import build_platform_binary  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("FLEXHEX_BIN", ROOT / "target" / "release" / "flexhex"))
RATE = 5000.0
N = 2000
HOLD = 4
TOL = 1e-9
NAMES = [f"{p}{i}" for p in ("fb", "acc", "dl") for i in range(1, 7)]


def run(*args):
    out = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def read_csv(path):
    lines = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
    cols = lines[0].split(",")
    data = np.array([[float(c) for c in l.split(",")] for l in lines[1:]])
    return {c: data[:, k] for k, c in enumerate(cols)}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    fmu = d / "plant.fmu"
    run("fmu", "--preset", "uw", "--rate", RATE, "--out", fmu)
    # excitation: random levels held HOLD samples, 20 N, well inside the +-100 N DAC
    rng = np.random.default_rng(18)
    levels = rng.uniform(-20.0, 20.0, size=(N // HOLD + 1, 6))
    fm = np.repeat(levels, HOLD, axis=0)[:N]
    t = np.arange(N) / RATE
    exc = d / "exc.csv"
    with open(exc, "w") as f:
        f.write("time," + ",".join(f"fm{i}" for i in range(1, 7)) + "\n")
        for k in range(N):
            f.write(repr(float(t[k])) + "," + ",".join(repr(float(v)) for v in fm[k]) + "\n")
    truth = d / "truth.csv"
    run("simulate", "--preset", "uw", "--plant", "linear", "--excitation", exc,
        "--out", d / "meas.csv", "--truth", truth)
    tr = read_csv(truth)
    unzipdir = d / "unzipped"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipdir)
    # FMPy builds with CMake; the `cmake` wheel puts it beside this interpreter
    os.environ["PATH"] = str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", "")
    build_platform_binary(unzipdir)
    return fmu, unzipdir, tr


def test_fmu_passes_fmpy_validation(built):
    fmu, _, _ = built
    problems = validate_fmu(str(fmu))
    assert problems == [], problems
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    names = {v.name: v.causality for v in md.modelVariables}
    for i in range(1, 7):
        assert names[f"fm{i}"] == "input"
        for p in ("fb", "acc", "dl"):
            assert names[f"{p}{i}"] == "output"


def test_fmu_simulate_matches_linear_plant(built):
    _, unzipdir, tr = built
    fm = np.column_stack([tr[f"fm{i}"] for i in range(1, 7)])
    t = tr["time"]
    sig = np.zeros(N, dtype=[("time", np.float64)] + [(f"fm{i}", np.float64) for i in range(1, 7)])
    sig["time"] = np.arange(N) * (1.0 / RATE)
    for i in range(6):
        sig[f"fm{i + 1}"] = fm[:, i]
    dt = 1.0 / RATE
    res = simulate_fmu(str(unzipdir), start_time=0.0, stop_time=(N - 1) * dt,
                       output_interval=dt, input=sig, output=NAMES)
    assert len(res) == N
    np.testing.assert_allclose(res["time"], t, rtol=0, atol=1e-12)
    same = np.ones(N, dtype=bool)
    same[1:] = np.all(fm[1:] == fm[:-1], axis=1)
    assert same.sum() > N // 2
    for name in NAMES:
        want = tr[name]
        rows = slice(None) if name.startswith("dl") else same
        err = np.max(np.abs(res[name][rows] - want[rows]))
        scale = np.max(np.abs(want))
        assert scale > 0
        assert err <= TOL * scale, f"{name}: {err:e} of {scale:e}"


def test_fmu_stepped_directly_matches_every_row(built):
    _, unzipdir, tr = built
    md = read_model_description(str(unzipdir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lib = unzipdir / "binaries" / fmpy.platform / (md.coSimulation.modelIdentifier + fmpy.sharedLibraryExtension)
    assert lib.exists()
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    dt = 1.0 / RATE
    ins = [vr[f"fm{i}"] for i in range(1, 7)]
    outs = [vr[n] for n in NAMES]
    got = np.zeros((N, len(NAMES)))
    for k in range(N):
        s.setReal(ins, [tr[f"fm{i}"][k] for i in range(1, 7)])
        got[k] = s.getReal(outs)
        s.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
    # a step that is not a whole number of sample periods is refused
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=N * dt, communicationStepSize=0.5 * dt)
    s.terminate()
    s.freeInstance()
    for j, name in enumerate(NAMES):
        want = tr[name]
        err = np.max(np.abs(got[:, j] - want))
        assert err <= TOL * np.max(np.abs(want)), f"{name}: {err:e}"
