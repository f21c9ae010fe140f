"""Bad input raises ValueError (FileNotFoundError for a missing file) with the CLI's message."""
import json

import pytest

import nlos
from conftest import SMALL_CONFIG, cli_error, cli_errors_all


def _write(path, text):
    path.write_text(text)
    return str(path)


def _same(exc_info, cli_args):
    msg, rc = cli_error(*cli_args)
    assert rc == 2  # the CLI's "bad input" exit code
    assert str(exc_info.value) == msg


def test_unknown_config_key(tmp_path):
    cfg = dict(SMALL_CONFIG, time={"bins": 10, "bin_widht_ps": 32})
    path = _write(tmp_path / "bad.json", json.dumps(cfg))
    with pytest.raises(ValueError) as e:
        nlos.render(path)
    _same(e, ["render", path, "-o", tmp_path / "x.h5"])
    assert str(e.value) == f"{path}: time.bin_widht_ps: unknown key"
    # A dict is checked the same way; its file name is "config".
    with pytest.raises(ValueError) as e:
        nlos.render(cfg)
    assert str(e.value) == "config: time.bin_widht_ps: unknown key"


def test_config_value_checks(tmp_path):
    cfg = dict(SMALL_CONFIG, scan={"type": "confocal", "sensor_grid": [0, 16]})
    path = _write(tmp_path / "grid.json", json.dumps(cfg))
    with pytest.raises(ValueError) as e:
        nlos.render(path)
    _same(e, ["render", path, "-o", tmp_path / "x.h5"])
    assert "scan.sensor_grid" in str(e.value)


def test_missing_config_file(tmp_path):
    path = str(tmp_path / "missing.json")
    with pytest.raises(FileNotFoundError) as e:
        nlos.render(path)
    _same(e, ["render", path])


def test_malformed_config_file(tmp_path):
    path = _write(tmp_path / "broken.json", '{"scene": \n "x",, }')
    with pytest.raises(ValueError) as e:
        nlos.render(path)
    _same(e, ["render", path])
    assert str(e.value).startswith(f"{path}:2:")


def test_missing_scene(tmp_path):
    path = _write(tmp_path / "noscene.json", json.dumps(dict(SMALL_CONFIG, scene="nope.gltf")))
    with pytest.raises(FileNotFoundError) as e:
        nlos.render(path)
    _same(e, ["render", path, "-o", tmp_path / "x.h5"])


def test_render_output_directory_missing(small_config_path, tmp_path):
    out = str(tmp_path / "nodir" / "x.h5")
    with pytest.raises(FileNotFoundError) as e:
        nlos.render(small_config_path, output=out)
    _same(e, ["render", small_config_path, "-o", out])


def test_read_capture_errors(tmp_path, small_config_path):
    missing = str(tmp_path / "missing.h5")
    with pytest.raises(FileNotFoundError) as e:
        nlos.read_capture(missing)
    _same(e, ["info", missing])
    junk = tmp_path / "junk.h5"
    junk.write_bytes(bytes(range(256)) * 12)
    with pytest.raises(ValueError) as e:
        nlos.read_capture(str(junk))
    _same(e, ["info", junk])
    with pytest.raises(ValueError) as e:  # a file that exists but is no capture
        nlos.read_capture(small_config_path)
    _same(e, ["info", small_config_path])


RECON_ERRORS = [
    (dict(method="foo"), ["--method", "foo"]),
    (dict(method="rsd", threads=-1), ["--method", "rsd", "--threads", "-1"]),
    (dict(method="rsd", skip_bins=200), ["--method", "rsd", "--skip-bins", "200"]),
    (dict(method="rsd", wavelength=0.05), ["--method", "rsd", "--wavelength", "0.05"]),
    (dict(method="fbp", filter="sharp"), ["--method", "fbp", "--filter", "sharp"]),
    (dict(method="lct", background="lots"), ["--method", "lct", "--background", "lots"]),
    (dict(method="rsd", max_memory=-1), ["--method", "rsd", "--max-memory", "-1"]),
    (dict(method="rsd", x_min=0.5, x_max=-0.5), ["--method", "rsd", "--x-min", "0.5", "--x-max", "-0.5"]),
]


@pytest.fixture(scope="module")
def cli_recon_errors(small_capture_file, tmp_path_factory):
    """The CLI's (message, exit code) for each of RECON_ERRORS (run two at a time)."""
    d = tmp_path_factory.mktemp("recon_errors")
    return cli_errors_all([["recon", small_capture_file, "-o", d / f"v{i}.h5", *flags]
                           for i, (_, flags) in enumerate(RECON_ERRORS)])


@pytest.mark.parametrize("case", range(len(RECON_ERRORS)), ids=[" ".join(f) for _, f in RECON_ERRORS])
def test_recon_errors(small_capture_file, cli_recon_errors, case):
    kwargs = dict(RECON_ERRORS[case][0])
    method = kwargs.pop("method")
    with pytest.raises(ValueError) as e:
        nlos.recon(small_capture_file, method, **kwargs)
    msg, rc = cli_recon_errors[case]
    assert rc == 2
    assert str(e.value) == msg


def test_recon_output_directory_missing(small_capture_file, tmp_path):
    out = str(tmp_path / "nodir" / "v.h5")
    with pytest.raises(FileNotFoundError) as e:
        nlos.recon(small_capture_file, "rsd", output=out)
    _same(e, ["recon", small_capture_file, "--method", "rsd", "-o", out])


def test_type_errors_name_the_keyword(small_capture):
    with pytest.raises(TypeError, match="nx must be an integer"):
        nlos.recon(small_capture, "rsd", nx=3.5)
    with pytest.raises(TypeError, match="direct must be True or False"):
        nlos.recon(small_capture, "bp", direct="yes")
    with pytest.raises(TypeError, match="config must be a dict or a path"):
        nlos.render(42)


def test_scene_errors(tmp_path):
    with pytest.raises(ValueError) as e:
        nlos.scene("patch", width=-1)
    _same(e, ["scene", "patch", "--width", "-1", "-o", tmp_path / "p.gltf"])
    with pytest.raises(ValueError, match="unknown parameter"):
        nlos.scene("patch", widht=1)
    with pytest.raises(ValueError, match="unknown kind 'blob'"):
        nlos.scene("blob")


def test_analyze_errors(tmp_path):
    with pytest.raises(ValueError) as e:
        nlos.analyze.psf(illumination="foo")
    _same(e, ["analyze", "psf", "--illumination", "foo", "--out", tmp_path / "psf"])
    with pytest.raises(FileNotFoundError):
        nlos.analyze.metrics(str(tmp_path / "none.h5"), str(tmp_path / "none_gt.h5"))
