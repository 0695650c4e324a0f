"""`physmem serve | migrate | openapi | consolidate | sweep | keys | export | import | mcp |
demo`."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from physmem_client.mcp import cli as mcp_cli
from sqlalchemy.engine import make_url
from sqlalchemy.exc import OperationalError

from service import logs
from service.auth import Principal
from service.db.engine import build_engine, sqlite_file
from service.db.migrate import upgrade
from service.db.session import Database
from service.demo import add_arguments as demo_arguments
from service.demo import main as demo_main
from service.schemas.key import KeyCreate
from service.schemas.rule import Transfer
from service.settings import Settings

# The console acts with every right, as whoever holds the database does.
CONSOLE = Principal(key_id="console", role="admin", spaces=None)


class NoDatabase(Exception):
    """A command that works on stored memory was pointed at a database that is not there."""


def _describe(settings: Settings) -> str:
    return make_url(settings.resolved_database_url()).render_as_string(hide_password=True)


def _database(settings: Settings) -> Database:
    """The existing database, brought to head; never a new, empty one."""
    print(f"physmem: database {_describe(settings)}", file=sys.stderr)
    path = sqlite_file(settings)
    if path is not None and not path.is_file():
        raise NoDatabase(
            f"no database at {path.resolve()}; set PHYSMEM_DATABASE_URL (or PHYSMEM_DATA_DIR) "
            "to the one the service uses, or create it with `physmem migrate`"
        )
    engine = build_engine(settings)
    upgrade(engine)
    return Database(engine)


def serve(args: argparse.Namespace, settings: Settings) -> int:
    import uvicorn
    from uvicorn.config import LOGGING_CONFIG

    from service.app import bootstrap_admin, create_app

    engine = build_engine(settings)
    upgrade(engine)
    engine.dispose()
    options: dict[str, Any] = {
        "host": settings.host if args.host is None else args.host,
        "port": settings.port if args.port is None else args.port,
        "log_level": settings.log_level.lower(),
        # Requests are logged by the app, with the key id; uvicorn's own line is turned off.
        "log_config": logs.config(settings.log_level, settings.log_format, LOGGING_CONFIG),
        "access_log": False,
        # Long query strings (a symbolic state in GET .../context) reach the app, which
        # answers 422 past its own limits, instead of the HTTP parser answering 400.
        "h11_max_incomplete_event_size": max(settings.max_body_bytes, 256 * 1024),
    }
    if args.workers > 1:
        # Make the first admin key once, here, before the workers start.
        bootstrap_admin(settings)
        uvicorn.run("service.app:create_app", factory=True, workers=args.workers, **options)
    else:
        uvicorn.run(create_app(settings), **options)
    return 0


def migrate(args: argparse.Namespace, settings: Settings) -> int:
    engine = build_engine(settings)
    upgrade(engine, args.revision)
    engine.dispose()
    print(f"migrated {_describe(settings)} to {args.revision}", file=sys.stderr)
    return 0


def openapi(args: argparse.Namespace, settings: Settings) -> int:
    from service.app import create_app

    sys.stdout.write(render_openapi(create_app(settings).openapi()))
    return 0


def render_openapi(spec: dict[str, object]) -> str:
    return yaml.safe_dump(spec, sort_keys=False, allow_unicode=True, width=100)


def consolidate(args: argparse.Namespace, settings: Settings) -> int:
    from service.jobs.consolidation import Consolidator
    from service.jobs.locks import SpaceLocks
    from service.metrics import Metrics
    from service.operations.consolidation import authorize
    from service.reflection import endpoints
    from service.schemas.report import ConsolidationReportRead

    endpoints.install(endpoints.EndpointPolicy.of(settings))
    database = _database(settings)
    with database.unit_of_work(write=False) as session:
        space = authorize(session, CONSOLE, args.space)
        space_id, name = space.id, space.name
    locks = SpaceLocks(database.engine, settings.data_dir / "locks")
    report = Consolidator(database, locks, Metrics()).run_now(space_id, name)
    print(
        ConsolidationReportRead.model_validate(report, from_attributes=True).model_dump_json(
            indent=2
        )
    )
    return 0


def sweep(args: argparse.Namespace, settings: Settings) -> int:
    from service.jobs.keyframes import sweep as run
    from service.storage.keyframes import KeyframeStore

    database = _database(settings)
    store = KeyframeStore(settings.keyframe_dir, settings.keyframe_max_bytes)
    swept = run(database, store, settings.keyframe_orphan_seconds)
    print(
        f"folders of deleted spaces: {swept.spaces}, unreferenced files removed: "
        f"{swept.removed} ({swept.adopted} of them from failed writes)"
    )
    return 0


def keys(args: argparse.Namespace, settings: Settings) -> int:
    from service.operations import keys as operations

    database = _database(settings)
    with database.unit_of_work() as session:
        if args.keys_command == "create":
            created = operations.create(
                session, None, KeyCreate(role=args.role, spaces=args.space or None, name=args.name)
            )
            print(created.model_dump_json(indent=2))
        elif args.keys_command == "list":
            page = operations.page(session, CONSOLE, None, 500)
            for key in page.items:
                scope = ",".join(key.spaces) if key.spaces is not None else "*"
                print(f"{key.id}\t{key.role}\t{scope}\t{key.prefix}...\t{key.name}")
        else:
            operations.revoke(session, None, args.id)
            print(f"revoked {args.id}", file=sys.stderr)
    return 0


def export(args: argparse.Namespace, settings: Settings) -> int:
    from service.operations.transfer import export as run

    database = _database(settings)
    with database.unit_of_work(write=False) as session:
        print(run(session, CONSOLE, args.space, args.full).model_dump_json(indent=2))
    return 0


def import_(args: argparse.Namespace, settings: Settings) -> int:
    from service.operations.transfer import import_rules

    body = Transfer.model_validate(json.loads(Path(args.file).read_text()))
    database = _database(settings)
    with database.unit_of_work() as session:
        result = import_rules(session, CONSOLE, args.space, body, max_items=10**9)
    print(result.model_dump_json(exclude={"ids"}))
    return 0


def mcp(args: argparse.Namespace, settings: Settings) -> int:
    # A client of a running service like any other: it never opens the database.
    return mcp_cli.run(args)


def demo(args: argparse.Namespace, settings: Settings) -> int:
    # A robot and a planner of its own, talking to a service over HTTP like any other client.
    return demo_main(args)


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="physmem", description=__doc__)
    commands = top.add_subparsers(dest="command", required=True)
    run = commands.add_parser("serve", help="migrate to head and serve HTTP")
    run.add_argument("--host", help="default PHYSMEM_HOST, else 127.0.0.1")
    run.add_argument("--port", type=int, help="default PHYSMEM_PORT, else 8000")
    run.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    run.set_defaults(handler=serve)
    mig = commands.add_parser("migrate", help="upgrade the database schema")
    mig.add_argument("revision", nargs="?", default="head")
    mig.set_defaults(handler=migrate)
    commands.add_parser("openapi", help="print the OpenAPI document as YAML").set_defaults(
        handler=openapi
    )
    con = commands.add_parser("consolidate", help="run one consolidation cycle")
    con.add_argument("space")
    con.set_defaults(handler=consolidate)
    commands.add_parser("sweep", help="remove keyframe files no experience refers to").set_defaults(
        handler=sweep
    )
    key = commands.add_parser("keys", help="create, list and revoke API keys")
    key_commands = key.add_subparsers(dest="keys_command", required=True)
    create = key_commands.add_parser("create")
    create.add_argument("--role", required=True, choices=["robot", "planner", "operator", "admin"])
    create.add_argument("--space", action="append", help="repeat for several; omit for all")
    create.add_argument("--name", default="")
    key_commands.add_parser("list")
    revoke = key_commands.add_parser("revoke")
    revoke.add_argument("id")
    key.set_defaults(handler=keys)
    exp = commands.add_parser("export", help="print a space's rules as JSON")
    exp.add_argument("space")
    exp.add_argument("--full", action="store_true", help="with ids and history: a backup")
    exp.set_defaults(handler=export)
    imp = commands.add_parser("import", help="add rules from an export file")
    imp.add_argument("space")
    imp.add_argument("file")
    imp.set_defaults(handler=import_)
    served = commands.add_parser("mcp", help="serve a running service's memory to MCP hosts")
    mcp_cli.add_arguments(served)
    served.set_defaults(handler=mcp)
    shown = commands.add_parser("demo", help="watch memory learn, and unlearn, in a small world")
    demo_arguments(shown)
    shown.set_defaults(handler=demo)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    settings = Settings()
    try:
        code: int = args.handler(args, settings)
    except NoDatabase as error:
        print(f"physmem: {error}", file=sys.stderr)
        return 1
    except OperationalError as error:
        reason = str(error.orig).strip().splitlines()[0] if error.orig else str(error)
        print(f"physmem: cannot use database {_describe(settings)}: {reason}", file=sys.stderr)
        return 1
    except Exception as error:
        from service.errors import DomainError

        if isinstance(error, DomainError):
            print(f"physmem: {error.detail}", file=sys.stderr)
            return 1
        raise
    return code
