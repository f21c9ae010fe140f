"""nlos: transient rendering, reconstruction and analysis for non-line-of-sight imaging, from Python.

The Python face of the same C++ library the ``nlos`` command is the shell face of::

    import nlos
    cap = nlos.render("scenes/stock/letter4.json", seed=1)     # -> nlos.Capture (H as numpy, no copy)
    vol = nlos.recon(cap, "rsd")                               # -> nlos.Volume (data as numpy, no copy)
    front = vol.views()["front"]

Functions take the CLI's inputs (the capture config, ``nlos recon``'s options as keywords) and raise
ValueError (FileNotFoundError for a missing file) with the CLI's message. Rendering and
reconstructing release the GIL; Ctrl-C stops a render or an RSD / backprojection reconstruction
and raises KeyboardInterrupt, leaving no file behind. See docs/python.md.
"""
import json as _json
import os as _os
import tempfile as _tempfile

from . import _nlos
from ._nlos import (Capture, Volume, read_capture, read_volume, load_arrays, methods, recon_parameters,
                    scene_kinds)
from ._progress import progress_callback as _progress_callback
from . import analyze
from .dataset import Dataset

__version__ = _nlos.__version__

__all__ = ["Capture", "Volume", "Dataset", "render", "read_capture", "load_arrays", "recon", "read_volume", "scene",
           "scene_kinds", "methods", "recon_parameters", "analyze"]


def _json_default(x):
    if hasattr(x, "tolist"):  # numpy scalars and arrays
        return x.tolist()
    if isinstance(x, _os.PathLike):
        return _os.fspath(x)
    raise TypeError(f"config: a {type(x).__name__} cannot be stored in a capture config")


def _render_call(config, scene, progress, params):
    """nlos.render() with its keywords collected (params: keyword -> value, as the caller gave them)."""
    cfg_json = cfg_path = None
    if isinstance(config, dict):
        cfg_json = _json.dumps(config, default=_json_default, allow_nan=False)
    elif isinstance(config, (str, _os.PathLike)):
        cfg_path = _os.fspath(config)
    else:
        raise TypeError(f"render(): config must be a dict or a path to a JSON file, got {type(config).__name__}")
    cb = _progress_callback(progress)
    tmpdir = None
    try:
        scene_path = None
        if isinstance(scene, (bytes, bytearray)):
            tmpdir = _tempfile.TemporaryDirectory(prefix="nlos-scene-")
            scene_path = _os.path.join(tmpdir.name, "scene.gltf")
            with open(scene_path, "wb") as f:
                f.write(scene)
        elif scene is not None:
            scene_path = _os.path.abspath(_os.fspath(scene))
        return _nlos._render(cfg_json, cfg_path, "config", scene_path, params, cb)
    finally:
        if tmpdir is not None:
            tmpdir.cleanup()


# nlos.render()'s own parameters beside the declared ones (render/render_job.cpp, render_options()):
# their place in the signature and their docstring paragraphs.
_RENDER_DOC_HEAD = """Render a transient capture, as ``nlos render config.json`` does, and return it as a Capture.

    config: the capture config, a JSON file path (relative paths in it are relative to the file, as
        for the CLI) or a dict of the same schema (relative paths relative to the working directory).
        Every key is checked exactly as the CLI checks it: an unknown or mistyped key raises
        ValueError naming the file (``config`` for a dict) and the key path.
    scene: overrides the config's "scene": a glTF path, or the glTF document as bytes (what
        ``nlos.scene(kind)`` returns).
"""
_RENDER_DOC_PROGRESS = """    progress: a callable ``progress(done, total, label)`` called from the calling thread a few
        times a second, or a tqdm-like object (with ``update``); None for none.
"""
_RENDER_DOC_TAIL = """
    The GIL is released while rendering: other Python threads run meanwhile. Ctrl-C stops the render
    and raises KeyboardInterrupt.
    """


def _make_render():
    """nlos.render, generated from the declarations (as dataclasses generates its methods): the
    signature config, scene, the declarations Python takes by position, progress, then the others
    keyword-only, each with its declared default; the docstring from their paragraphs."""
    import textwrap
    declared = [o for o in _nlos._render_options() if o["keyword"] is not None]
    by_position = [o for o in declared if o["python_positional"]]
    by_keyword = [o for o in declared if not o["python_positional"]]

    def params(opts):
        return [f"{o['keyword']}=_defaults[{o['keyword']!r}]" for o in opts]

    def docs(opts):
        return "".join(textwrap.fill(f"{o['keyword']}: {o['doc']}", width=100, initial_indent="    ",
                                     subsequent_indent="        ") + "\n" for o in opts)

    signature = ", ".join(["config", "scene=None", *params(by_position), "progress=None", "*", *params(by_keyword)])
    collected = ", ".join(f"{o['keyword']!r}: {o['keyword']}" for o in declared)
    source = f"def render({signature}):\n    return _call(config, scene, progress, {{{collected}}})\n"
    namespace = {"_defaults": {o["keyword"]: o["python_value"] for o in declared}, "_call": _render_call}
    exec(compile(source, "<nlos.render, generated from _nlos._render_options()>", "exec"), namespace)
    f = namespace["render"]
    f.__module__ = __name__
    f.__doc__ = _RENDER_DOC_HEAD + docs(by_position) + _RENDER_DOC_PROGRESS + docs(by_keyword) + _RENDER_DOC_TAIL
    return f


render = _make_render()


def recon(capture, method="rsd", *, progress=None, **params):
    """Reconstruct a volume from a capture, as ``nlos recon capture --method METHOD`` does.

    capture: a Capture, or a path to any capture the CLI reads (then the .mat options below apply).
    method: one of nlos.methods() (rsd, rsd-transient, rsd-photo, rsd-perspective, rsd-fresnel,
        bp, fbp, lct, fk, pf-lct).
    params: every option of ``nlos recon --help`` as a keyword, dashes as underscores
        (nlos.recon_parameters() lists them): the volume (x_min ... z_max, voxel, voxel_z, nx, ny,
        nz; numbers, or None / "auto"), the phasor field (wavelength, allow_aliasing, cycles,
        spectrum_threshold, perspective_alpha, sections, frames, frequency_block), the baselines
        (snr, filter, log_sigma, midpoint, direct, compensate_falloff), background ("auto", "none"
        or counts per bin), max_memory (GiB), skip_bins, threads, quiet (default True here), and
        for .mat paths bin_width_ps, half_width, downsample_t, max_bins. Flags are booleans.
    progress: as for render().

    Returns a Volume whose ``info`` records what ``nlos recon -o`` records. Bad parameters raise
    ValueError with the CLI's message (naming the flag); unknown keywords raise TypeError.
    The GIL is released while reconstructing.
    """
    return _nlos._recon(capture, method, dict(params), _progress_callback(progress))


def _scene_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v
    if hasattr(v, "tolist"):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return ",".join(_scene_value(x) for x in v)
    if isinstance(v, float):  # as one would type it: 0.5, 1 (not 1.0), 1e-05
        s = repr(v)
        return s[:-2] if s.endswith(".0") else s
    if isinstance(v, int):
        return str(v)
    raise TypeError(f"scene(): cannot pass a {type(v).__name__} as a scene parameter")


def scene(kind, output=None, **params):
    """Build a parametric hidden scene, as ``nlos scene KIND --param value -o scene.gltf`` does.

    kind: patch, text, bars, three_patches, room or shelf (nlos.scene_kinds() lists every kind
        with its parameters, defaults and help).
    params: the kind's parameters; numbers, strings, or sequences for x,y,z-style values
        (``center=(0, 0, 1)``).
    output: a .gltf path to write (atomically); returns the path. None: returns the glTF document
        (JSON text with the buffer embedded) as bytes, which render(scene=...) accepts.
    """
    values = {k: _scene_value(v) for k, v in params.items()}
    out = None if output is None else _os.fspath(output)
    return _nlos._scene(kind, values, out)


def _views(self, depth_threshold=0.2):
    """The four views ``nlos recon --png`` writes, as float arrays oriented as the images are.

    Every view is drawn as a person standing at the wall sees the hidden scene (text facing the
    wall reads right). Returns a dict: ``front`` (ny x nx: the maximum over z of |data|, seen from
    the wall: row 0 the largest y, column 0 the largest x, since the wall frame's x runs right to
    left for that viewer), ``top`` (nz x nx: maximum over y, seen from above with the wall along
    the bottom: row 0 the farthest depth, columns as ``front``'s), ``side`` (ny x nz: maximum over
    x, seen from the viewer's right: column 0 nearest the wall), ``depth`` (ny x nx, as ``front``:
    the z of the front maximum, in metres, NaN where the maximum is below ``depth_threshold`` of
    the global maximum). A transient volume is first summed over time of
    |data|, as for the PNGs. A perspective (rsd-perspective) volume, whose planes have their own
    lateral axes, is viewed on ``self.wall_frame()`` (its planes at their true positions), as the
    PNGs are, so its views are larger than nx x ny.
    """
    import numpy as np
    if "perspective" in self.info:
        return self.wall_frame().views(depth_threshold)
    d = self.data
    if d.ndim == 4:
        mag = np.zeros(d.shape[1:], dtype=np.float32)
        for frame in d:  # the PNGs' order of summation (frame by frame, in float32)
            mag += np.abs(frame)
    else:
        mag = np.abs(d)
    front = mag.max(axis=2)                    # (nx, ny)
    iz = mag.argmax(axis=2)                    # first maximum, as the PNGs
    z = np.asarray(self.z)
    depth = z[iz].astype(np.float64)
    gmax = float(front.max()) if front.size else 0.0
    # compared in double precision, as core/image.cpp compares
    depth[~((gmax > 0) & (front.astype(np.float64) >= depth_threshold * gmax))] = np.nan
    return {
        "front": front.T[::-1, ::-1].copy(),
        "top": mag.max(axis=1).T[::-1, ::-1].copy(),  # (nz, nx)
        "side": mag.max(axis=0)[::-1].copy(),         # (ny, nz)
        "depth": depth.T[::-1, ::-1].copy(),
    }


Volume.views = _views
