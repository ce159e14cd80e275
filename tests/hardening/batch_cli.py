"""Run several ``rocs`` commands in one child process (one interpreter start instead of
one per command) and print, as JSON, each one's exit status, output and whether an
exception escaped; an escaped exception's traceback goes to stderr, where the tests look
for it. Usage: ``python batch_cli.py '[["info", "RUN"], ...]'``."""

from __future__ import annotations

import json
import sys
import traceback

from typer.testing import CliRunner

from rocs.cli import app


def main() -> None:
    results = []
    for args in json.loads(sys.argv[1]):
        result = CliRunner().invoke(app, args)
        escaped = result.exception is not None and not isinstance(result.exception, SystemExit)
        if escaped:
            traceback.print_exception(result.exception, file=sys.stderr)
        results.append({"args": args, "exit_code": result.exit_code, "output": result.output, "escaped": escaped})
    print(json.dumps(results))


if __name__ == "__main__":
    main()
