"""Kernels forked from a server (intent.report.kernels): the command that reaches the server,
what a forked kernel is (its parent, working directory, arguments, environment), the
requests it refuses (then the usual kernel runs), signals relayed, a killed launcher taking its
kernel along, and the server's count of what it did."""
from __future__ import annotations

import asyncio
import os
import subprocess
import sys
import time

import pytest

from intent.report import kernels

# the server imports only this: each forked kernel then imports ipykernel itself (the tests
# check the mechanism, not the time it saves)
SMALL_PRELOAD = ("json",)
KERNEL_CMD = [sys.executable, "-Xfrozen_modules=off", "-m", "ipykernel_launcher", "-f",
              "{connection_file}"]


def test_the_launcher_command_wraps_only_an_ipykernel_with_a_server(tmp_path, monkeypatch):
    monkeypatch.delenv(kernels.ENV_KERNEL_SERVER, raising=False)
    sock = tmp_path / "server"
    sock.write_text("")
    cmd = [sys.executable, "-Xfrozen_modules=off", "-m", "ipykernel_launcher", "-f", "c.json"]
    assert kernels.interpreter_flags(cmd) == ["-Xfrozen_modules=off"]
    assert kernels.launcher_command(cmd, str(sock)) == [
        sys.executable, "-I", "-S", str(kernels.LAUNCHER), str(sock), "-Xfrozen_modules=off",
        "-m", "ipykernel_launcher", "-f", "c.json"]
    # no server, a server that is gone, another kind of kernel: the command as it was
    assert kernels.launcher_command(cmd, None) == cmd
    assert kernels.launcher_command(cmd, str(tmp_path / "gone")) == cmd
    other = ["R", "--slave", "-e", "IRkernel::main()", "--args", "c.json"]
    assert kernels.interpreter_flags(other) is None
    assert kernels.launcher_command(other, str(sock)) == other


def test_a_request_is_refused_for_another_environment_flags_or_threads():
    env = {"PATH": "/bin", "OMP_NUM_THREADS": "1"}
    key = kernels.kernel_environment_key(env)
    ok = {"flags": [], "env": {**env, "JPY_PARENT_PID": "7", kernels.ENV_KERNEL_SERVER: "/s"}}
    assert kernels._refusal(ok, key, [], []) is None
    assert "OMP_NUM_THREADS" in kernels._refusal(
        {**ok, "env": {**env, "OMP_NUM_THREADS": "2"}}, key, [], [])
    assert "MPLBACKEND" in kernels._refusal(
        {**ok, "env": {**env, "MPLBACKEND": "Agg"}}, key, [], [])
    assert "flags" in kernels._refusal({**ok, "flags": ["-X", "dev"]}, key, [], [])
    assert "threads" in kernels._refusal(ok, key, [], ["worker-1"])
    # a variable the server's imports set (sklearn: KMP_INIT_AT_FORK=FALSE): the request may
    # have it with that value (its process imported sklearn too) or not at all
    added = {"KMP_INIT_AT_FORK": "FALSE"}
    with_it = {**ok, "env": {**ok["env"], "KMP_INIT_AT_FORK": "FALSE"}}
    assert kernels._refusal(with_it, key, [], [], added) is None
    assert kernels._refusal(ok, key, [], [], added) is None
    assert "KMP_INIT_AT_FORK" in kernels._refusal(
        {**ok, "env": {**ok["env"], "KMP_INIT_AT_FORK": "TRUE"}}, key, [], [], added)
    assert "KMP_INIT_AT_FORK" in kernels._refusal(with_it, key, [], [])   # not set by imports


@pytest.fixture
def server(tmp_path, monkeypatch):
    """Start a server in the test itself (``server()``): pytest's own variables differ
    between a fixture's setup and the test's call, and a server forks only for its own
    environment."""
    started = []

    def start():
        monkeypatch.setenv("INTENT_TEST_MARK", "set before the server")
        srv = kernels.start_kernel_server(KERNEL_CMD, cwd=tmp_path, preload=SMALL_PRELOAD)
        assert srv is not None
        monkeypatch.setenv(kernels.ENV_KERNEL_SERVER, srv.path)
        started.append(srv)
        return srv

    yield start
    for srv in started:
        srv.stop()


async def _kernel(cwd):
    km = kernels.ForkedKernelManager(kernel_name="python3")
    await km.start_kernel(cwd=str(cwd), extra_arguments=["--IPKernelApp.log_level=CRITICAL"])
    kc = km.client()
    kc.start_channels()
    await kc.wait_for_ready(timeout=60)
    return km, kc


async def _run(kc, code: str, timeout: float = 30) -> tuple[str, str]:
    """Execute ``code``; its stdout and the reply's status."""
    msg_id = kc.execute(code)
    out = []
    while True:
        msg = await kc.get_iopub_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "stream":
            out.append(msg["content"]["text"])
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            break
    reply = await kc.get_shell_msg(timeout=timeout)
    return "".join(out).strip(), reply["content"]["status"]


def _run_in_a_kernel(cwd, code: str) -> tuple[str, str]:
    """Start a kernel through the run's kernel manager, execute ``code``, shut it down: its
    stdout and the reply's status."""
    async def go():
        km, kc = await _kernel(cwd)
        try:
            return await _run(kc, code)
        finally:
            kc.stop_channels()
            await km.shutdown_kernel()

    return asyncio.run(go())


def _gone(pid: int, within_s: float = 10.0) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < within_s:
        if not os.path.exists(f"/proc/{pid}"):
            return True
        time.sleep(0.05)
    return False


def test_a_forked_kernel_is_the_kernel_asked_for(server, tmp_path):
    server = server()

    async def go():
        km, kc = await _kernel(tmp_path)
        try:
            out, status = await _run(kc, "import os, sys, json\nprint(json.dumps([os.getppid(), "
                                         "os.getpid(), os.getcwd(), sys.argv[0], sys.argv[1:3], "
                                         "os.environ.get('INTENT_TEST_MARK'), "
                                         "'JPY_PARENT_PID' in os.environ]))")
            assert status == "ok"
            import json

            ppid, pid, cwd, argv0, args, mark, jpy = json.loads(out)
            assert ppid == server.process.pid             # forked by the server
            assert cwd == str(tmp_path)
            assert argv0.endswith("ipykernel_launcher.py") and args[0] == "-f"
            assert mark == "set before the server" and jpy
            # the manager's interrupt (SIGINT to the launcher) reaches the kernel
            kc.execute("import time; time.sleep(60)")
            await asyncio.sleep(1.0)
            await km.interrupt_kernel()
            reply = await kc.get_shell_msg(timeout=20)
            assert reply["content"]["status"] == "error"
            assert reply["content"]["ename"] == "KeyboardInterrupt"
        finally:
            kc.stop_channels()
            await km.shutdown_kernel()
        assert not await km.is_alive()
        return pid

    pid = asyncio.run(go())
    assert _gone(pid)
    summary = server.stop()
    assert summary["forked"] == 1 and summary["refused"] == 0 and summary["exit"] == 0
    assert summary["server_cpu_seconds"] is not None


def test_a_killed_launcher_takes_its_kernel_along(server, tmp_path):
    server = server()

    async def go():
        km, kc = await _kernel(tmp_path)
        out, _ = await _run(kc, "import os; print(os.getpid())")
        kc.stop_channels()
        await km.shutdown_kernel(now=True)      # SIGKILL to the launcher: nothing relayed
        return int(out)

    assert _gone(asyncio.run(go()))
    # the server forgot the closed connection, then reaped the kernel: it serves on, and ends
    # cleanly (unregistering the connection twice would have ended it with an error)
    summary = server.stop()
    assert summary["forked"] == 1 and summary["exit"] == 0


def test_a_preload_that_fails_is_named_and_the_server_forks_on(tmp_path, monkeypatch):
    srv = kernels.start_kernel_server(KERNEL_CMD, cwd=tmp_path,
                                      preload=("json", "intent_no_such_module"))
    assert srv is not None
    monkeypatch.setenv(kernels.ENV_KERNEL_SERVER, srv.path)
    try:
        out, status = _run_in_a_kernel(tmp_path, "import os; print(os.getppid())")
    finally:
        summary = srv.stop()
    assert status == "ok" and int(out) == srv.process.pid
    assert summary["forked"] == 1 and summary["exit"] == 0
    assert len(summary["preload_failed"]) == 1
    assert summary["preload_failed"][0].startswith("intent_no_such_module (ModuleNotFoundError")


def test_another_environment_gets_the_usual_kernel(server, tmp_path, monkeypatch):
    server = server()
    monkeypatch.setenv("INTENT_TEST_MARK", "changed after the server started")

    out, _ = _run_in_a_kernel(tmp_path, "import os; print(os.getppid(), os.environ["
                                        "'INTENT_TEST_MARK'])")
    assert out == f"{os.getpid()} changed after the server started"   # this process's child
    summary = server.stop()
    assert summary["forked"] == 0 and summary["refused"] == 1
    assert "INTENT_TEST_MARK" in summary["refusals"][0]


def test_without_a_server_the_launcher_is_the_usual_command(tmp_path):
    gone = tmp_path / "no-server"
    res = subprocess.run([sys.executable, "-I", "-S", str(kernels.LAUNCHER), str(gone), "-c",
                          "print('the usual command ran')"], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0 and res.stdout.strip() == "the usual command ran"
    assert f"no kernel server at {gone}" in res.stderr


def test_what_the_preload_sets_in_the_environment_reaches_the_kernel(tmp_path, monkeypatch):
    """torch._dynamo sets TORCHINDUCTOR_CACHE_DIR at import: the server compares a request
    with the environment it started with, and its forked kernel has what the imports set, as
    a kernel that imported them itself would."""
    (tmp_path / "intent_test_sets_env.py").write_text(
        "import os\nos.environ.setdefault('INTENT_TEST_SET_BY_IMPORT', 'set at import')\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    monkeypatch.delenv("INTENT_TEST_SET_BY_IMPORT", raising=False)
    srv = kernels.start_kernel_server(KERNEL_CMD, cwd=tmp_path,
                                      preload=("json", "intent_test_sets_env"))
    assert srv is not None
    monkeypatch.setenv(kernels.ENV_KERNEL_SERVER, srv.path)
    try:
        out, status = _run_in_a_kernel(tmp_path, "import os, sys; print(os.getppid(), "
                                                 "'intent_test_sets_env' in sys.modules, "
                                                 "os.environ.get('INTENT_TEST_SET_BY_IMPORT'))")
    finally:
        summary = srv.stop()
    assert status == "ok" and out == f"{srv.process.pid} True set at import"
    assert summary["forked"] == 1 and summary["refused"] == 0
