"""The crash-safe sequence store: half-written and corrupt files, SIGKILL at random moments."""
from __future__ import annotations

import os
import random
import selectors
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pandas as pd
import pytest

import intent
from intent.online import SequenceStore, StoreWarning
from intent.report.environment import SINGLE_THREADED_IMPORTS
from online.scenes import ROOT


def test_store_ignores_half_written_and_corrupt(tmp_path, tracks):
    data = intent.label_by_distance(intent.segment(tracks))
    store = SequenceStore(tmp_path)
    one = data.subset(data.sequences.sequence_id[:3])
    store.append(one.samples, one.sequences)
    store.append(one.samples, one.sequences)
    (store.dir / ".r-deadbeef.abc.tmp").write_bytes(b"INTENT-SEQ\n{\"id\": half")
    rec = sorted(store.dir.glob("r*.seq"))[1]
    blob = bytearray(rec.read_bytes())
    blob[-10] ^= 0xFF
    (store.dir / "r000000009-0123456789abcdef0123456789abcdef.seq").write_bytes(bytes(blob))
    with pytest.warns(StoreWarning) as w:
        loaded = SequenceStore(tmp_path).load()
    msgs = " ".join(str(x.message) for x in w)
    assert "half-written" in msgs and "corrupt" in msgs
    assert len(loaded.sequences) == 6 and loaded.sequences.sequence_id.is_unique
    assert len(loaded.samples) == 2 * len(one.samples)


ZYGOTE = textwrap.dedent("""
    # Imports once, then forks one writer process per run (a fresh interpreter per run costs
    # ~4 s of imports). A fork is safe only from a process with one thread: pandas loads
    # pyarrow, whose allocator starts a background thread unless told not to (the test's
    # environment tells it), so the zygote first says how many threads it has. Each writer
    # appends records forever, printing the id of every record whose append() returned; the
    # test SIGKILLs it at a random moment.
    import os, sys, numpy as np, pandas as pd
    from intent.online import SequenceStore
    root = sys.argv[1]
    print(f"threads {len(os.listdir('/proc/self/task'))}", flush=True)
    for line in sys.stdin:
        run = int(line)
        pid = os.fork()
        if pid == 0:
            store = SequenceStore(root)
            for j in range(100000):
                n = 50 + (j % 7) * 30
                s = pd.DataFrame({"sequence_id": 0, "track_id": f"{run}-{j}",
                                  "t": np.arange(n) / 10, "x": np.linspace(3, 1, n), "y": 0.0,
                                  "interacts": j % 2})
                q = pd.DataFrame({"sequence_id": [0], "track_id": [f"{run}-{j}"],
                                  "t_start": [0.0], "t_end": [(n - 1) / 10],
                                  "t_interaction": [np.nan], "label": [j % 2],
                                  "n_samples": [n]})
                store.append(s, q, {"run": run, "j": j})
                print(f"done {run}-{j}", flush=True)
        print(f"pid {pid}", flush=True)
        os.waitpid(pid, 0)
        print(f"reaped {run}", flush=True)
""")
#: the longest the test waits for one line of the writer's (seconds): a writer that says
#: nothing for this long fails the test, with what it said, rather than hanging the suite
LINE_WAIT_S = 120.0


class Lines:
    """The lines of a process's standard output, each read with a deadline."""

    def __init__(self, proc: subprocess.Popen):
        self.proc, self.buf, self.said = proc, b"", []
        self.sel = selectors.DefaultSelector()
        self.sel.register(proc.stdout, selectors.EVENT_READ)

    def next(self) -> str:
        deadline = time.monotonic() + LINE_WAIT_S
        while b"\n" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not self.sel.select(left):
                pytest.fail(f"the writer said nothing for {LINE_WAIT_S:.0f} s; its last lines: "
                            f"{self.said[-5:]}")
            chunk = os.read(self.proc.stdout.fileno(), 65536)
            if not chunk:
                pytest.fail(f"the writer process died; its last lines: {self.said[-5:]}")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        self.said.append(line.decode())
        return self.said[-1]


@pytest.mark.slow
def test_store_survives_sigkill_20_runs(tmp_path):
    """SIGKILL the writer at random moments in 20 runs; after each, check what survived."""
    script = tmp_path / "zygote.py"
    script.write_text(ZYGOTE)
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1", **SINGLE_THREADED_IMPORTS)
    zyg = subprocess.Popen([sys.executable, str(script), str(tmp_path / "store")],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, text=True)
    out = Lines(zyg)
    rng = random.Random(0)
    done: list[str] = []
    half = 0
    pid = None
    try:
        threads = out.next()
        if threads != "threads 1":
            pytest.fail(f"the writers' zygote has {threads.split()[-1]} threads after its "
                        f"imports: forking it could deadlock a writer (a library started a "
                        f"thread; {SINGLE_THREADED_IMPORTS} keeps pyarrow's allocator from "
                        f"starting one)")
        for run in range(20):
            zyg.stdin.write(f"{run}\n")
            zyg.stdin.flush()
            lines = []
            pid = None
            while pid is None or not lines:                   # forked, and one write done
                line = out.next()
                if line.startswith("pid "):
                    pid = int(line.split()[1])
                else:
                    assert not line.startswith("reaped"), "the writer ended by itself"
                    lines.append(line)
            time.sleep(rng.uniform(0.0, 0.3))
            os.kill(pid, signal.SIGKILL)
            while not (line := out.next()).startswith("reaped"):
                lines.append(line)
            pid = None                                      # reaped: its pid may be reused
            done += [x.split()[1] for x in lines if x.startswith("done ")]
            with warnings.catch_warnings(record=True) as w:
                warnings.simplefilter("always")
                t_load = time.perf_counter()
                data = SequenceStore(tmp_path / "store").load()
                t_load = time.perf_counter() - t_load
            half += sum("half-written" in str(x.message) for x in w)
            ids = data.sequences["track_id"].astype(str)
            assert ids.is_unique, "nothing duplicated"
            assert set(done) <= set(ids), "every completed write is there"
            # beyond those, at most the one write in flight per kill made it to disk
            assert len(set(ids) - set(done)) <= run + 1
            assert len(data.samples) == int(data.sequences["n_samples"].sum())
    finally:
        if pid is not None:             # a writer left running when the test failed
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        zyg.stdin.close()
        zyg.kill()
        zyg.wait()
    assert len(done) >= 20
    print(f"\nSIGKILL fault test: 20 kills, {len(done)} completed appends all present, "
          f"{len(data.sequences)} records in the store, {len(data.sequences) - len(done)} "
          f"extra (write completed but unreported at the kill), no duplicates; "
          f"{len(list((tmp_path / 'store' / 'sequences').glob('*.tmp')))} half-written temporary "
          f"files left by kills, each reported with a warning and never read "
          f"({half} warnings over the 20 loads); last load {t_load:.2f} s")
