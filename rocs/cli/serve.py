"""``rocs serve``: the KB over HTTP (JSON API, SPARQL, exports, the KB browser)."""

from __future__ import annotations

import ipaddress
import os
from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, config
from rocs.cli.store_option import StoreOption, store_location
from rocs.core.errors import RocsError

# The token that enables the writing endpoints comes from a file or the environment,
# never from the command line, where every user's `ps` shows it.
TOKEN_ENV = "ROCS_SERVE_TOKEN"


def read_token(token_file: Path | None) -> str | None:
    """The token from ``token_file`` (first line) or ``$ROCS_SERVE_TOKEN``, or ``None``."""
    if token_file is not None:
        try:
            token = token_file.read_text(encoding="utf-8").strip()
        except OSError as exc:
            raise RocsError(f"--token-file {token_file}: cannot read it ({exc.strerror})") from None
        if not token:
            raise RocsError(f"--token-file {token_file}: the file is empty")
    else:
        token = os.environ.get(TOKEN_ENV, "").strip() or None
    if token is not None and len(token) < 16:
        raise RocsError("the token is shorter than 16 characters; use a long random one (python -c 'import secrets; print(secrets.token_urlsafe(32))')")
    return token


@app.command("serve")
def serve_command(
    run_dir: Path = typer.Argument(None, help="Run directory with a built knowledge base."),
    store_url: str = StoreOption,
    host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on; the default answers this machine only."),
    port: int = typer.Option(8000, "--port", min=0, max=65535, help="TCP port."),
    token_file: Path = typer.Option(None, "--token-file", help=f"File holding the token that enables POST /rebuild (or set ${TOKEN_ENV}); without one the server is read-only."),
    query_workers: int = typer.Option(1, "--query-workers", min=1, max=16, help="Processes that run ASP and SPARQL queries, each bounded in time and memory."),
    substitution_workers: int = typer.Option(2, "--substitution-workers", min=0, max=16, help="Processes that answer POST /substitute on a KB too large to prepare (over 2000 classes and instances; 0: the server process); one per core uses them all. A smaller KB is answered in the server process, one solve per question."),
    time_limit: float = typer.Option(10.0, "--time-limit", min=0.1, max=600, help="Seconds an ASP or SPARQL query may run before it is stopped."),
    reload_interval: float = typer.Option(2.0, "--reload-interval", min=0, help="Seconds between checks whether the store's knowledge was rebuilt (0: never)."),
    config_file: Path = ConfigOption,
) -> None:
    """Serve the knowledge base over HTTP until stopped (JSON API, SPARQL, KB browser at /)."""
    cfg = config(config_file)
    location = store_location(run_dir, store_url, cfg)
    token = read_token(token_file)
    from rocs.server.state import ServeSettings
    from rocs.server.workers import Limits

    settings = ServeSettings(location=location, config=cfg, token=token, limits=Limits(time_limit=time_limit), workers=query_workers, substitution_workers=substitution_workers, reload_interval=reload_interval)
    from rocs.server.app import create_app

    application = create_app(settings)
    import uvicorn

    if not _loopback(host):
        typer.echo(f"warning: listening on {host}: other machines can read this knowledge base", err=True)
    typer.echo(f"rocs serve: {application.state.rocs.handle.build_id} at http://{host}:{port}/ (API docs at /docs)", err=True)
    # httptools and uvloop named, not left to "auto": without them uvicorn silently falls
    # back to its pure-Python parser and loop, several times the CPU per request.
    uvicorn.run(application, host=host, port=port, http="httptools", loop="uvloop", log_level="warning", access_log=False, server_header=False)


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False
