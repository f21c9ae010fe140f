"""Every method and every option of `nlos recon --help` is available from Python, and runs."""
import functools
import re

import numpy as np
import pytest

import nlos
from conftest import run_cli


@functools.lru_cache(maxsize=None)
def _cli_recon_help():
    return run_cli("recon", "--help").stdout


def test_methods_are_the_clis():
    text = _cli_recon_help()
    listed = re.findall(r"^  ([a-z][a-z-]*): ", text.split("Methods:")[1].split("Environment:")[0], re.M)
    assert listed and sorted(listed) == sorted(nlos.methods())


def test_every_recon_option_is_a_keyword():
    text = _cli_recon_help().split("Methods:")[0]
    flags = re.findall(r"^  (?:-\w,)?--([a-z][a-z-]*)", text, re.M)
    # --help is CLI11's; --method is recon()'s second argument.
    options = {f.replace("-", "_") for f in flags} - {"help", "method"}
    assert options and options == set(nlos.recon_parameters())


@pytest.mark.parametrize("method", sorted(nlos.methods()))
def test_every_method_runs(small_capture, method):
    vol = nlos.recon(small_capture, method)
    assert vol.info["method"] == method
    d = vol.data
    assert np.isfinite(d).all()
    assert d.max() > 0  # the patch is seen by every method
    assert vol.x.shape[0] == d.shape[-3] and vol.z.shape[0] == d.shape[-1]


def test_recon_writes_output_and_png(small_capture, tmp_path):
    out = tmp_path / "v.h5"
    png = tmp_path / "v"
    vol = nlos.recon(small_capture, "rsd", output=out, png=str(png))
    assert nlos.read_volume(str(out)).data.tobytes() == vol.data.tobytes()
    for s in ("front", "top", "side", "depth"):
        assert (tmp_path / f"v_{s}.png").stat().st_size > 0


def test_unknown_keyword_is_a_type_error(small_capture):
    with pytest.raises(TypeError, match="unexpected keyword argument 'wavelenght'"):
        nlos.recon(small_capture, "rsd", wavelenght=0.2)


def test_progress_callback_gets_the_method(small_capture):
    seen = []
    nlos.recon(small_capture, "rsd-transient", progress=lambda d, t, label: seen.append((d, t, label)))
    assert seen, "the progress callback was never called"
    assert seen[-1][0] == seen[-1][1] > 0  # the last report is the end of the work
    assert all(label == "rsd-transient" for _, _, label in seen)
