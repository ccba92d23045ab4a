"""The one error a user can cause: bad input (CONTRACT §3-6).

Its message is a single line that names the file and the problem; the command
line prints it and exits with status 2, the add-on shows it with self.report.
"""


class BadInput(Exception):
    """Input the user can fix: malformed file, invalid figure, unusable library."""

    def __init__(self, where, problem: str):
        self.where = shown_path(where)
        self.problem = " ".join(str(problem).split())
        super().__init__(f"{self.where}: {self.problem}")


def shown_path(where) -> str:
    """A file name for a one-line message: quoted where a newline or an escape would break the line."""
    where = str(where)
    return where if where.isprintable() else repr(where)
