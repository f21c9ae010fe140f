"""`nlos render` and nlos.render() take the same parameters with the same defaults: both are
generated from one declaration per parameter in the library (render/render_job.h,
render_options()), as recon's are (test_recon_options.py).

The CLI's side is read from `nlos render --help` (every option line and its help text); Python's
from nlos.render's signature (made from the declarations in nlos/__init__.py) and from what it
parses (nlos._nlos._render_parse). test_cli_parity.py renders with both faces and compares the files.
"""
import functools
import inspect
import re

import pytest

import nlos
from nlos import _nlos
from conftest import run_cli

# nlos.render()'s own parameters (Python conversions: a dict config, glTF bytes, a callback).
PYTHON_ONLY = {"config", "scene", "progress"}


@functools.lru_cache(maxsize=None)
def _cli_options():
    """flag -> help text of every option of `nlos render --help` (CLI11's --help left out)."""
    text = run_cli("render", "--help").stdout
    out = {}
    entries = re.split(r"\n(?=  \S)", text.split("Options:")[1].strip("\n"))
    for e in entries:
        m = re.match(r"\s*((?:-\w,)?--[a-z][a-z-]*)(?: [A-Z:]+(?: REQUIRED)?)?\s+(.*)", e, re.S)
        assert m, e
        out[m.group(1)] = " ".join(m.group(2).split())
    out.pop("-h,--help")
    return out


def _table():
    return _nlos._render_options()


def test_one_declaration_per_cli_option():
    cli = _cli_options()
    declared = {o["flag"]: o for o in _table() if o["keyword"] is not None}
    assert set(cli) == set(declared)
    for flag, help_text in cli.items():
        assert help_text == " ".join(declared[flag]["help"].split()), flag
    positional = [o["flag"] for o in _table() if o["keyword"] is None]
    assert positional == ["config"]
    assert "render [OPTIONS] config" in run_cli("render", "--help").stdout


def test_python_takes_the_declared_keywords():
    keywords = [o["keyword"] for o in _table() if o["keyword"] is not None]
    params = inspect.signature(nlos.render).parameters
    assert set(params) - PYTHON_ONLY == set(keywords)
    assert list(params)[:2] == ["config", "scene"]
    for o in _table():
        if o["keyword"] is None:
            continue
        p = params[o["keyword"]]
        kind = p.POSITIONAL_OR_KEYWORD if o["python_positional"] else p.KEYWORD_ONLY
        assert p.kind == kind, o["keyword"]
        assert o["keyword"] + ": " + o["doc"].split()[0] in nlos.render.__doc__, o["keyword"]
    with pytest.raises(TypeError, match="render\\(\\) got an unexpected keyword argument 'not_an_option'"):
        nlos.render({}, not_an_option=1)


def test_same_defaults():
    parsed = _nlos._render_parse({})
    params = inspect.signature(nlos.render).parameters
    for o in _table():
        kw = o["keyword"]
        if kw is None:
            continue
        assert parsed[kw] == o["python_default"], kw
        assert params[kw].default == o["python_value"], kw
        assert params[kw].default is None or type(params[kw].default) is type(o["python_value"]), kw
        if kw == "quiet":  # the one face difference: a Python call prints no progress
            assert (o["default"], o["python_default"]) == ("false", "true")
        else:
            assert o["python_default"] == o["default"], kw
    # An unset seed is the config's render.seed on both faces.
    assert parsed["seed"] == "none" and params["seed"].default is None


def _other_value(o):
    t = o["type"]
    if t == "flag":
        return o["python_default"] != "true"
    if t in ("integer", "seed"):
        return 3
    return "some/where.h5"


def test_each_keyword_sets_its_own_parameter():
    defaults = _nlos._render_parse({})
    for o in _table():
        kw = o["keyword"]
        if kw is None:
            continue
        parsed = _nlos._render_parse({kw: _other_value(o)})
        assert {k for k in parsed if parsed[k] != defaults[k]} == {kw}, kw


@pytest.mark.parametrize("kwargs, error, words", [
    ({"threads": True}, TypeError, ["threads", "integer"]),
    ({"threads": 1.5}, TypeError, ["threads", "integer"]),
    ({"threads": -1}, ValueError, ["--threads", ">= 0"]),
    ({"seed": "7"}, TypeError, ["seed", "integer or None"]),
    ({"seed": float("nan")}, TypeError, ["seed", "integer or None"]),
    ({"seed": -2}, ValueError, ["--seed", ">= 0"]),
    ({"output": 3}, TypeError, ["output", "path"]),
    ({"quiet": "yes"}, TypeError, ["quiet", "True or False"]),
])
def test_bad_keywords_name_the_option(small_config_path, kwargs, error, words):
    with pytest.raises(error) as e:
        nlos.render(small_config_path, **kwargs)
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize("args, words", [
    (["--threads", "-1"], ["--threads"]),
    (["--seed", "-1"], ["--seed"]),
    (["--seed", "x"], ["--seed"]),
    (["--not-an-option"], ["--not-an-option"]),
])
def test_bad_flags_name_the_option(small_config_path, args, words):
    p = run_cli("render", small_config_path, *args, check=False)
    assert p.returncode != 0
    for w in words:
        assert w in p.stderr
