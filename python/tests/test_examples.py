"""The examples run as documented (examples/*.py), so they do not rot."""
import os
import re
import subprocess
import sys

import pytest

import nlos
from conftest import NLOS_EXE, SOURCE_DIR

EXAMPLES = os.path.join(SOURCE_DIR, "examples")


def _env():
    """This process's environment with the imported nlos package's folder first on PYTHONPATH
    (absolute, as the examples run in another working directory)."""
    env = dict(os.environ)
    pkg_parent = os.path.dirname(os.path.dirname(os.path.abspath(nlos.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([pkg_parent] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    env["MPLBACKEND"] = "Agg"
    return env


def _run(*args, cwd):
    p = subprocess.run([sys.executable, *map(str, args)], cwd=cwd, capture_output=True, text=True, env=_env())
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_render_and_reconstruct(tmp_path):
    out = tmp_path / "l4.png"
    _run(os.path.join(EXAMPLES, "render_and_reconstruct.py"), out, cwd=tmp_path)
    assert out.stat().st_size > 10000  # a figure with two images


def test_demo_twin(tmp_path):
    text = _run(os.path.join(EXAMPLES, "demo.py"), tmp_path / "out", cwd=tmp_path)
    for m in ("rsd", "lct", "fk"):
        assert f"recon: {m}," in text
        for view in ("front", "top", "side", "depth"):
            assert (tmp_path / "out" / f"letter4_{m}_{view}.png").exists()


def test_training_loop(tmp_path):
    text = _run(os.path.join(EXAMPLES, "train_loop.py"), tmp_path / "ds", "--nlos", NLOS_EXE, "--epochs", "3",
                cwd=tmp_path)
    assert "24 items" in text
    losses = [float(x) for x in re.findall(r"depth MSE ([0-9.]+)", text)]
    assert len(losses) == 2 and losses[-1] < losses[0] / 5  # the model learns (epochs 0 and 2)


def test_galvo_capture_skips_without_the_shared_data(tmp_path):
    text = _run(os.path.join(EXAMPLES, "galvo_capture.py"), tmp_path / "no_data", cwd=tmp_path)
    assert "skipping" in text and not list(tmp_path.glob("*.png"))


SHARED = os.path.join(SOURCE_DIR, "..", "shared", "data")


@pytest.mark.skipif(not os.path.isdir(os.path.join(SHARED, "irregular", "tuan")),
                    reason="the shared real captures (../shared/data) are not here")
def test_galvo_capture(tmp_path):
    text = _run(os.path.join(EXAMPLES, "galvo_capture.py"), SHARED, tmp_path / "g", cwd=tmp_path)
    assert (tmp_path / "g_front.png").exists()
    depths = [float(x) for x in re.findall(r"[0-9.]+", text.split("(m):")[1])]
    # the small figure (0.74 m) and the letters (1.3 and 1.55 m), to the 0.1 m the example rounds to
    assert any(0.6 <= d <= 0.8 for d in depths) and any(1.2 <= d <= 1.4 for d in depths)
    assert any(1.5 <= d <= 1.6 for d in depths)
