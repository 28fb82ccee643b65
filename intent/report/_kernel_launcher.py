"""A notebook kernel's process when a kernel server runs (:mod:`intent.report.kernels`).

Run as ``python -I -S _kernel_launcher.py SOCKET <the usual kernel command without its
interpreter>`` (standard library only: it starts in milliseconds, not in the seconds a kernel
needs to import ipykernel, numpy, pandas, torch, scikit-learn, matplotlib and intent). It hands
its arguments, environment, working directory and standard streams to the server, which forks a
kernel that has those modules loaded; it then stays the process the kernel manager knows:
the signals it gets go to the kernel, it ends with the kernel's exit status, and if it is
killed the server kills the kernel. Where the server is not there or refuses the request
(another environment, other interpreter flags), it becomes the usual kernel (``exec``)."""
import json
import os
import signal
import socket
import struct
import sys

#: the signals relayed to the kernel (a kernel manager interrupts with SIGINT, ends with SIGTERM)
RELAYED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1,
           signal.SIGUSR2)


def _usual(command: list[str], why: str | None = None):
    """Become the usual kernel: ``python <command>`` (the kernel spec's own)."""
    if why:
        sys.stderr.write(f"intent kernel launcher: {why}; starting the usual kernel\n")
        sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, *command])


def _request(server: str, command: list[str]) -> tuple[socket.socket, dict]:
    """Send the request (length-prefixed JSON, the standard streams as file descriptors);
    return the connection and the server's first answer."""
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    conn.connect(server)
    i = command.index("ipykernel_launcher")
    body = json.dumps({"flags": command[:i - 1], "argv": command[i + 1:],
                       "env": dict(os.environ), "cwd": os.getcwd()}).encode()
    socket.send_fds(conn, [struct.pack("!Q", len(body)) + body], [0, 1, 2])
    return conn, json.loads(_line(conn))


def _line(conn: socket.socket) -> bytes:
    """One newline-terminated answer of the server (b"" if it closed the connection)."""
    out = b""
    while not out.endswith(b"\n"):
        chunk = conn.recv(1)
        if not chunk:
            return out
        out += chunk
    return out


def main(argv: list[str]) -> int:
    server, command = argv[0], argv[1:]
    try:
        conn, answer = _request(server, command)
    except (OSError, ValueError) as e:
        _usual(command, f"no kernel server at {server} ({type(e).__name__}: {e})")
    if "pid" not in answer:
        _usual(command, f"the kernel server refused: {answer.get('refused', answer)}")
    pid = int(answer["pid"])

    def relay(signum, _frame):
        try:
            os.kill(pid, signum)
        except ProcessLookupError:
            pass

    for s in RELAYED:
        signal.signal(s, relay)
    line = _line(conn)
    if not line:            # the server ended before the kernel: do not leave it running
        relay(signal.SIGKILL, None)
        return 1
    code = int(json.loads(line)["exit"])
    return 128 - code if code < 0 else code     # killed by signal N: 128 + N, as a shell says


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
