"""nlos.analyze: the missing-cone analyses of ``nlos analyze``, returning their figures.

Each function takes the subcommand's options as keywords (dashes as underscores; ``analytic_only``
and ``no_falloff`` for the negated flags; vectors such as ``point=(0, 0, 1)`` as sequences) and
returns the JSON figure the CLI writes to ``<out>.json`` as a dict, with every numeric list turned
into a numpy array. ``wavelength`` is ``--wavelength`` (``lambda_`` and ``lambda``, for the former
``--lambda``, are still accepted). With ``out=None`` (the default) the report's files are written
to a temporary folder and removed, and the dict has no "files" entry nor any other entry naming
those files; with ``out="prefix"`` they are kept, as the CLI keeps them, and the dict is exactly
the CLI's JSON. The keywords, their defaults and the docstrings' lists come from the library's one
declaration per option (analysis/analyze_options.h), as ``nlos analyze <what> --help`` does.
Bad options raise ValueError with the CLI's message (naming the flag); unknown keywords TypeError.
"""
import json as _json
import numbers as _numbers
import os as _os
import tempfile as _tempfile

import numpy as _np

from . import _nlos

__all__ = ["cone", "visibility", "walls", "psf", "wdf", "metrics"]


def _arrays(x):
    """Numeric (nested, rectangular) lists as numpy arrays; everything else as it is."""
    if isinstance(x, dict):
        return {k: _arrays(v) for k, v in x.items()}
    if isinstance(x, list) and x:
        if all(isinstance(e, _numbers.Real) and not isinstance(e, bool) for e in x):
            return _np.asarray(x, dtype=float)
        conv = [_arrays(e) for e in x]
        if all(isinstance(e, _np.ndarray) for e in conv) and len({e.shape for e in conv}) == 1:
            return _np.stack(conv)
        return conv
    return x


def _drop_paths(x, folder):
    """x without the entries naming files in `folder` (a removed temporary folder)."""
    inside = lambda v: isinstance(v, str) and v.startswith(folder + _os.sep)
    if isinstance(x, dict):
        return {k: _drop_paths(v, folder) for k, v in x.items()
                if not inside(v) and not (isinstance(v, list) and v and all(inside(e) for e in v))}
    if isinstance(x, list):
        return [_drop_paths(v, folder) for v in x]
    return x


def _run(what, out, params):
    if out is not None:
        params["out"] = _os.fspath(out)
        return _arrays(_nlos._analyze(what, params))
    with _tempfile.TemporaryDirectory(prefix="nlos-analyze-") as d:
        params["out"] = _os.path.join(d, what)
        j = _nlos._analyze(what, params)
    j = _drop_paths(j, d)
    j.pop("files", None)
    return _arrays(j)


def cone(out=None, **params):
    return _run("cone", out, params)


def visibility(out=None, **params):
    return _run("visibility", out, params)


def walls(out=None, **params):
    return _run("walls", out, params)


def psf(out=None, **params):
    return _run("psf", out, params)


def wdf(out=None, **params):
    return _run("wdf", out, params)


def metrics(volume, ground_truth, out=None, **params):
    from . import Volume, Capture
    with _tempfile.TemporaryDirectory(prefix="nlos-metrics-") as d:
        vol_path = volume
        if isinstance(volume, Volume):
            vol_path = _os.path.join(d, "volume.h5")
            volume.write(vol_path)
        gt_path = ground_truth
        if isinstance(ground_truth, Capture):
            info = ground_truth.scene_info
            if "ground_truth" not in info:
                raise ValueError("ground_truth: the capture's scene_info has no ground_truth")
            gt_path = _os.path.join(d, "ground_truth.json")
            with open(gt_path, "w") as f:
                _json.dump(info, f)
        params["volume"] = _os.fspath(vol_path)
        params["ground_truth"] = _os.fspath(gt_path)
        j = _run("metrics", out, params)
    if isinstance(volume, Volume):
        j["volume"] = None
    if isinstance(ground_truth, Capture):
        j["ground_truth"] = ground_truth.path
    return j


def _keyword_docs(spec, skip=()):
    """The keyword list of a docstring, from the analysis's declarations (help and default)."""
    lines = []
    for o in spec["options"]:
        if o["keyword"] in skip:
            continue
        names = ", ".join([o["keyword"], *o["aliases"]])
        default = f" [default: {o['default']}]" if o["show_default"] else ""
        lines.append(f"    {names} ({o['flag']}): {o['help']}{default}")
    return "\n".join(lines)


_SPECS = _nlos._analyze_options()


def _document(fn, what, intro="", skip=("out",)):
    spec = _SPECS[what]
    doc = f"{spec['description']} (``nlos analyze {what}``).\n\n"
    if intro:
        doc += intro + "\n\n"
    doc += "out: the output prefix (None: a temporary folder, removed). Keywords:\n\n" + _keyword_docs(spec, skip)
    if spec["footer"]:
        doc += "\n\n" + spec["footer"]
    fn.__doc__ = doc


_document(cone, "cone")
_document(visibility, "visibility")
_document(walls, "walls")
_document(psf, "psf")
_document(wdf, "wdf")
_document(metrics, "metrics",
          intro="volume: a Volume or a volume file; ground_truth: a Capture whose scene_info holds the ground "
                "truth, a capture file, or a JSON file.",
          skip=("out", "volume", "ground_truth"))
