"""Reading the CSV tables of mpcde-log and mpcde batch, with errors that name the file, line and
column, and the entry point of the plotting scripts (exit 2 on bad input, as mpcde-log does)."""

import csv
import sys


class InputError(Exception):
    """Bad input: the message names the file and what is wrong."""


class ToolError(Exception):
    """A program the script needs is missing or failed."""


def number(text):
    """A float; "-" and "" (no value: mpcde batch's tables, an empty field) read as NaN."""
    return float("nan") if text in ("-", "") else float(text)


def read_table(path, columns):
    """The rows of PATH as {column: list}, each value converted by COLUMNS[column] (float, int,
    str, number); columns not asked for are ignored."""
    try:
        f = open(path, newline="")
    except OSError as e:
        raise InputError(f"{path}: cannot open ({e.strerror})") from None
    with f:
        rows = csv.reader(f)
        header = next(rows, None)
        if not header:
            raise InputError(f"{path}: empty, expected a header line")
        missing = [c for c in columns if c not in header]
        if missing:
            raise InputError(f"{path}:1: no column {', '.join(missing)} (the header has {', '.join(header)})")
        index = {c: header.index(c) for c in columns}
        table = {c: [] for c in columns}
        for line, row in enumerate(rows, start=2):
            if not row:
                continue
            if len(row) != len(header):
                raise InputError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
            for column, convert in columns.items():
                text = row[index[column]]
                try:
                    table[column].append(convert(text))
                except ValueError:
                    raise InputError(f"{path}:{line}: column {column}: '{text}' is not a valid "
                                     f"{getattr(convert, '__name__', 'value')}") from None
    return table


def run_main(prog, main):
    """Runs MAIN(); bad input exits 2 with one line naming it, a missing or failed tool or a
    failed write exits 1."""
    try:
        main()
    except InputError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        sys.exit(2)
    except ToolError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        sys.exit(1)
    except OSError as e:
        print(f"{prog}: {e.filename or ''}: {e.strerror}", file=sys.stderr)
        sys.exit(1)
