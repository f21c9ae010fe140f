"""The GIL is released while rendering and reconstructing; Ctrl-C interrupts; progress is reported."""
import os
import signal
import threading
import time

import pytest

import nlos
from conftest import SMALL_CONFIG


def _config(grid=16, spp=64, bins=200, **render):
    # Monte Carlo for every order, so that the time is set by the paths (the default estimator
    # integrates this patch's third bounce, in a time set by the tolerance).
    return dict(SMALL_CONFIG, scan={"type": "confocal", "sensor_grid": [grid, grid]},
                time={"bins": bins, "bin_width_ps": 32},
                render=dict(SMALL_CONFIG["render"], samples_per_point=spp, **dict(dict(estimator="monte-carlo"), **render)))


# About a second of tracing on the 2-core test machine (7-8 million paths a second).
SECOND_CONFIG = _config(spp=65536)
HALF_SECOND_CONFIG = _config(spp=32768)


def test_render_does_not_block_another_thread():
    done = threading.Event()
    result = {}

    def work():
        t0 = time.perf_counter()
        result["capture"] = nlos.render(SECOND_CONFIG)
        result["seconds"] = time.perf_counter() - t0
        done.set()

    th = threading.Thread(target=work)
    th.start()
    gaps, last = [], time.perf_counter()
    while not done.is_set():  # pure-Python work on this thread meanwhile
        time.sleep(0.002)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    th.join()
    # A render holding the GIL would stall this loop for the whole render.
    assert result["seconds"] > 0.2, "the render is too short to show anything"
    assert max(gaps) < 0.25 * result["seconds"]
    assert len(gaps) > 10


def test_two_renders_run_at_once():
    stamps = {0: [], 1: []}

    def work(k):
        nlos.render(HALF_SECOND_CONFIG, progress=lambda d, t, label: stamps[k].append(time.perf_counter()))

    ths = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for th in ths:
        th.start()
    for th in ths:
        th.join()
    a, b = stamps[0], stamps[1]
    assert len(a) > 2 and len(b) > 2
    # Run one after the other, all of one render's reports would precede the other's.
    assert a[0] < b[-1] and b[0] < a[-1]


def test_file_io_in_two_threads(small_capture, tmp_path):
    """Reads in one thread while another writes: with the probe's fork fallback, an HDF5 read first
    opens the file in a forked child (core/hdf5_probe_process.cpp), which stalls if another thread
    holds libhdf5's lock at the fork, and the read is refused as damaged after 10 s; the module
    serialises its HDF5 work."""
    big = nlos.render(_config(grid=64, spp=1, bins=400))  # 6.5 MB of H: each write is mostly HDF5 work
    small = str(tmp_path / "small.h5")
    small_capture.write(small)
    stop, errors, writes = threading.Event(), [], [0]

    def writer():
        while not stop.is_set():
            try:
                big.write(str(tmp_path / "big.h5"))
                writes[0] += 1
            except Exception as e:  # reported below
                errors.append(e)
                return

    th = threading.Thread(target=writer)
    th.start()
    t0 = time.perf_counter()
    try:
        for _ in range(4):
            assert nlos.read_capture(small).H.tobytes() == small_capture.H.tobytes()
    finally:
        stop.set()
        th.join()
    assert not errors
    assert writes[0] > 0
    assert time.perf_counter() - t0 < 5.0  # a stalled probe costs 10 s a read


class _CtrlCAfter:
    """Sends this process SIGINT (what Ctrl-C sends) `seconds` after entering. While inside, the
    signal raises KeyboardInterrupt as Python's default handler does; a signal arriving after the
    block (the call ended first) is only recorded in `late`, so that it cannot stop the test run."""

    def __init__(self, seconds):
        self.seconds, self.late, self.armed = seconds, False, False

    def _handler(self, signum, frame):
        if self.armed:
            raise KeyboardInterrupt
        self.late = True

    def __enter__(self):
        self.previous = signal.signal(signal.SIGINT, self._handler)
        self.armed = True
        self.timer = threading.Timer(self.seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
        self.t0 = time.perf_counter()
        self.timer.start()
        return self

    def __exit__(self, *exc):
        self.elapsed = time.perf_counter() - self.t0
        self.armed = False
        self.timer.cancel()
        self.timer.join()
        time.sleep(0.05)  # a signal sent just now is handled here, disarmed
        signal.signal(signal.SIGINT, self.previous)
        return False


def test_ctrl_c_interrupts_render_and_writes_nothing(tmp_path):
    out = tmp_path / "long.h5"
    cfg = _config(grid=32, spp=1 << 17)  # about 20 s of tracing
    with _CtrlCAfter(0.5) as c:
        with pytest.raises(KeyboardInterrupt):
            nlos.render(cfg, output=str(out))
    assert not c.late
    assert c.elapsed < 3.0, f"the render went on for {c.elapsed - 0.5:.1f} s after Ctrl-C"
    assert os.listdir(tmp_path) == []  # neither the file nor a temporary
    # The module is usable after the interrupt.
    assert nlos.render(SMALL_CONFIG).H.any()


def test_ctrl_c_interrupts_the_deterministic_third_bounce(tmp_path):
    out = tmp_path / "long.h5"
    cfg = _config(grid=32, estimator="deterministic", tolerance=1e-5)  # about 15 s
    with _CtrlCAfter(0.5) as c:
        with pytest.raises(KeyboardInterrupt):
            nlos.render(cfg, output=str(out))
    assert not c.late
    assert c.elapsed < 3.0, f"the render went on for {c.elapsed - 0.5:.1f} s after Ctrl-C"
    assert os.listdir(tmp_path) == []


def test_ctrl_c_interrupts_recon(tmp_path):
    cap = nlos.render(_config(grid=64, bins=400))
    with _CtrlCAfter(0.5) as c:
        with pytest.raises(KeyboardInterrupt):
            nlos.recon(cap, "bp", direct=True, output=str(tmp_path / "v.h5"))  # about 10 s
    assert not c.late
    assert c.elapsed < 3.0, f"the reconstruction went on for {c.elapsed - 0.5:.1f} s after Ctrl-C"
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("method", ["lct", "fk", "pf-lct"])
def test_ctrl_c_interrupts_the_light_cone_methods(tmp_path, method):
    """LCT, f-k and pf-lct stop between their steps (resampling, each FFT, the filter, Stolt): a
    128 x 128 x 1024 capture takes them 5-35 s on the 2-core test machine, one step at most ~3 s."""
    cap = nlos.render(_config(grid=128, bins=1024, spp=1))
    with _CtrlCAfter(0.5) as c:
        with pytest.raises(KeyboardInterrupt):
            nlos.recon(cap, method, output=str(tmp_path / "v.h5"), png=str(tmp_path / "v"))
    assert not c.late  # the interrupt came during the call
    assert c.elapsed < 4.0, f"{method} went on for {c.elapsed - 0.5:.1f} s after Ctrl-C"
    assert os.listdir(tmp_path) == []


def test_progress_exception_stops_the_call():
    calls = []

    def progress(done, total, label):
        calls.append(done)
        raise RuntimeError("stop here")

    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match="stop here"):
        nlos.render(_config(grid=32, spp=1 << 17), progress=progress)
    assert len(calls) == 1
    assert time.perf_counter() - t0 < 3.0


class FakeBar:
    """The part of tqdm's interface nlos uses."""

    def __init__(self):
        self.n, self.total, self.desc = 0, None, None

    def update(self, n):
        self.n += n

    def reset(self, total=None):
        self.n, self.total = 0, total

    def set_description(self, d):
        self.desc = d


def test_progress_bar_object():
    bar = FakeBar()
    cap = nlos.render(_config(spp=4096), progress=bar)
    assert bar.desc == "render"
    assert bar.total > 0 and bar.n == bar.total
    assert cap.H.any()


def test_reads_in_a_forked_process(small_capture, tmp_path):
    """Every HDF5 read is first probed by a helper process the reader keeps (core/hdf5_probe_process.cpp).
    A forked copy of the reader (os.fork, a DataLoader's workers) must not talk to its parent's
    helper: it starts its own, and both go on reading."""
    path = str(tmp_path / "c.h5")
    small_capture.write(path)
    assert nlos.read_capture(path).H.tobytes() == small_capture.H.tobytes()  # the parent's helper runs
    pid = os.fork()
    if pid == 0:  # the child: exit 0 if both reads give the capture back
        ok = False
        try:
            ok = all(nlos.read_capture(path).H.tobytes() == small_capture.H.tobytes() for _ in range(2))
        finally:
            os._exit(0 if ok else 1)
    deadline = time.monotonic() + 30
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:  # a child waiting on its parent's helper would hang here
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            pytest.fail("the forked reader hung")
        time.sleep(0.01)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
    assert nlos.read_capture(path).H.tobytes() == small_capture.H.tobytes()
