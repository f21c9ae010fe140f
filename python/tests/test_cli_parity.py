"""render -> recon from Python equals the CLI's output files, bit for bit, for the same config and seed.

Every HDF5 dataset of the files must be equal in dtype, shape and every bit. Of the YAML records
(scene_info, info) only what measures this process's run differs: wall-clock times (keys ending
in "seconds", run_time_s), the process's peak memory (peak_memory_bytes) and the memory it found
available (the RSD plan's budget_bytes); and how the input was held: the CLI streams a file's H
to the RSD methods (input_streamed, input_bytes_read, and the plan's estimate, which counts the
streamed tile, and so the wavefront passes it takes while loading is the peak: their volume is
bit-identical), Python's Capture holds it. Everything else, including the full config, the
parameters, the input path and the plan's choices, must be equal.
"""

import h5py
import numpy as np
import pytest
import yaml

import nlos
from conftest import SMALL_CONFIG, run_cli, run_cli_all

# Keys that measure the run rather than describe the result (see the module docstring).
RUN_MEASURES = ("run_time_s", "peak_memory_bytes", "budget_bytes")
# Keys that say how the input was held (see the module docstring).
INPUT_RESIDENCY = ("input_streamed", "input_bytes_read", "peak_memory_estimate_bytes", "estimate_bytes",
                   "wavefront_passes")


def _is_measure(key):
    return key.endswith("seconds") or key in RUN_MEASURES or key in INPUT_RESIDENCY


def _yaml(b):
    return yaml.load(b, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def _strip(d):
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if not _is_measure(k)}
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def assert_same_file(py_path, cli_path, records=("scene_info", "info")):
    with h5py.File(py_path, "r") as a, h5py.File(cli_path, "r") as b:
        assert sorted(a.keys()) == sorted(b.keys())
        for k in a.keys():
            x, y = a[k][()], b[k][()]
            if k in records:
                assert _strip(_yaml(x)) == _strip(_yaml(y)), k
                continue
            assert a[k].dtype == b[k].dtype, k
            assert a[k].shape == b[k].shape, k
            xa, ya = np.asarray(x), np.asarray(y)
            assert xa.tobytes() == ya.tobytes(), f"{k} differs"


@pytest.fixture(scope="module")
def rendered(small_config_path, tmp_path_factory):
    """The same config and seed rendered by the CLI and by Python (in memory and written by render)."""
    d = tmp_path_factory.mktemp("parity")
    cli = d / "cli.h5"
    run_cli("render", small_config_path, "-o", cli, "--seed", 7, "--quiet")
    py_out = d / "py.h5"
    cap = nlos.render(small_config_path, seed=7, output=str(py_out))
    return d, str(cli), str(py_out), cap


def test_render_output_equals_cli(rendered):
    d, cli, py_out, cap = rendered
    assert_same_file(py_out, cli)
    # The in-memory capture is what was written, and Capture.write writes the same file.
    again = str(d / "py_written.h5")
    cap.write(again)
    assert_same_file(again, cli)
    with h5py.File(cli, "r") as f:
        assert cap.H.tobytes() == f["H"][()].tobytes()


def test_render_dict_config_equals_cli(rendered, small_config_path):
    """A dict config renders the same H as the same config given as a file."""
    import json
    d, cli, _, _ = rendered
    with open(small_config_path) as f:
        cfg = json.load(f)
    cap = nlos.render(cfg, seed=7)
    with h5py.File(cli, "r") as f:
        assert cap.H.tobytes() == f["H"][()].tobytes()


def test_seed_changes_render(rendered, small_config_path):
    """The seed is really passed: another seed gives another Monte Carlo estimate (the default
    estimator's third bounce is deterministic: the seed moves orders 4 and up)."""
    cfg = dict(SMALL_CONFIG, render=dict(SMALL_CONFIG["render"], estimator="monte-carlo"))
    one = nlos.render(cfg)
    other = nlos.render(cfg, seed=8)
    assert other.H.tobytes() != one.H.tobytes()
    assert other.scene_info["config"]["render"]["seed"] == 8


# (method, CLI options, the same options as keywords): defaults, and non-default options that
# check the keyword-to-flag mapping of each family of parameters.
CASES = [(m, [], {}) for m in sorted(nlos.methods())] + [
    ("rsd", ["--wavelength", "0.25", "--cycles", "5", "--nz", "12", "--z-min", "0.6", "--z-max", "1.1"],
     dict(wavelength=0.25, cycles=5.0, nz=12, z_min=0.6, z_max=1.1)),
    ("rsd-transient", ["--frames", "7", "--spectrum-threshold", "0.01"], dict(frames=7, spectrum_threshold=0.01)),
    ("rsd-photo", ["--frequency-block", "2", "--allow-aliasing", "--wavelength", "0.1"],
     dict(frequency_block=2, allow_aliasing=True, wavelength=0.1)),
    ("pf-lct", ["--max-memory", "4", "--voxel-z", "0.02"], dict(max_memory=4, voxel_z=0.02)),
    ("rsd-perspective", ["--perspective-alpha", "0.7", "--sections", "2"], dict(perspective_alpha=0.7, sections=2)),
    ("bp", ["--direct", "--compensate-falloff", "false", "--skip-bins", "3"],
     dict(direct=True, compensate_falloff=False, skip_bins=3)),
    ("fbp", ["--filter", "log", "--log-sigma", "0.05", "--background", "none"],
     dict(filter="log", log_sigma=0.05, background="none")),
    ("lct", ["--snr", "0.5", "--background", "0.001", "--x-min", "-0.25", "--x-max", "0.25"],
     dict(snr=0.5, background=0.001, x_min=-0.25, x_max=0.25)),
    ("fk", ["--threads", "1", "--ny", "8"], dict(threads=1, ny=8)),
]


def _tag(method, flags):
    return method + ("_opts" if flags else "")


@pytest.fixture(scope="module")
def cli_volumes(rendered):
    """Every case's `nlos recon` of the CLI's capture (run two at a time): tag -> volume file."""
    d, cli_capture, _, _ = rendered
    out = {_tag(m, f): str(d / f"cli_{_tag(m, f)}.h5") for m, f, _ in CASES}
    run_cli_all([("recon", cli_capture, "--method", m, "-o", out[_tag(m, f)], "--quiet", *f) for m, f, _ in CASES])
    return out


@pytest.mark.parametrize("method,flags,kwargs", CASES,
                         ids=[f"{c[0]}{'-options' if c[1] else ''}" for c in CASES])
def test_recon_equals_cli(rendered, cli_volumes, method, flags, kwargs):
    d, cli_capture, _, _ = rendered
    tag = _tag(method, flags)
    cli_vol = cli_volumes[tag]
    cap = nlos.read_capture(cli_capture)
    vol = nlos.recon(cap, method, **kwargs)
    py_vol = str(d / f"py_{tag}.h5")
    vol.write(py_vol)
    assert_same_file(py_vol, cli_vol)
    # and from a path, as the CLI reads it
    vol2 = nlos.recon(cli_capture, method, **kwargs)
    assert vol2.data.tobytes() == vol.data.tobytes()
    assert vol.info["input"] == cli_capture
