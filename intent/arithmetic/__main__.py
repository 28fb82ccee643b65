"""``python -m intent.arithmetic``: the pinned arithmetic's status, its variables, or a command
run under them (see :mod:`intent.arithmetic`)::

    python -m intent.arithmetic                    # what is pinned, what is in effect here
    python -m intent.arithmetic --env              # the pinned variables as export lines
    python -m intent.arithmetic -- dask worker tcp://host:8786   # a command, pinned
"""
from __future__ import annotations

import json
import os
import sys

from . import describe, pinned_environment, pinned_settings, status


def main(argv=None) -> int:
    """``python -m intent.arithmetic``: print the status; ``--env``: the pinned variables as
    ``export`` lines; ``-- COMMAND ...``: run COMMAND with the pinned environment."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" in argv:
        cmd = argv[argv.index("--") + 1:]
        if not cmd:
            print("usage: python -m intent.arithmetic -- COMMAND [ARGS...]", file=sys.stderr)
            return 2
        env = pinned_environment()
        try:
            os.execvpe(cmd[0], cmd, env)
        except FileNotFoundError:
            print(f"intent.arithmetic: command not found: {cmd[0]}", file=sys.stderr)
            return 127
        except OSError as e:   # not executable, a directory...
            print(f"intent.arithmetic: cannot run {cmd[0]}: {e}", file=sys.stderr)
            return 126
    if argv[:1] == ["--env"]:
        for k, v in pinned_settings().items():
            print(f"export {k}='{v}'" if v is not None else f"unset {k}")
        return 0
    if argv:
        print("usage: python -m intent.arithmetic [--env | -- COMMAND ...]", file=sys.stderr)
        return 2
    print(describe())
    print(json.dumps(status(), indent=1))
    return 0


if __name__ == "__main__":   # pragma: no cover
    raise SystemExit(main())
