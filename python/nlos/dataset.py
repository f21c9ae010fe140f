"""nlos.Dataset: the items of a dataset written by ``nlos dataset`` (docs/dataset.md), for training loops."""
import json as _json
import os as _os

__all__ = ["Dataset"]


class Dataset:
    """The complete items of an ``nlos dataset`` output folder, in manifest order.

    ``len(ds)``, ``ds[i]`` (negative indices too) and ``iter(ds)`` follow the protocol of
    ``torch.utils.data.Dataset`` (map-style), so it can be handed to a ``torch.utils.data.DataLoader``
    as it is; torch is never imported. An item is a dict of numpy arrays, ints and strings, which
    DataLoader's default collation batches (for items of one capture shape; tested with worker
    processes, python/tests/test_dataset.py) and which pickles::

        item        the item's index in the dataset (the manifest's "item")
        seed        the item's seed, as decimal text (seeds are unsigned 64-bit: as an int, half of them
                    overflow the int64 that DataLoader's collation makes of an int)
        family      the scene family
        H           the capture's measurement (float32, time on axis 0)
        t           the start of each time bin, metres of path
        depth, normals, albedo   the ground-truth maps (float64; depth -1 where nothing is hit)
        params      the family-level parameters drawn for the item, as JSON text (``json.loads`` gives
                    the dict, as does ``ds.rows[i]["params"]``): families differ in their keys, and
                    DataLoader's collation batches a dict field only when every item has its keys
        capture     the capture file's path
        scene       the scene file's path

    Pass ``transform`` (a function of that dict) to return something else; ``ds.capture(i)`` gives
    the item's nlos.Capture and ``ds.rows[i]`` its full manifest row (objects, capture config,
    totals, timing).

    directory: the dataset's output folder (holding manifest.jsonl). FileNotFoundError if it or
    its manifest is missing; ValueError naming the line for a malformed manifest.
    """

    def __init__(self, directory, transform=None):
        self.directory = _os.fspath(directory)
        self.transform = transform
        manifest = _os.path.join(self.directory, "manifest.jsonl")
        if not _os.path.isdir(self.directory):
            raise FileNotFoundError(f"{self.directory}: dataset folder does not exist")
        if not _os.path.isfile(manifest):
            raise FileNotFoundError(f"{manifest}: no manifest (run `nlos dataset cfg.json -o {self.directory}`, "
                                    f"or `--manifest-only` after a job array)")
        rows = []
        with open(manifest) as f:
            for n, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    row = _json.loads(line)
                except ValueError as e:
                    raise ValueError(f"{manifest}:{n}: malformed JSON ({e})") from None
                for key in ("item", "files"):
                    if key not in row:
                        raise ValueError(f"{manifest}:{n}: {key}: missing")
                if "capture" not in row["files"]:
                    raise ValueError(f"{manifest}:{n}: files.capture: missing")
                rows.append(row)
        self.rows = rows

    def __len__(self):
        """Number of complete items."""
        return len(self.rows)

    def _index(self, i):
        if not isinstance(i, int) or isinstance(i, bool):
            if hasattr(i, "__index__"):
                i = i.__index__()
            else:
                raise TypeError(f"Dataset indices must be integers, not {type(i).__name__}")
        n = len(self.rows)
        if i < -n or i >= n:
            raise IndexError(f"Dataset index {i} out of range ({n} items)")
        return i % n

    def path(self, i, kind="capture"):
        """The absolute path of item i's file: kind "capture" or "scene"."""
        return _os.path.join(self.directory, self.rows[self._index(i)]["files"][kind])

    def capture(self, i):
        """Item i's capture as an nlos.Capture (H shared with numpy, no copy)."""
        from ._nlos import read_capture
        return read_capture(self.path(i))

    def __getitem__(self, i):
        """Item i as a dict (see the class docstring), or transform(that dict)."""
        i = self._index(i)
        row = self.rows[i]
        cap = self.capture(i)
        item = {
            "item": row["item"],
            "seed": None if row.get("seed") is None else str(row["seed"]),
            "family": row.get("family"),
            "H": cap.H,
            "t": cap.t,
            "params": _json.dumps(row.get("params", {}), sort_keys=True),
            "capture": self.path(i, "capture"),
            "scene": self.path(i, "scene") if "scene" in row["files"] else None,
        }
        gt = cap.ground_truth or {}
        for k in ("depth", "normals", "albedo"):
            item[k] = gt.get(k)
        return self.transform(item) if self.transform is not None else item

    def __iter__(self):
        """The items in manifest order."""
        for i in range(len(self.rows)):
            yield self[i]

    def __repr__(self):
        return f"<nlos.Dataset {self.directory}: {len(self.rows)} items>"
