"""Notebook kernels forked from a server that has their modules loaded.

A kernel started the usual way is a new interpreter that imports ipykernel, numpy, pandas,
torch, scikit-learn, matplotlib and intent: 4-7 CPU-seconds before its first cell does any
work, for each of a run's notebooks. :func:`start_kernel_server` starts one process that
imports :data:`KERNEL_PRELOAD` once, in the order a kernel does (ipykernel first, then what the
notebooks import). A run's kernel manager (:class:`ForkedKernelManager`) launches
``_kernel_launcher.py`` in place of ``ipykernel_launcher``: a standard-library process that
hands its arguments, environment, working directory and standard streams to the server, which
forks the kernel (the same program, ``ipykernel.kernelapp.launch_new_instance`` with the same
arguments) and tells the launcher its exit status; the launcher relays the manager's signals.

A forked kernel has the modules, not their results: nothing runs in the server but imports,
so each kernel starts from the state a fresh import leaves. The modules read their
environment at import (the pinned arithmetic, ``MPLBACKEND``, intent's cache and run
variables), so the server forks only for a request whose environment equals its own but for
Jupyter's per-kernel variables (``JPY_*``), and whose interpreter flags equal its own; for any
other request, or without a server, the launcher runs the usual kernel. The server refuses to
fork at all if its imports started threads other than the ones listed in :data:`FORK_SAFE_THREADS`.
"""
from __future__ import annotations

import os
import sys

if __name__ == "__main__" and sys.path and os.path.samefile(sys.path[0], os.path.dirname(__file__)):
    # the server's script: its folder (intent/report, whose modules are named index, runner,
    # schedule...) leaves sys.path before any import, as ipykernel_launcher removes its own
    del sys.path[0]

import importlib
import json
import selectors
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
from pathlib import Path

from jupyter_client.manager import AsyncKernelManager

#: the environment variable that names a run's kernel server (a Unix socket's path); set to
#: ``0`` before a run, it turns the server off (every kernel a new interpreter)
ENV_KERNEL_SERVER = "INTENT_KERNEL_SERVER"
#: what a notebook's kernel imports, in that order (ipykernel's own modules first, as a kernel
#: loads them before the notebook's first cell). ``torch._dynamo``: torch's optimizers import it
#: at their first construction (``torch._compile._disable_dynamo``), about 2 CPU-seconds in
#: every kernel that fits an LSTM
KERNEL_PRELOAD = ("ipykernel.kernelapp", "intent", "intent.study", "intent.study.plots",
                  "intent.evaluate", "intent.models", "intent.study.realdata",
                  "intent.study.deployment", "numpy", "pandas", "scipy.stats", "torch",
                  "torch._dynamo", "sklearn.linear_model", "sklearn.ensemble",
                  "matplotlib.pyplot", "seaborn")
#: modules the server must not have loaded: they act at import on the IPython shell, which
#: only the kernel has (the inline backend hooks the shows of figures into it)
KERNEL_ONLY = ("matplotlib_inline.backend_inline",)
#: threads that may run while the server forks: none (a fork copies a thread's locks, not the
#: thread, so a lock it held stays held in the kernel)
FORK_SAFE_THREADS: frozenset[str] = frozenset()
#: the environment that keeps the servers' imports single-threaded: pandas loads pyarrow,
#: whose allocator (jemalloc, prefixed ``je_arrow_``) starts a background purging thread
#: unless its options say no; a run sets it for its servers, kernels and workers
SINGLE_THREADED_IMPORTS = {"JE_ARROW_MALLOC_CONF": "background_thread:false"}
#: environment variables a kernel manager sets per kernel; no preloaded module reads them
PER_KERNEL_PREFIXES = ("JPY_",)
LAUNCHER = Path(__file__).with_name("_kernel_launcher.py")
_POLL_S = 0.2


def kernel_environment_key(env: dict) -> dict:
    """The part of an environment the preloaded modules may have read: all but
    :data:`PER_KERNEL_PREFIXES` and the server's own name."""
    return {k: v for k, v in env.items()
            if not k.startswith(PER_KERNEL_PREFIXES) and k != ENV_KERNEL_SERVER}


def interpreter_flags(kernel_cmd: list[str]) -> list[str] | None:
    """The interpreter flags of a kernel command ``python [flags] -m ipykernel_launcher ...``
    (``None``: not such a command)."""
    for i in range(1, len(kernel_cmd) - 1):
        if kernel_cmd[i] == "-m":
            return kernel_cmd[1:i] if kernel_cmd[i + 1] == "ipykernel_launcher" else None
    return None


def launcher_command(kernel_cmd: list[str], server: str | None = None) -> list[str]:
    """``kernel_cmd`` through the launcher of ``server`` (default: the run's,
    :data:`ENV_KERNEL_SERVER`); unchanged without a server or for another kind of kernel."""
    server = server or os.environ.get(ENV_KERNEL_SERVER)
    if not server or not os.path.exists(server) or interpreter_flags(kernel_cmd) is None:
        return list(kernel_cmd)
    return [kernel_cmd[0], "-I", "-S", str(LAUNCHER), server, *kernel_cmd[1:]]


class ForkedKernelManager(AsyncKernelManager):
    """nbclient's kernel manager, its kernel forked by the run's server when there is one
    (:func:`launcher_command`); otherwise exactly ``AsyncKernelManager``."""

    def format_kernel_cmd(self, extra_arguments=None):
        return launcher_command(super().format_kernel_cmd(extra_arguments))


class KernelServer:
    """A running server (:func:`start_kernel_server`): ``path`` its socket; :meth:`stop`."""

    def __init__(self, process: subprocess.Popen, path: str, tmp: str):
        self.process, self.path, self._tmp = process, path, tmp
        self._summary: dict | None = None

    def stop(self, timeout_s: float = 10.0) -> dict:
        """End the server (a kernel still running is killed) and return what it did:
        ``forked`` kernels, ``refused`` requests and why (``refusals``), the preload modules
        that did not import (``preload_failed``: each kernel imports them itself), its own
        ``server_cpu_seconds`` (its imports, mostly) and ``exit`` status. Once: a second call
        returns the same."""
        if self._summary is not None:
            return self._summary
        summary: dict = {}
        try:
            out, _ = self.process.communicate(b"", timeout=timeout_s)
            summary = json.loads(out.decode().strip().splitlines()[-1]) if out.strip() else {}
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        except (OSError, ValueError):
            pass
        shutil.rmtree(self._tmp, ignore_errors=True)
        self._summary = {"forked": 0, "refused": 0, "refusals": [], "preload_failed": [],
                         "server_cpu_seconds": None,
                         **summary, "exit": self.process.poll()}
        return self._summary


def start_kernel_server(kernel_cmd: list[str] | None = None, cwd: Path | str | None = None,
                        preload: tuple[str, ...] = KERNEL_PRELOAD) -> KernelServer | None:
    """Start a kernel server with this process's environment (set the run's first), the
    interpreter and flags of ``kernel_cmd`` (default: the ``python3`` kernel spec's) and
    ``cwd`` (the kernels' working directory: the server's own does not reach ``sys.path``).
    Returns at once: the server imports while the run prepares, and launchers that connect
    meanwhile wait for it. ``None`` if the kernel spec is not an ipykernel."""
    if kernel_cmd is None:
        from jupyter_client.kernelspec import KernelSpecManager

        kernel_cmd = list(KernelSpecManager().get_kernel_spec("python3").argv)
    flags = interpreter_flags(kernel_cmd)
    if flags is None:
        return None
    python = sys.executable if kernel_cmd[0].startswith("python") else kernel_cmd[0]
    tmp = tempfile.mkdtemp(prefix="intent-kernels-")   # short: a socket path has 107 bytes
    path = os.path.join(tmp, "server")
    process = subprocess.Popen(
        # run as a script, not ``-m intent.report.kernels``: the kernels then have intent's
        # modules, not the runner's (``intent.report`` loads papermill and nbconvert)
        [python, *flags, str(Path(__file__).resolve()), path, json.dumps(flags),
         ",".join(preload)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, cwd=str(cwd or os.getcwd()),
        # os.environ as a kernel manager passes it (the process's C environment may hold
        # more: readline and curses set LINES and COLUMNS behind Python's back)
        env=dict(os.environ), start_new_session=True)
    # the socket exists before the server imports: wait only for that (milliseconds)
    while not os.path.exists(path) and process.poll() is None:
        time.sleep(0.005)
    if process.poll() is not None:
        shutil.rmtree(tmp, ignore_errors=True)
        return None
    return KernelServer(process, path, tmp)


# -- the server's process -------------------------------------------------------------------

def _read_request(conn: socket.socket) -> tuple[dict, list[int]]:
    data, fds, _flags, _addr = socket.recv_fds(conn, 1 << 16, 3)
    if len(data) < 8:
        raise ValueError("short request")
    size = struct.unpack("!Q", data[:8])[0]
    body = data[8:]
    while len(body) < size:
        chunk = conn.recv(size - len(body))
        if not chunk:
            raise ValueError("truncated request")
        body += chunk
    return json.loads(body), fds


def _threads() -> list[str]:
    """The names of this process's threads but the main one (from /proc)."""
    names = []
    for tid in os.listdir("/proc/self/task"):
        if int(tid) != os.getpid():
            names.append(Path(f"/proc/self/task/{tid}/comm").read_text().strip())
    return names


def _refusal(request: dict, env_key: dict, flags: list[str], unsafe: list[str],
             added: dict | None = None) -> str | None:
    """Why the server does not fork for ``request`` (``None``: it does). ``env_key``: the
    environment the server started with; a variable its imports ``added`` (a module's
    ``os.environ.setdefault``) may be in the request with that value (the launcher's process
    imported the same module) or absent: the forked kernel gets it either way."""
    if unsafe:
        return f"its imports started threads that a fork would lose: {', '.join(unsafe)}"
    if request.get("flags") != flags:
        return f"interpreter flags {request.get('flags')} differ from the server's {flags}"
    theirs = kernel_environment_key(request.get("env", {}))
    same_after_import = {k for k, v in (added or {}).items()
                         if theirs.get(k) in (None, v) and env_key.get(k) is None}
    differ = sorted(k for k in set(theirs) | set(env_key)
                    if theirs.get(k) != env_key.get(k) and k not in same_after_import)
    if differ:
        return "the environment differs from the server's in " + ", ".join(
            f"{k} (the kernel's {theirs.get(k)!r}, the server's {env_key.get(k)!r})"
            for k in differ[:6])
    return None


def _kernel(request: dict, fds: list[int], added: dict | None = None) -> None:
    """The forked child: become the kernel the request asks for (its environment, and what
    the server's imports ``added`` to the environment); never returns."""
    code = 1
    try:
        for target, fd in enumerate(fds[:3]):
            os.dup2(fd, target)
        for fd in fds:
            os.close(fd)
        os.environ.clear()
        os.environ.update(request["env"])
        os.environ.update(added or {})
        os.chdir(request["cwd"])
        import ipykernel_launcher
        from ipykernel import kernelapp

        sys.argv = [ipykernel_launcher.__file__, *request["argv"]]
        try:
            kernelapp.launch_new_instance(argv=request["argv"])
            code = 0
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        import atexit

        atexit._run_exitfuncs()
    except BaseException:
        import traceback

        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:
                pass
        os._exit(code)


def serve(path: str, flags: list[str], preload: tuple[str, ...]) -> None:
    """The server's loop: bind ``path``, import ``preload``, then fork a kernel per accepted
    request, tell each launcher its kernel's pid and, later, its exit status; a launcher that
    goes away takes its kernel with it; the end of standard input ends the server."""
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path)
    listener.listen(64)
    started_with = dict(os.environ)     # what a kernel asks for is compared with this
    failed = []
    for name in preload:
        try:
            importlib.import_module(name)
        except Exception as e:      # the kernel imports it again itself (and fails there)
            failed.append(f"{name} ({type(e).__name__}: {e})")
            sys.stderr.write(f"intent kernel server: could not preload {name}: {e}\n")
    unsafe = [t for t in _threads() if t not in FORK_SAFE_THREADS]
    unsafe += [f"{m} (loaded without a shell)" for m in KERNEL_ONLY if m in sys.modules]
    env_key = kernel_environment_key(started_with)
    # what the imports set in the environment (torch._dynamo: TORCHINDUCTOR_CACHE_DIR): a
    # kernel that imported them itself would have it, so a forked one gets it too
    added = {k: v for k, v in os.environ.items() if started_with.get(k) != v}
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ, "accept")
    sel.register(sys.stdin.fileno(), selectors.EVENT_READ, "stdin")
    kernels: dict[int, socket.socket] = {}
    done = {"forked": 0, "refused": 0, "refusals": [], "preload_failed": failed}
    while True:
        for key, _ in sel.select(_POLL_S):
            if key.data == "accept":
                conn, _ = listener.accept()
                try:
                    request, fds = _read_request(conn)
                except (OSError, ValueError) as e:
                    conn.close()
                    sys.stderr.write(f"intent kernel server: a bad request ({e})\n")
                    continue
                why = _refusal(request, env_key, flags, unsafe, added)
                if why:
                    done["refused"] += 1
                    if why not in done["refusals"]:
                        done["refusals"].append(why)
                    for fd in fds:
                        os.close(fd)
                    conn.sendall(json.dumps({"refused": why}).encode() + b"\n")
                    conn.close()
                    continue
                pid = os.fork()
                if pid == 0:
                    sel.close()
                    listener.close()
                    for c in (*kernels.values(), conn):
                        c.close()
                    _kernel(request, fds, added)
                for fd in fds:
                    os.close(fd)
                kernels[pid] = conn
                done["forked"] += 1
                conn.sendall(json.dumps({"pid": pid}).encode() + b"\n")
                sel.register(conn, selectors.EVENT_READ, pid)
            elif key.data == "stdin":
                if not os.read(key.fd, 4096):
                    for pid in kernels:
                        _kill(pid)
                    print(json.dumps({**done, "server_cpu_seconds":
                                      round(time.process_time(), 1)}), flush=True)
                    return
            else:               # a launcher went away (it only ever reads): its kernel too
                if not key.fileobj.recv(1):
                    _kill(key.data)
                    sel.unregister(key.fileobj)     # closed: the selector would return it
                    #                                 on every pass until the kernel is reaped
        _reap(kernels, sel)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _reap(kernels: dict, sel: selectors.BaseSelector) -> None:
    """Tell the launcher of every kernel that ended its exit status."""
    while kernels:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        conn = kernels.pop(pid, None)
        if conn is None:
            continue
        try:
            sel.unregister(conn)
        except KeyError:        # its launcher went away first (unregistered then)
            pass
        try:
            conn.sendall(json.dumps({"exit": os.waitstatus_to_exitcode(status)}).encode()
                         + b"\n")
        except OSError:
            pass
        conn.close()


if __name__ == "__main__":
    serve(sys.argv[1], json.loads(sys.argv[2]),
          tuple(n for n in sys.argv[3].split(",") if n))


def run_environment(out_dir: Path, run_id: str, quick: bool, sequential: bool,
                    max_parallel: int | None) -> tuple[dict, dict]:
    """``(the environment a report run's kernels inherit, the run's plan)``: the pinned
    arithmetic, where the notebooks write (``out_dir``), the cores as slots shared by the
    kernels and their workers, how many notebooks and fit workers run at once."""
    from .. import arithmetic, cores
    from ..config import CACHE_DIR, ENV_HEADLESS, ENV_OUT, ENV_RUN_ID
    from ..cores import ENV_N_JOBS, default_n_jobs

    # set for the run only (restored afterwards), the pinned arithmetic first: every kernel
    # and worker computes alike
    kernel_env = {**{k: v for k, v in arithmetic.pinned_environment().items()
                     if k in arithmetic.PINNED_VARIABLES},
                  **SINGLE_THREADED_IMPORTS,
                  ENV_OUT: str(out_dir.resolve()), ENV_RUN_ID: run_id, ENV_HEADLESS: "1",
                  "TQDM_DISABLE": "1",  # no progress bars in executed notebooks
                  # inline figures (MPLBACKEND=Agg would silently drop them)
                  "MPLBACKEND": "module://matplotlib_inline.backend_inline",
                  "PYTHONWARNINGS": os.environ.get("PYTHONWARNINGS",
                                                   "ignore::DeprecationWarning")}
    # the machine's cores as slots shared by the kernels and their workers (intent.cores)
    n_slots = default_n_jobs()
    kernel_env[cores.ENV_SLOTS] = str(cores.create_slots(CACHE_DIR / "slots" / run_id, n_slots))
    if quick and not sequential and not os.environ.get(ENV_N_JOBS):
        # quick mode: a fit takes a second or two and a pool of fit workers about as long to
        # start (each imports torch and scikit-learn): every notebook fits in its own kernel,
        # and the notebooks side by side keep the cores busy (the same numbers: every fit is
        # seeded and single-threaded wherever it runs)
        kernel_env[ENV_N_JOBS] = "1"
    plan = {"mode": "sequential" if sequential else "scheduled", "slots": n_slots,
            "max_parallel": 1 if sequential else int(max_parallel or n_slots),
            "fit_jobs_per_notebook": int(kernel_env.get(ENV_N_JOBS) or n_slots)}
    return kernel_env, plan
