"""`nlos recon` and nlos.recon() take the same parameters with the same defaults: both are generated
from one declaration per parameter in the library (recon/recon_job.h, recon_options()).

The CLI's side is read from `nlos recon --help` (every option line, its help text, its quoted
default); Python's from what recon() accepts (the TypeError for an unknown keyword lists it) and
from what it parses (nlos._nlos._recon_parse). test_cli_parity.py then runs both faces with the
defaults and with options of every family and compares the volumes and their records.
"""
import functools
import math
import re

import pytest

import nlos
from nlos import _nlos
from conftest import run_cli


@functools.lru_cache(maxsize=None)
def _cli_options():
    """flag -> help text of every option of `nlos recon --help` (CLI11's --help left out)."""
    text = run_cli("recon", "--help").stdout.split("Methods:")[0]
    out = {}
    entries = re.split(r"\n(?=  \S)", text.split("Options:")[1].strip("\n"))
    for e in entries:
        m = re.match(r"\s*((?:-\w,)?--[a-z][a-z-]*)(?: [A-Z:]+(?: REQUIRED)?)?\s+(.*)", e, re.S)
        assert m, e
        out[m.group(1)] = " ".join(m.group(2).split())
    out.pop("-h,--help")
    return out


def _table():
    return _nlos._recon_options()


def test_one_declaration_per_cli_option():
    cli = _cli_options()
    declared = {o["flag"]: o for o in _table() if o["flag"] != "capture"}
    assert set(cli) == set(declared)
    for flag, help_text in cli.items():
        assert help_text == " ".join(declared[flag]["help"].split()), flag


def test_python_accepts_the_declared_keywords(small_capture):
    keywords = [o["keyword"] for o in _table() if o["keyword"] is not None]
    assert keywords == nlos.recon_parameters()
    with pytest.raises(TypeError) as e:
        nlos.recon(small_capture, "rsd", not_an_option=1)
    accepted = re.search(r"\(accepted: (.*)\)", str(e.value)).group(1).split(", ")
    assert sorted(accepted) == sorted(keywords)


def test_same_defaults():
    parsed = _nlos._recon_parse("rsd", {})
    for o in _table():
        if o["keyword"] is None:
            continue
        assert parsed[o["keyword"]] == o["python_default"], o["keyword"]
        if o["keyword"] == "quiet":  # the one face difference: a Python call prints no progress
            assert (o["default"], o["python_default"]) == ("false", "true")
        else:
            assert o["python_default"] == o["default"], o["keyword"]
        quoted = re.search(r"\[default: ([^],;]*)", o["help"])
        if quoted:
            assert quoted.group(1) == o["default"], o["keyword"]


def _other_value(o):
    t = o["type"]
    if t in ("flag", "boolean"):
        return o["python_default"] != "true"
    if t in ("integer", "count"):
        return int(o["default"]) + 3
    if t in ("number", "number_or_auto", "positive_or_auto"):
        return 0.375 if o["default"] in ("auto", "0") else float(o["default"]) * 2
    if t == "path":
        return "some/where"
    return "log" if o["keyword"] == "filter" else "none"


def test_each_keyword_sets_its_own_parameter():
    defaults = _nlos._recon_parse("rsd", {})
    for o in _table():
        kw = o["keyword"]
        if kw is None:
            continue
        parsed = _nlos._recon_parse("rsd", {kw: _other_value(o)})
        changed = {k for k in parsed if parsed[k] != defaults[k]}
        assert changed == {kw}, kw


def test_auto_numbers_take_auto_and_none():
    for o in _table():
        if o["type"] in ("number_or_auto", "positive_or_auto"):
            for v in ("auto", None):
                assert _nlos._recon_parse("rsd", {o["keyword"]: v})[o["keyword"]] == "auto"
