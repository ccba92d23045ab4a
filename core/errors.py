"""The one error a user can cause: bad input (CONTRACT §3-6).

Its message is a single line that names the file and the problem; the command
line prints it and exits with status 2, the add-on shows it with self.report.
"""


class BadInput(Exception):
    """Input the user can fix: malformed file, invalid figure, unusable library."""

    def __init__(self, where, problem: str):
        where = str(where)
        # a file name with a newline or an escape character would break the one line: quote it
        self.where = where if where.isprintable() else repr(where)
        self.problem = " ".join(str(problem).split())
        super().__init__(f"{self.where}: {self.problem}")
