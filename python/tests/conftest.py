"""Shared fixtures: the nlos executable, a small scene and capture config, a rendered capture.

CTest (python/CMakeLists.txt) sets PYTHONPATH to the module's build folder, NLOS_EXE to the CLI
built beside it, NLOS_SOURCE_DIR, NLOS_FFTW_WISDOM (a file in the build tree) and
NLOS_FFT_PLANNER=estimate: FFTW's measured plans are chosen by timing, so two processes that each
measure a shape may pick different algorithms (core/fft.h) and the CLI-parity tests would compare
two planners' rounding, not the binding; with `estimate` every process plans alike.
"""
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

import nlos

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("NLOS_SOURCE_DIR", os.path.abspath(os.path.join(HERE, "..", "..")))
# The C++ tests' folder holds the writers these tests share with tests/tal_compat.py; the source
# tree's root the reproduction package, whose references (point targets, the multibounce
# quadrature, a movie's peak) some tests check.
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests"))
sys.path.insert(0, SOURCE_DIR)


def _find_exe():
    exe = os.environ.get("NLOS_EXE")
    if exe:
        return exe
    # PYTHONPATH=<build>/python: the executable is <build>/nlos
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(nlos.__file__)))
    return os.path.join(os.path.dirname(pkg), "nlos")


NLOS_EXE = _find_exe()

# A small confocal capture: 16 x 16 wall points, 64 paths a point, the stock patch scene.
SMALL_CONFIG = {
    "scene": os.path.join(SOURCE_DIR, "scenes", "stock", "patch.gltf"),
    "relay_wall": {"size": [1, 1]},
    "scan": {"type": "confocal", "sensor_grid": [16, 16]},
    "time": {"bins": 200, "bin_width_ps": 32},
    "render": {"samples_per_point": 64, "max_bounces": 3, "seed": 1, "ground_truth_resolution": 16},
}


def run_cli(*args, check=True):
    """Runs the nlos executable; returns the CompletedProcess (text)."""
    p = subprocess.run([NLOS_EXE, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"nlos {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
    return p


def run_cli_all(commands, workers=2):
    """Runs several nlos commands at once (one process each; the CLI's start-up, mostly dynamic
    linking, is most of a small command's time); returns their CompletedProcesses in order."""
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda args: run_cli(*args), commands))


def cli_errors_all(commands, workers=2):
    """cli_error() of several failing commands, run at once; returns their (message, code) in order."""
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda args: cli_error(*args), commands))


def cli_error(*args):
    """The CLI's error message for a failing command (its stderr line without 'error: ') and exit code."""
    p = run_cli(*args, check=False)
    assert p.returncode != 0, f"nlos {' '.join(map(str, args))} unexpectedly succeeded"
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), p.stderr
    return line[len("error: "):], p.returncode


@pytest.fixture(scope="session")
def small_config_path(tmp_path_factory):
    """The small capture config as a JSON file."""
    d = tmp_path_factory.mktemp("config")
    p = d / "small.json"
    p.write_text(json.dumps(SMALL_CONFIG))
    return str(p)


@pytest.fixture(scope="session")
def small_capture(small_config_path):
    """The small config rendered in this process."""
    return nlos.render(small_config_path)


@pytest.fixture(scope="session")
def small_capture_file(small_capture, tmp_path_factory):
    """The small capture written to a file."""
    p = tmp_path_factory.mktemp("capture") / "small.h5"
    small_capture.write(str(p))
    return str(p)
