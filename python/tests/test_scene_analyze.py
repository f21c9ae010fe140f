"""nlos.scene and nlos.analyze give what `nlos scene` and `nlos analyze` write."""
import json
import os
import re
import tempfile

import numpy as np
import pytest

import nlos
from nlos.analyze import _arrays
from conftest import SMALL_CONFIG, run_cli, run_cli_all


def test_scene_bytes_equal_cli_file(tmp_path):
    out = tmp_path / "text.gltf"
    run_cli("scene", "text", "--text", "NL", "--center", "0.1,0,0.9", "--height", "0.3", "-o", out)
    doc = nlos.scene("text", text="NL", center=(0.1, 0, 0.9), height=0.3)
    assert isinstance(doc, bytes) and doc == out.read_bytes()
    written = nlos.scene("text", tmp_path / "py.gltf", text="NL", center=[0.1, 0.0, 0.9], height=0.3)
    assert (tmp_path / "py.gltf").read_bytes() == doc and written == str(tmp_path / "py.gltf")


def test_scene_kinds_are_the_clis():
    text = run_cli("scene", "--help").stdout
    sub = text.split("Subcommands:")[1].split("Kinds and parameters")[0]
    listed = set(re.findall(r"^  ([a-z_]+)\s", sub, re.M))
    assert listed and set(nlos.scene_kinds()) == listed
    for kind, spec in nlos.scene_kinds().items():  # every parameter and default as --help shows them
        for name, p in spec["params"].items():
            assert f"--{name} [{p['default']}]" in text, (kind, name)


def test_render_scene_bytes_equals_scene_file(tmp_path):
    doc = nlos.scene("patch", width=0.3, center=(0, 0, 0.7))
    path = tmp_path / "p.gltf"
    path.write_bytes(doc)
    cfg = dict(SMALL_CONFIG)
    a = nlos.render(cfg, scene=doc)
    b = nlos.render(cfg, scene=path)
    assert a.H.tobytes() == b.H.tobytes()
    assert a.H.tobytes() != nlos.render(cfg).H.tobytes()  # the override took effect


def _strings(d):
    if isinstance(d, dict):
        for v in d.values():
            yield from _strings(v)
    elif isinstance(d, list):
        for v in d:
            yield from _strings(v)
    elif isinstance(d, str):
        yield d


def _measures(d):
    """The JSON without the files list and run-time measurements."""
    if isinstance(d, dict):
        return {k: _measures(v) for k, v in d.items() if k != "files" and not k.endswith("seconds")}
    if isinstance(d, list):
        return [_measures(v) for v in d]
    return d


def _assert_equal(a, b, path=""):
    if isinstance(a, dict):
        assert isinstance(b, dict) and sorted(a) == sorted(b), path
        for k in a:
            _assert_equal(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.shape == b.shape and np.array_equal(a, b, equal_nan=True), path
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_equal(x, y, f"{path}[{i}]")
    else:
        assert a == b, path


ANALYSES = [
    ("cone", ["--point", "0.1,0,0.8", "--n", "16", "--window", "0.4", "--nu", "6", "--azimuths", "16"],
     dict(point=(0.1, 0, 0.8), n=16, window=0.4, nu=6, azimuths=16)),
    ("cone", ["--analytic-only", "--layout", "laser", "--laser", "0.2,0.1", "--grid", "8,8"],
     dict(analytic_only=True, layout="laser", laser=[0.2, 0.1], grid=(8, 8))),
    ("visibility", ["--feature", "edge", "--psi", "0,20,40", "--n", "24", "--band", "10,20"],
     dict(feature="edge", psi=[0, 20, 40], n=24, band=(10, 20))),
    ("walls", ["--theta", "30,120", "--bins", "100", "--sensors", "9", "--no-falloff"],
     dict(theta=[30, 120], bins=100, sensors=9, no_falloff=True)),
    ("psf", ["--wavelength", "0.05", "--depths", "1", "--offsets", "0", "--image-n", "8", "--map-depths", "4",
             "--map-offsets", "4", "--illumination", "confocal"],
     dict(wavelength=0.05, depths=[1], offsets=[0], image_n=8, map_depths=4, map_offsets=4,
          illumination="confocal")),
    # --lambda and lambda_, the wavelength's former names, still work
    ("wdf", ["--lambda", "0.02", "--n", "64", "--dx", "0.005", "--z", "0.5"],
     dict(lambda_=0.02, n=64, dx=0.005, z=0.5)),
    ("wdf", ["--n", "64", "--z", "0.3,0.6"], dict(n=64, z=(0.3, 0.6))),
]


@pytest.fixture(scope="module")
def cli_figures(tmp_path_factory):
    """Each of ANALYSES run by the CLI (two at a time): the --out prefix of each."""
    d = tmp_path_factory.mktemp("analyze")
    prefixes = [str(d / f"fig{i}") for i in range(len(ANALYSES))]
    run_cli_all([("analyze", what, *flags, "--out", prefix) for (what, flags, _), prefix in zip(ANALYSES, prefixes)])
    return prefixes


@pytest.mark.parametrize("case", range(len(ANALYSES)), ids=[f"{a[0]}{i}" for i, a in enumerate(ANALYSES)])
def test_analyze_equals_cli(cli_figures, case):
    what, _, kwargs = ANALYSES[case]
    prefix = cli_figures[case]
    with open(f"{prefix}.json") as f:
        cli = _arrays(json.load(f))
    # The same prefix: the files the JSON names are the same too.
    py = getattr(nlos.analyze, what)(out=prefix, **kwargs)
    _assert_equal(_measures(py), _measures(cli))
    assert py["files"] == cli["files"] and all(os.path.exists(p) for p in py["files"])
    # Without out, nothing is kept and no entry names a removed file.
    tmp = getattr(nlos.analyze, what)(**kwargs)
    assert "files" not in tmp
    assert not any(isinstance(v, str) and v.startswith(tempfile.gettempdir()) for v in _strings(tmp))


def test_metrics_equals_cli(small_capture_file, tmp_path):
    vol_path = tmp_path / "v.h5"
    vol = nlos.recon(small_capture_file, "rsd", output=vol_path)
    prefix = str(tmp_path / "m")
    run_cli("analyze", "metrics", "--volume", vol_path, "--ground-truth", small_capture_file, "--out", prefix)
    with open(prefix + ".json") as f:
        cli = _arrays(json.load(f))
    by_path = nlos.analyze.metrics(str(vol_path), small_capture_file, out=prefix)
    _assert_equal(_measures(by_path), _measures(cli))
    by_object = nlos.analyze.metrics(vol, nlos.read_capture(small_capture_file))
    assert by_object["depth"] == cli["depth"] and by_object["front_projection"] == cli["front_projection"]


def test_numeric_lists_become_arrays():
    j = _arrays({"a": [1, 2.5], "b": [[1, 2], [3, 4]], "c": ["x", "y"], "d": [[1], [2, 3]], "e": [1, None],
                 "f": [{"g": [0.5]}], "h": 3, "i": [True, False]})
    assert isinstance(j["a"], np.ndarray) and j["a"].tolist() == [1, 2.5]
    assert j["b"].shape == (2, 2)
    assert j["c"] == ["x", "y"] and j["e"] == [1, None] and j["h"] == 3 and j["i"] == [True, False]
    assert isinstance(j["d"], list) and [x.tolist() for x in j["d"]] == [[1], [2, 3]]
    assert isinstance(j["f"][0]["g"], np.ndarray)
    walls = nlos.analyze.walls(theta=[30], bins=50, sensors=5)
    assert isinstance(walls["sensors_x0_m"], np.ndarray) and walls["sensors_x0_m"].shape == (5,)


def test_analyze_unknown_keyword():
    with pytest.raises(TypeError, match="unexpected keyword argument 'lambdaa'"):
        nlos.analyze.psf(lambdaa=0.1)


def test_every_analyze_option_is_a_keyword():
    """Each subcommand's options of `nlos analyze <what> --help` are exactly its function's keywords
    (dashes as underscores), with lambda and lambda_ for --wavelength's former name --lambda (lambda
    is a Python keyword)."""
    from concurrent.futures import ThreadPoolExecutor
    kinds = ["cone", "visibility", "walls", "psf", "wdf", "metrics"]
    with ThreadPoolExecutor(3) as pool:
        helps = dict(zip(kinds, pool.map(lambda w: run_cli("analyze", w, "--help").stdout, kinds)))
    for what in kinds:
        flags = set(re.findall(r"^\s+(?:-\w,)?--([a-z][a-z0-9-]*)", helps[what], re.M)) - {"help"}
        expected = {f.replace("-", "_") for f in flags}
        if "wavelength" in expected:
            expected |= {"lambda", "lambda_"}
        args = ("v.h5", "gt.h5") if what == "metrics" else ()
        with pytest.raises(TypeError, match="unexpected keyword argument 'not_an_option'") as e:
            getattr(nlos.analyze, what)(*args, not_an_option=1)
        accepted = set(re.search(r"\(accepted: (.*)\)$", str(e.value)).group(1).split(", "))
        assert flags and accepted == expected, what


def test_visibility_spectra_as_arrays():
    """analyze.visibility(spectra=...) gives each angle's k_y = 0 slice: the power peaks on the
    k_z axis for a patch facing the wall (its spectrum is the line along its normal)."""
    r = nlos.analyze.visibility(layout="confocal", aperture=(1, 1), feature="patch", point=(0, 0, 1), size=0.1,
                                psi=[0], spectra=[0])
    sl = r["spectra"]["slices"][0]
    P = np.asarray(sl["power"])
    k = np.asarray(sl["k_cycles_per_m"])
    assert P.shape == (len(k), len(k)) and np.asarray(sl["in_cone"]).shape == P.shape
    iz, ix = np.unravel_index(np.argmax(P), P.shape)
    assert k[ix] == 0
