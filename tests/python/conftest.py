"""The Python package's tests (docs/python.md), run by ctest as PythonPackage
with PYTHONPATH at the build tree's python/ and SINEW_BUILD_DIR set. The
runs and the study they read are made once per session by the real
programs, small enough to take seconds."""

import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("SINEW_BUILD_DIR", SOURCE / "build" / "release"))
SINEW = BUILD / "master" / "sinew"
SINEW_EVAL = BUILD / "worker" / "sinew-eval"


def sinew(*args, cwd=None):
    """Runs `sinew ARGS` and fails the test with its output if it fails."""
    done = subprocess.run([str(SINEW), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert done.returncode == 0, f"sinew {' '.join(map(str, args))}:\n{done.stdout}{done.stderr}"
    return done


def sinew_eval(*args):
    """`sinew-eval ARGS`'s printed result (one value a line, %.17g: exact), parsed."""
    done = subprocess.run([str(SINEW_EVAL), *map(str, args)], capture_output=True, text=True)
    assert done.returncode in (0, 1), f"sinew-eval {' '.join(map(str, args))}: {done.stderr}"
    lines = [line.split(" ", 1) for line in done.stdout.splitlines()]
    out = {name: value for name, value in lines}
    result = {"fitness": float(out.pop("fitness")), "outcome": out.pop("outcome"),
              "error": out.pop("error", None)}
    result["metrics"] = {name: float(value) for name, value in out.items()}
    return result


@pytest.fixture(scope="session")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("sinew")


@pytest.fixture(scope="session")
def ga_run(scratch):
    """The quickstart quadruped (DMM, GA): 3 generations of 8, 1 s each."""
    out = scratch / "ga"
    sinew("run", SOURCE / "configs/quickstart.yaml", "--generations", 3, "--set", "ga.population=8",
          "--set", "scenario.duration=1", "--workers", 1, "--out", out, "-q")
    return out


@pytest.fixture(scope="session")
def trials_run(scratch):
    """The same with 2 trials per genome: champions' fitness is a mean."""
    out = scratch / "trials"
    sinew("run", SOURCE / "configs/quickstart.yaml", "--generations", 2, "--set", "ga.population=6",
          "--set", "scenario.duration=0.5", "--set", "trials=2", "--workers", 1, "--out", out, "-q")
    return out


@pytest.fixture(scope="session")
def study(scratch):
    """tiny.plan.yaml: a DMM and a NEAT (SC hybrid worm) treatment, 2 replicates."""
    out = scratch / "study"
    sinew("experiment", pathlib.Path(__file__).parent / "tiny.plan.yaml", "--workers", 2, "--out",
          out, "-q")
    return out
