"""`nlos analyze <what>` and nlos.analyze.<what>() take the same parameters with the same defaults:
both are generated from one declaration per parameter in the library (analysis/analyze_options.h,
analyses()).

The CLI's side is read from `nlos analyze <what> --help` (every option line, its help text, its
quoted default); Python's from what each function accepts (the TypeError for an unknown keyword
lists it) and from what it parses (nlos._nlos._analyze_parse). test_scene_analyze.py runs both
faces on options of every analysis and compares the figures.
"""
import functools
import json
import re
from concurrent.futures import ThreadPoolExecutor

import pytest

import nlos
from nlos import _nlos
from conftest import cli_error, run_cli

TABLE = _nlos._analyze_options()
KINDS = list(TABLE)

OPTION = re.compile(r"\s*(-h,--help|--[a-z][a-z0-9-]*)(\{false\})?(?: [A-Z]+)?(?:=(\S+))?(?: x \d+| \.\.\.)?"
                    r"(?: REQUIRED)?\s+(.*)", re.S)


@functools.lru_cache(maxsize=None)
def _helps():
    with ThreadPoolExecutor(3) as pool:
        return dict(zip(KINDS, pool.map(lambda w: run_cli("analyze", w, "--help").stdout, KINDS)))


def _cli_options(what):
    """flag -> (quoted default or None, help text) of every option of `nlos analyze <what> --help`."""
    text = _helps()[what].split("Options:\n")[1].split("\n\n")[0]
    out = {}
    for entry in re.split(r"\n(?=  \S)", text.strip("\n")):
        m = OPTION.match(entry)
        assert m, entry
        default = "false" if m.group(2) else m.group(3)
        out[m.group(1)] = (default, " ".join(m.group(4).split()))
    out.pop("-h,--help")
    return out


def test_the_analyses_are_the_clis():
    text = run_cli("analyze", "--help").stdout.split("Subcommands:")[1]
    assert re.findall(r"^  ([a-z]+)\s", text, re.M) == KINDS
    for what, spec in TABLE.items():
        assert _helps()[what].splitlines()[0] == spec["description"], what
        if spec["footer"]:
            assert " ".join(spec["footer"].split()) in " ".join(_helps()[what].split()), what


@pytest.mark.parametrize("what", KINDS)
def test_one_declaration_per_cli_option(what):
    cli = _cli_options(what)
    declared = {o["flag"]: o for o in TABLE[what]["options"]}
    assert list(cli) == list(declared)  # the same options in the same order
    for flag, (default, help_text) in cli.items():
        o = declared[flag]
        assert help_text == o["help"], flag
        if o["show_default"]:
            assert default == o["default"], flag
        elif o["type"] != "negated_flag":
            assert default is None, flag
    for o in TABLE[what]["options"]:  # an alias still works but is not listed
        for alias in o["flag_aliases"]:
            assert alias not in cli and alias not in _helps()[what]


@pytest.mark.parametrize("what", KINDS)
def test_python_accepts_the_declared_keywords(what):
    keywords = {k for o in TABLE[what]["options"] for k in [o["keyword"], *o["aliases"]]}
    args = ("v.h5", "gt.h5") if what == "metrics" else ()
    with pytest.raises(TypeError, match="unexpected keyword argument 'not_an_option'") as e:
        getattr(nlos.analyze, what)(*args, not_an_option=1)
    accepted = set(re.search(r"\(accepted: (.*)\)$", str(e.value)).group(1).split(", "))
    assert accepted == keywords


@pytest.mark.parametrize("what", KINDS)
def test_same_defaults(what):
    parsed = _nlos._analyze_parse(what, {})
    assert list(parsed) == [o["keyword"] for o in TABLE[what]["options"]]
    for o in TABLE[what]["options"]:
        assert parsed[o["keyword"]] == o["default"], o["keyword"]


def _other_value(o):
    t = o["type"]
    if t in ("flag", "negated_flag"):
        return True
    if t in ("integer", "count"):
        return int(o["default"]) + 3
    if t == "number":
        return float(o["default"]) * 2 + 0.375
    if t in ("numbers", "integers"):
        n = o["count"] or 3
        return [7] * n if t == "integers" else [0.375] * n
    if t == "paths":
        return ["some/where.h5"]
    if t in ("path", "prefix"):
        return "some/where"
    return "some_word"


@pytest.mark.parametrize("what", KINDS)
def test_each_keyword_sets_its_own_parameter(what):
    defaults = _nlos._analyze_parse(what, {})
    for o in TABLE[what]["options"]:
        for kw in [o["keyword"], *o["aliases"]]:
            parsed = _nlos._analyze_parse(what, {kw: _other_value(o)})
            changed = {k for k in parsed if parsed[k] != defaults[k]}
            assert changed == {o["keyword"]}, (what, kw)


def test_docstrings_list_every_keyword():
    for what, spec in TABLE.items():
        doc = getattr(nlos.analyze, what).__doc__
        assert doc.startswith(spec["description"]), what
        for o in spec["options"]:
            if o["keyword"] == "out" or o["required"]:  # the signature's arguments, described in prose
                continue
            assert o["keyword"] in doc and o["help"] in doc, (what, o["keyword"])


def test_wavelength_is_named_as_in_recon(tmp_path):
    """--wavelength (nlos recon's name) and its former name --lambda set the same parameter, on the
    CLI and in Python (wavelength, lambda_, lambda)."""
    assert "--wavelength" in run_cli("recon", "--help").stdout
    for what in ("psf", "wdf"):
        o = next(o for o in TABLE[what]["options"] if o["keyword"] == "wavelength")
        assert o["flag_aliases"] == ["--lambda"] and o["aliases"] == ["lambda", "lambda_"]
    flags = ["--depths", "1", "--offsets", "0", "--image-n", "8", "--map-depths", "4", "--map-offsets", "4"]
    run_cli("analyze", "psf", "--wavelength", "0.05", *flags, "--out", tmp_path / "a")
    run_cli("analyze", "psf", "--lambda", "0.05", *flags, "--out", tmp_path / "b")
    a, b = (json.loads((tmp_path / f"{x}.json").read_text()) for x in "ab")
    assert a.pop("files") != b.pop("files") and a == b
    for kw in ("wavelength", "lambda_", "lambda"):
        assert _nlos._analyze_parse("psf", {kw: 0.05})["wavelength"] == "0.05"


def test_bad_values_name_the_option(tmp_path):
    out = ["--out", tmp_path / "bad"]
    assert cli_error("analyze", "psf", "--wavelength", "abc", *out) == ("Could not convert: --wavelength = abc (see --help)", 2)
    assert cli_error("analyze", "psf", "--lambda", "abc", *out) == ("Could not convert: --lambda = abc (see --help)", 2)
    for what in ("psf", "wdf"):
        for v in ("0", "-1", "nan"):
            assert cli_error("analyze", what, "--wavelength", v, *out) == ("--wavelength: wavelength must be positive", 2)
    assert cli_error("analyze", "cone", "--point", "1,2", *out)[1] == 2
    with pytest.raises(TypeError, match=r"analyze.psf\(\): wavelength must be a number, got str"):
        nlos.analyze.psf(wavelength="abc")
    with pytest.raises(TypeError, match=r"analyze.psf\(\): lambda_ must be a number, got str"):
        nlos.analyze.psf(lambda_="abc")
    for f in (nlos.analyze.psf, nlos.analyze.wdf):
        with pytest.raises(ValueError, match="--wavelength: wavelength must be positive"):
            f(wavelength=float("nan"))
    with pytest.raises(ValueError, match="--point: expects 3 values, got 2"):
        nlos.analyze.cone(point=(1, 2))
    with pytest.raises(ValueError, match="--n: must be >= 0"):
        nlos.analyze.cone(n=-3)
