"""Server processes for the tests, forked from one process that has already imported the server.

``remotehri serve`` spends most of its start-up importing FastAPI, SQLAlchemy, Alembic and the
stimulus specs; a test suite that starts a hundred servers would pay that a hundred times. This
process pays it once: it reads one JSON request per line on stdin (``argv``, ``env``, ``cwd``,
``log``), forks, and the child runs ``server.cli.main(argv)`` exactly as ``remotehri serve``
would, in a session of its own, with its output in ``log``; the child's pid is the answer line.
Children are reaped here (the tests are not their parents): they watch them with
``os.pidfd_open``.

Run by ``tests.support`` (``python -m tests.zygote``); it ends when its stdin closes.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import traceback


def _child(request: dict[str, object]) -> int:
    os.setsid()
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    log = os.open(str(request["log"]), os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    for fd in (1, 2):
        os.dup2(log, fd)
    os.close(log)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    os.chdir(str(request["cwd"]))
    env = request["env"]
    assert isinstance(env, dict)
    os.environ.clear()
    os.environ.update({str(k): str(v) for k, v in env.items()})
    argv = request["argv"]
    assert isinstance(argv, list)
    from server.cli import main

    return main([str(a) for a in argv])


def serve_forever() -> None:
    # What ``remotehri serve`` imports, paid once (mujoco and the worlds load lazily anyway).
    import alembic.command  # noqa: F401
    import uvicorn  # noqa: F401

    import server.app
    import server.cli
    import server.persistence.schema  # noqa: F401

    signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # children are reaped without a wait
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C of the test run is not ours
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                code = _child(request)
            except BaseException:
                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        print(pid, flush=True)


if __name__ == "__main__":
    serve_forever()
