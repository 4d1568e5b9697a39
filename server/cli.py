"""``remotehri``: serve, validate, schema, export, simulate, openapi."""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

# Each command imports what it needs when it runs (the stimulus specs and the server are not
# for every command), after ``main`` has turned the cyclic garbage collector off for ``serve``.
if TYPE_CHECKING:
    from server.core.settings import Settings


def _validate(args: argparse.Namespace) -> int:
    from server.core.experiment_file import (
        ExperimentFileError,
        load_experiment,
        printable,
        problem_lines,
    )

    # A warning (a likely misspelt key, a flag written as a string) leaves the exit code 0;
    # with --strict it is an error, printed as one.
    warning = "" if args.strict else "warning: "
    failed = False
    for name in args.files:
        try:
            experiment = load_experiment(Path(name))
        except ExperimentFileError as error:
            failed = True
            for line in error.lines() + problem_lines(error.source, error.warnings, warning):
                print(line)
            continue
        # A trial nobody can finish is an error here, though the file is served.
        for line in problem_lines(printable(name), experiment.unfinishable):
            print(line)
        for line in problem_lines(printable(name), experiment.warnings, warning):
            print(line)
        if experiment.unfinishable or (args.strict and experiment.warnings):
            failed = True
        elif not args.quiet:
            print(
                f"{name}: ok ({experiment.name!r}, {len(experiment.trials)} trials, "
                f"version {experiment.version[:12]})"
            )
    return 2 if failed else 0


def _schema(_args: argparse.Namespace) -> int:
    from server.core.json_schema import experiment_json_schema

    print(json.dumps(experiment_json_schema(), indent=2))
    return 0


def _settings(args: argparse.Namespace, **extra: object) -> Settings:
    from server.core.settings import Settings

    overrides: dict[str, object] = dict(extra)
    if getattr(args, "database", None):
        overrides["database_url"] = args.database
    return Settings(**overrides)  # type: ignore[arg-type]


def _load(targets: list[str]) -> list[object] | None:
    """The experiments to serve, their warnings printed (as ``validate`` prints them); None,
    with their problems printed, when one cannot be served."""
    from server.core.experiment_file import ExperimentFileError, printable, problem_lines
    from server.services.catalog import load_all

    try:
        experiments = load_all([Path(t) for t in targets])
    except ExperimentFileError as error:
        print("Not serving: the experiments have problems.", file=sys.stderr)
        for path, message in error.problems:
            print(f"{path}: {message}", file=sys.stderr)
        for line in problem_lines(error.source, error.warnings, "warning: "):
            print(line, file=sys.stderr)
        return None
    for experiment in experiments:
        source = printable(str(experiment.path)) if experiment.path else experiment.slug
        for line in problem_lines(source, experiment.unfinishable, "warning: "):
            print(line, file=sys.stderr)
        for line in problem_lines(source, experiment.warnings, "warning: "):
            print(line, file=sys.stderr)
    return list(experiments)


def _serve(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from server.core.settings import UnsafeDatabaseLocation
    from server.workers import origin, quiet_garbage_collector, serve_one, serve_workers

    loaded = _load(args.experiments)
    if loaded is None:
        return 2
    extra: dict[str, object] = {"experiments": [Path(t) for t in args.experiments]}
    if args.clock:
        extra["live_clock"] = args.clock
    if args.workers is not None:
        extra["workers"] = args.workers
    try:
        settings = _settings(args, **extra)
    except ValidationError as error:
        for problem in error.errors():
            where = ".".join(str(part) for part in problem["loc"])
            message = str(problem["msg"]).removeprefix("Value error, ")
            print(f"Not serving: {where + ': ' if where else ''}{message}", file=sys.stderr)
        return 2
    if settings.workers > 1:
        return serve_workers(settings, loaded, args.host, args.port, args.log_level)
    from server.app import create_app

    try:
        app = create_app(settings, loaded)  # type: ignore[arg-type]
    except UnsafeDatabaseLocation as error:
        print(f"Not serving: {error}", file=sys.stderr)
        return 2
    quiet_garbage_collector()
    slugs = ", ".join(f"/e/{e.slug}" for e in app.state.catalog.current.values())
    print(
        f"remotehri: serving {slugs} at {origin(args.host, args.port)} "
        f"({app.state.flow.database.engine.dialect.name})",
        flush=True,
    )
    return serve_one(app, settings, args.host, args.port, args.log_level)


def _export(args: argparse.Namespace) -> int:
    from server.core.db import Database
    from server.core.experiment_file import ExperimentFileError, load_experiment
    from server.core.settings import Settings
    from server.persistence.schema import upgrade
    from server.services.catalog import Catalog
    from server.services.export import write_export

    try:
        experiment = load_experiment(Path(args.experiment))
    except ExperimentFileError as error:
        print("\n".join(error.lines()), file=sys.stderr)
        return 2
    database = Database(args.database or Settings().database_url)
    upgrade(database)
    catalog = Catalog(database, [experiment])
    written = write_export(database, catalog, experiment.slug, args.format, Path(args.out))
    for path in written:
        print(path)
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from server.simulate import run_simulation

    return run_simulation(
        experiment=Path(args.experiment),
        participants=args.participants,
        concurrency=args.concurrency,
        database=args.database,
        server=args.server,
        seed=args.seed,
        distortion=args.distortion,
        real_time=args.real_time,
        retry_for_s=args.retry_for,
    )


def _openapi(args: argparse.Namespace) -> int:
    from server.app import create_app
    from server.core.settings import Settings

    settings = Settings(database_url="sqlite:///:memory:")
    app = create_app(settings, [])
    text = json.dumps(app.openapi(), indent=2, sort_keys=True) + "\n"
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def parser() -> argparse.ArgumentParser:
    from server.core.settings import DEFAULT_DATABASE_URL

    top = argparse.ArgumentParser(prog="remotehri", description=__doc__)
    commands = top.add_subparsers(dest="command", required=True)

    serve = commands.add_parser("serve", help="serve one experiment file or a folder of them")
    serve.add_argument("experiments", nargs="+", metavar="EXPERIMENT_FILE_OR_DIR")
    serve.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1; 0.0.0.0 or :: for every interface)",
    )
    serve.add_argument("--port", type=int, default=8000)
    serve.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="server processes sharing the port (default 1, or REMOTEHRI_WORKERS); more than "
        "one needs a PostgreSQL --database. Rate limits are shared out among them",
    )
    serve.add_argument("--database", help=f"SQLAlchemy URL (default {DEFAULT_DATABASE_URL})")
    serve.add_argument("--log-level", default="warning")
    serve.add_argument(
        "--clock",
        choices=["wall", "lockstep"],
        default=None,
        help="when live trials tick: wall (participants; the default) or lockstep (bots and "
        "tests: a tick runs when the client's step message grants it)",
    )
    serve.set_defaults(run=_serve)

    validate = commands.add_parser("validate", help="check experiment files; exit 2 on problems")
    validate.add_argument("files", nargs="+", metavar="FILE")
    validate.add_argument("--quiet", action="store_true", help="print problems only")
    validate.add_argument(
        "--strict",
        action="store_true",
        help="treat warnings (likely misspelt keys, flags written as strings) as errors",
    )
    validate.set_defaults(run=_validate)

    schema = commands.add_parser("schema", help="print the Experiment.json JSON Schema")
    schema.set_defaults(run=_schema)

    export = commands.add_parser("export", help="write an experiment's data to a folder")
    export.add_argument("experiment", metavar="EXPERIMENT_FILE")
    export.add_argument("--database", help="SQLAlchemy URL")
    export.add_argument("--format", choices=["csv", "json", "remotehri"], default="csv")
    export.add_argument("--out", required=True, metavar="DIR")
    export.set_defaults(run=_export)

    simulate = commands.add_parser("simulate", help="bot participants through the real HTTP API")
    simulate.add_argument("experiment", metavar="EXPERIMENT_FILE")
    simulate.add_argument("--participants", type=int, default=10)
    simulate.add_argument("--concurrency", type=int, default=10)
    where = simulate.add_mutually_exclusive_group()
    where.add_argument("--database", help="start a server on this database for the bots")
    where.add_argument("--server", help="URL of a running server (loopback only)")
    simulate.add_argument("--seed", type=int, default=None, help="bots' answer seed")
    simulate.add_argument(
        "--distortion",
        type=float,
        default=None,
        metavar="W",
        help="replace each interface-level action a bot produces by a uniformly random one "
        "with probability W (Sec. 4.3.1's delta-plus-uniform user model)",
    )
    simulate.add_argument(
        "--real-time",
        action="store_true",
        help="run the started server's live trials on the wall clock, as participants get them "
        "(default: lock-step, as fast as the server steps them; a --server keeps its own clock)",
    )
    simulate.add_argument(
        "--retry-for",
        type=float,
        default=30.0,
        metavar="SECONDS",
        help="how long a bot keeps retrying a request or live connection that fails (connection "
        "errors, 5xx, 429 after its Retry-After, a dropped websocket), with backoff from 0.1 s "
        "doubling to 2 s, before it gives up (default 30; 0: never retry)",
    )
    simulate.set_defaults(run=_simulate)

    openapi = commands.add_parser("openapi", help="print the OpenAPI document")
    openapi.add_argument("--out")
    openapi.set_defaults(run=_openapi)
    return top


def main(argv: list[str] | None = None) -> int:
    # Before numpy loads: the server's arrays are small (a world's state, a few goals), too small
    # for OpenBLAS to split, and its worker threads (one per core, started with numpy) would
    # only cost start-up time and spin beside the event loop. A value already set is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # ``serve`` allocates some 200 000 objects at start-up that all live on; the cyclic collector
    # would walk them again and again while the server imports and checks its files (a tenth
    # of the start). quiet_garbage_collector (server.workers) collects once, freezes them and
    # turns the collector back on; every other command gets it back at once.
    gc.disable()
    try:
        args = parser().parse_args(argv)
        if args.run is not _serve:
            gc.enable()
        code: int = args.run(args)
    finally:
        gc.enable()  # whatever happened (a caller in the same process keeps its collector)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
