"""The RSD methods stream a capture file's H (core/capture_stream.h, recon/rsd/rsd_plan.h): `nlos recon`
on a tal HDF5 file reads H in chunk-aligned pieces and never holds it whole, for every storage
layout h5py writes. What they compute must not depend on it: the streamed volume equals the
resident capture's (nlos.recon on a Capture read whole) exactly, frequency blocks agree with the
whole band to float rounding, and H's values are checked as they are read."""
import copy
import json

import h5py
import numpy as np
import pytest

import nlos
from conftest import SMALL_CONFIG, cli_error, run_cli

LAYOUTS = {
    "contiguous": {},
    "chunked-gzip": {"chunks": (32, 4, 8), "compression": "gzip", "compression_opts": 4},
    "shuffle-gzip-fletcher": {"chunks": (64, 16, 16), "shuffle": True, "compression": "gzip", "fletcher32": True},
    "odd-chunks": {"chunks": (7, 3, 5)},
}


def _variant(src, dst, H=None, **h_kw):
    """A copy of capture file src with H replaced (or rewritten) in the given storage."""
    with h5py.File(src, "r") as s, h5py.File(dst, "w") as d:
        for k in s:
            if k != "H":
                s.copy(k, d)
        d.create_dataset("H", data=s["H"][()] if H is None else H, **h_kw)
    return str(dst)


def _cli_volume(path, out, *args):
    method = [] if "--method" in args else ["--method", "rsd"]
    run_cli("recon", path, "-o", out, "--quiet", *method, *args)
    with h5py.File(out, "r") as f:
        return f["volume"][()], json.loads(f["info"][()])


@pytest.fixture(scope="module")
def counts_file(small_capture_file, tmp_path_factory):
    """The small capture as photon counts over a floor (the background estimate's passes stream)."""
    with h5py.File(small_capture_file, "r") as f:
        H = f["H"][()]
    rng = np.random.default_rng(3)
    counts = rng.poisson(H / H.max() * 40 + 0.6).astype(np.int32)
    return _variant(small_capture_file, tmp_path_factory.mktemp("counts") / "counts.h5", counts,
                    chunks=(16, 8, 8), compression="gzip")


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
@pytest.mark.parametrize("method", ["rsd", "rsd-photo"])
def test_streamed_volume_is_the_resident_one(small_capture_file, tmp_path, layout, method):
    path = _variant(small_capture_file, tmp_path / "c.h5", **LAYOUTS[layout])
    v, info = _cli_volume(path, tmp_path / "v.h5", "--method", method)
    assert info["input_streamed"] is True
    # Each pass reads H once, whole chunks and nothing twice: the background estimate's pass, then
    # one per frequency block and wavefront pass.
    with h5py.File(path, "r") as f:
        h_bytes = f["H"].size * 4
    plan = info["memory_plan"]
    assert info["input_bytes_read"] == h_bytes * (1 + plan["frequency_blocks"] * plan["wavefront_passes"])
    ref = np.asarray(nlos.recon(nlos.read_capture(path), method, quiet=True).data)
    assert np.array_equal(v, ref)


def test_counts_with_a_floor_stream_alike(counts_file, tmp_path):
    for extra in ([], ["--skip-bins", "12"]):
        v, info = _cli_volume(counts_file, tmp_path / "v.h5", *extra)
        assert info["background"].get("estimate"), info["background"]  # a floor was found and removed
        kw = {"skip_bins": 12} if extra else {}
        ref = np.asarray(nlos.recon(nlos.read_capture(counts_file), "rsd", quiet=True, **kw).data)
        assert np.array_equal(v, ref)


@pytest.mark.parametrize("scan", ["single", "exhaustive"])
def test_other_scans_stream_alike(tmp_path, scan):
    cfg = copy.deepcopy(SMALL_CONFIG)
    cfg["scan"] = {"type": scan, "sensor_grid": [12, 12]}
    if scan == "exhaustive":
        cfg["scan"]["laser_grid"] = [2, 2]
    cfg["render"]["samples_per_point"] = 16
    src = tmp_path / "src.h5"
    nlos.render(cfg, output=str(src))
    path = _variant(src, tmp_path / "c.h5", chunks=(16, 1, 1, 4, 4) if scan == "exhaustive" else (16, 4, 4),
                    compression="gzip")
    v, info = _cli_volume(path, tmp_path / "v.h5")
    assert info["input_streamed"] is True
    ref = np.asarray(nlos.recon(nlos.read_capture(path), "rsd", quiet=True).data)
    assert np.array_equal(v, ref)


def test_frequency_blocks_agree_with_the_whole_band(small_capture_file, tmp_path):
    whole, info = _cli_volume(small_capture_file, tmp_path / "v.h5")
    nf = info["frequencies"]
    assert nf >= 8
    scale = np.abs(whole).max()
    for block in (1, 3, nf // 2):
        v, bi = _cli_volume(small_capture_file, tmp_path / "v.h5", "--frequency-block", block)
        assert bi["memory_plan"]["frequency_blocks"] == -(-nf // block)
        assert bi["memory_plan"]["complex_accumulator"] is True
        # The same nf float terms summed in another order: within nf * 2^-24 of the largest term
        # (each at most the volume's peak); the bound is 4x that.
        assert np.abs(v - whole).max() <= 4 * nf * 2.0**-24 * scale


def test_a_budget_is_met_by_blocks_not_refused(small_capture_file, tmp_path):
    _, info = _cli_volume(small_capture_file, tmp_path / "v.h5")
    need = info["memory_plan"]["estimate_bytes"]
    gib = 0.97 * need / 0.9 / 2**30  # just below what the default plan needs
    v, bi = _cli_volume(small_capture_file, tmp_path / "v.h5", "--max-memory", f"{gib:.9f}")
    plan = bi["memory_plan"]
    assert plan["estimate_bytes"] <= 0.9 * gib * 2**30
    assert plan["frequency_blocks"] > 1 or plan["planes_per_run"] < info["memory_plan"]["planes_per_run"]
    # Far below the floor (the output and its accumulator): refused, naming the option and the need.
    out = tmp_path / "never.h5"
    msg, code = cli_error("recon", small_capture_file, "-o", out, "--method", "rsd", "--max-memory", "1e-6")
    assert code == 2 and msg.startswith("--max-memory: ") and "needs" in msg
    assert not out.exists()


def test_values_are_checked_as_they_are_read(small_capture_file, tmp_path):
    with h5py.File(small_capture_file, "r") as f:
        H = f["H"][()]
    H[H.shape[0] // 2, 3, 5] = np.nan
    path = _variant(small_capture_file, tmp_path / "nan.h5", H, chunks=(16, 8, 8), compression="gzip")
    out = tmp_path / "v.h5"
    msg, code = cli_error("recon", path, "-o", out, "--method", "rsd")
    assert code == 2 and msg == f"{path}: H: contains NaN or Inf"
    assert not out.exists()
    # The methods that read H whole say the same.
    msg2, _ = cli_error("recon", path, "-o", out, "--method", "lct")
    assert msg2 == msg


def test_fourier_domain_rows_stream_alike(tmp_path):
    cfg = copy.deepcopy(SMALL_CONFIG)
    cfg["sensor"] = {"fourier_frequencies": [0.5 + 0.125 * i for i in range(64)]}  # cycles per metre
    cfg["render"]["samples_per_point"] = 16
    src = tmp_path / "src.h5"
    nlos.render(cfg, output=str(src))
    path = _variant(src, tmp_path / "c.h5", chunks=(8, 4, 4), compression="gzip")
    v, info = _cli_volume(path, tmp_path / "v.h5")
    assert info["input_streamed"] is True and info["scan"] == "confocal"
    ref = np.asarray(nlos.recon(nlos.read_capture(path), "rsd", quiet=True).data)
    assert np.array_equal(v, ref)
