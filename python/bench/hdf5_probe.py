#!/usr/bin/env python3
"""What the HDF5 probe costs a reader: the kept helper (nlos-h5probe) against a fork per file.

Every HDF5 file the library reads is first opened by the probe (core/hdf5_probe_process.cpp). This measures,
on copies of one capture (the stock letter 4 by default: 64 x 64 confocal, 512 bins, 8 MiB of H),
each copy a new file so that none is remembered as probed:
  read      nlos.read_capture() in a Python process that imported nlos (and numpy), median over
            `files` reads, with the helper and with NLOS_H5PROBE=fork, each side in its own process;
  probe     one request to nlos-h5probe and its answer, over its socket (the walk of the file);
  start     starting nlos-h5probe and its first answer;
  cli       the wall time of `nlos recon COPY --method rsd` with the helper and with the fork,
            alternating.

    PYTHONPATH=build/python python3 python/bench/hdf5_probe.py [--nlos build/nlos] [--files 20] [--runs 9]
"""
import argparse
import os
import shutil
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))

READER = """
import sys, time, nlos
times = []
for p in sys.argv[1:]:
    t0 = time.perf_counter()
    nlos.read_capture(p)
    times.append(time.perf_counter() - t0)
print(" ".join(repr(t) for t in times))
"""


def copies(src, folder, tag, n):
    """n new copies of src, left to settle for a second (the probe remembers only settled files, and
    a copy must be new to it: each copy is a new inode)."""
    out = []
    for i in range(n):
        p = os.path.join(folder, f"{tag}{i}.h5")
        shutil.copy(src, p)
        out.append(p)
    time.sleep(1.1)
    return out


def ms(xs):
    return f"{1e3 * statistics.median(xs):7.2f} ms (min {1e3 * min(xs):.2f}, max {1e3 * max(xs):.2f})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nlos", default=None, help="the nlos executable (default: beside the imported module)")
    ap.add_argument("--files", type=int, default=20)
    ap.add_argument("--runs", type=int, default=9, help="CLI runs of each kind")
    ap.add_argument("--config", default=os.path.join(SOURCE, "scenes", "stock", "letter4.json"))
    a = ap.parse_args()
    import nlos
    exe = a.nlos or os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(nlos.__file__)))),
                                 "nlos")
    helper = os.path.join(os.path.dirname(os.path.abspath(exe)), "nlos-h5probe")
    work = tempfile.mkdtemp(prefix="nlos-probe-bench-")
    cap = os.path.join(work, "capture.h5")
    nlos.render(a.config, output=cap)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    env.pop("NLOS_H5PROBE", None)
    fork_env = dict(env, NLOS_H5PROBE="fork")
    print(f"capture {os.path.getsize(cap) / 2**20:.1f} MiB, {a.files} files, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}")

    for name, e in (("helper", env), ("fork", fork_env)):
        files = copies(cap, work, name, a.files)
        out = subprocess.run([sys.executable, "-c", READER] + files, env=e, check=True, capture_output=True,
                             text=True).stdout
        print(f"read_capture, {name:6s} {ms([float(x) for x in out.split()])}")
        for f in files:
            os.remove(f)

    files = copies(cap, work, "probe", a.files)
    starts, probes = [], []
    for k in range(3):
        t0 = time.perf_counter()
        s, theirs = socket.socketpair()
        p = subprocess.Popen([helper], stdin=theirs.fileno(), stdout=theirs.fileno())
        theirs.close()
        for i, f in enumerate(files):
            b = f.encode()
            t1 = time.perf_counter()
            s.sendall(struct.pack("=I", len(b)) + b)
            if s.recv(1) != b"k":
                raise SystemExit(f"nlos-h5probe did not answer 'k' for {f}")
            now = time.perf_counter()
            if i == 0:
                starts.append(now - t0)
            else:
                probes.append(now - t1)
        s.close()
        p.wait()
    print(f"nlos-h5probe start and first answer {ms(starts)}")
    print(f"nlos-h5probe one probe              {ms(probes)}")

    cli = {"helper": [], "fork": []}
    for i in range(a.runs):
        for name in (("helper", "fork") if i % 2 == 0 else ("fork", "helper")):
            f = copies(cap, work, f"cli{name}{i}_", 1)[0]
            t0 = time.perf_counter()
            subprocess.run([exe, "recon", f, "--method", "rsd", "-o", os.path.join(work, "v.h5"), "--quiet"],
                           env=env if name == "helper" else fork_env, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            cli[name].append(time.perf_counter() - t0)
            os.remove(f)
    for name, v in cli.items():
        print(f"nlos recon --method rsd, {name:6s} {ms(v)}")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
