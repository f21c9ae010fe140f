"""The Python module loads what the work needs (core/plugin.h): import, render, read and reconstruct
map neither OpenImageIO nor MPI into the process; writing views opens the image plugin
(nlos-image.so) and then OpenImageIO."""
import os
import subprocess
import sys

SCRIPT = """
import sys
import nlos

def mapped():
    with open("/proc/self/maps") as f:
        maps = f.read()
    return [name for name in ("libOpenImageIO", "libmpi", "nlos-image.so", "nlos-mpi.so") if name in maps]

cap = nlos.read_capture(sys.argv[1])
vol = nlos.recon(cap, "lct", quiet=True)
print("before", mapped())
vol.write_views(sys.argv[2])
print("after", mapped())
"""


def test_only_image_writing_loads_openimageio(small_capture_file, tmp_path):
    p = subprocess.run([sys.executable, "-c", SCRIPT, str(small_capture_file), str(tmp_path / "v")],
                       capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    lines = dict(line.split(" ", 1) for line in p.stdout.splitlines())
    assert lines["before"] == "[]"
    assert "libOpenImageIO" in lines["after"] and "nlos-image.so" in lines["after"]
    assert "libmpi" not in lines["after"]
    assert (tmp_path / "v_front.png").exists()
