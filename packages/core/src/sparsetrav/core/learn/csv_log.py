"""A CSV file that follows a growing list of rows by appending the new ones.

A training run logs one row per iteration to ``curve.csv`` and ``terms.csv``;
writing the whole file every iteration cost 5.9 % of a 256-env iteration by
the end of a 4000-iteration run. :class:`AppendedCsv` writes each row once. It
rewrites the file (atomically) only when it must: on its first write (the
file may hold rows a resumed run trimmed, or a line cut short by a kill), when
the rows on disk are no longer a prefix of the list (a resume dropped rows), or
when a row brings a column the header lacks (a reward term or termination that
first appears).
"""

from __future__ import annotations

import csv
import pathlib


class AppendedCsv:
    """``path`` kept equal to the rows passed to :meth:`sync`.

    ``fields``: the columns, or None for every key any row has, in order of first
    appearance. Rows are dicts; missing keys are written empty.
    """

    def __init__(self, path: pathlib.Path, fields: tuple[str, ...] | None = None) -> None:
        self.path = pathlib.Path(path)
        self.fixed_fields = fields
        self.header: tuple[str, ...] | None = None
        self.count = 0  # rows on disk
        self.last: dict | None = None  # the last of them (the caller's own dict)

    def sync(self, rows: list[dict]) -> None:
        """Make the file hold ``rows``: append the new ones, or rewrite when needed."""
        n = self.count
        # The list only grows between resumes, so its last written row still being in
        # place means the file is a prefix of it.
        prefix = (self.header is not None and len(rows) >= n
                  and (n == 0 or rows[n - 1] is self.last))
        new = rows[n:] if prefix else rows
        fields = self.fixed_fields or tuple(dict.fromkeys(
            [*(self.header if prefix else ()), *(k for row in new for k in row)]))
        if not prefix or fields != self.header:
            self._rewrite(rows, fields)
        elif new:
            with self.path.open("a", newline="") as fh:
                csv.DictWriter(fh, fieldnames=fields, restval="").writerows(new)
        self.count, self.last = len(rows), rows[-1] if rows else None
        self.header = fields

    def _rewrite(self, rows: list[dict], fields: tuple[str, ...]) -> None:
        tmp = self.path.with_suffix(".tmp")
        with tmp.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=fields, restval="")
            writer.writeheader()
            writer.writerows(rows)
        tmp.replace(self.path)  # never a half-written file where the curve was
