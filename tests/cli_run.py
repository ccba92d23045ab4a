"""The command line in process, for the tests: core.cli.main(argv) with its output captured."""

import contextlib
import io

from core.cli import main


def run_main(argv):
    """(status, stdout, stderr) of `python -m core ARGV...`, argparse's own exit included."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:
            status = exc.code
    return status, out.getvalue(), err.getvalue()
