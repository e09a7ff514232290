"""The files of a dataset contract: where they are, their headers, and reading them.

Light on purpose where the Snakefile calls it (``check_headers`` at ``snakemake -n``: the csv
module only); ``read_table`` reads a whole file, every cell as stripped text.
"""

from __future__ import annotations

import csv
import hashlib
import io
from pathlib import Path
from typing import Iterable, Iterator, Mapping


class DatasetError(ValueError):
    """Bad input in a dataset's files: names the file, and the column and line where it applies."""

    def __init__(self, path: str | Path, problem: str, column: str | None = None, line: int | None = None):
        self.path, self.column, self.line = Path(path), column, line
        where = "".join([f", column {column!r}" if column else "", f", line {line}" if line else ""])
        super().__init__(f"{path}{where}: {problem}")


def table_path(dataset_dir: str | Path, spec: Mapping) -> Path:
    return Path(dataset_dir) / spec["file"]


def _text(path: Path) -> str:
    """The file's text, UTF-8, less the byte-order mark that spreadsheet programs write first
    (it would become part of the first column's name). Another encoding is refused, naming the
    line of its first byte that is not UTF-8: decoded line by line, that error names neither."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise DatasetError(path, f"byte {data[exc.start]:#04x} is not UTF-8; expected a UTF-8 text file (a file "
                                 "saved as Latin-1 converts with iconv -f latin1 -t utf-8)", line=line) from None


def _records(path: Path, spec: Mapping) -> Iterator[tuple[int, list[str]]]:
    """(file line, cells) of every row of a table file, blank rows left out (empty, spaces or
    empty cells only). A quote opens a quoted cell only as its first character, spaces before it
    allowed; one left open, or closed before the cell ends, is refused, and so is a quoted cell
    that holds a line break: a stray quote would read the lines after it into one cell, and
    those rows would silently be lost."""
    reader = csv.reader(io.StringIO(_text(path), newline=""), delimiter=spec["delimiter"], strict=True,
                        skipinitialspace=True)
    start = 1
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise DatasetError(path, f"{exc} in the row that starts here; expected a quote that opens a cell to "
                                     'close it where the cell ends (a quote inside a quoted cell is written "")',
                               line=start) from None
        if reader.line_num != start:
            raise DatasetError(path, f"a quoted cell runs over a line break, to line {reader.line_num}; expected "
                                     "one line per row (a stray quote opens a cell that the next quote closes)",
                               line=start)
        if any(cell.strip() for cell in row):
            yield start, row
        start = reader.line_num + 1


def header(dataset_dir: str | Path, spec: Mapping) -> list[str]:
    """The column names of a table: its first row, or the contract's list for a file without one."""
    path = table_path(dataset_dir, spec)
    if not path.is_file():
        raise DatasetError(path, "no such file; download the dataset's files into "
                                 f"{Path(dataset_dir)} (README, \"Learning from recorded robot data\")")
    if spec["header"] is not True:
        return list(spec["header"])
    line, first = next(_records(path, spec), (None, None))
    if first is None:
        raise DatasetError(path, "empty file; expected a header line naming the columns", line=1)
    if line != 1:
        raise DatasetError(path, "a blank line; expected the header line naming the columns first", line=1)
    names = [name.strip() for name in first]
    while names[-1] == "":  # a header that ends in delimiters (a spreadsheet's empty columns)
        names.pop()
    twice = next((name for i, name in enumerate(names) if name in names[:i]), None)
    if twice is not None:  # a column read by name must be one column
        raise DatasetError(path, f"the header names {twice!r} more than once; expected distinct column names",
                           column=twice or None, line=line)
    return names


def require_columns(path: str | Path, names: Iterable[str], wanted: Iterable[str], what: str) -> None:
    names = list(names)
    for column in wanted:
        if column not in names:
            raise DatasetError(path, f"missing; {what} needs it, and the header has {names}", column=column)


def contract_columns(dataset: Mapping) -> dict[str, dict[str, str]]:
    """For each table file of the contract (trials first): column -> what needs it."""
    trials = dataset["trials"]["file"]
    needs: dict[str, dict[str, str]] = {trials: {}}
    needs[trials][dataset["action"]["column"]] = "dataset.action.column"
    for column in dataset["group"]:
        needs[trials][column] = "dataset.group"
    for name, group in dataset["descriptors"].items():
        if group["table"] is None:
            needs[trials].update({c: f"dataset.descriptors[{name}].columns" for c in group["columns"]})
        else:
            needs[trials][group["entity"]] = f"dataset.descriptors[{name}].entity"
            table = needs.setdefault(group["table"]["file"], {})
            table[group["table"]["key"]] = f"dataset.descriptors[{name}].table.key"
            table.update({c: f"dataset.descriptors[{name}].columns" for c in group["columns"]})
    for name, source in dataset["effects"].items():
        needs[trials].update({c: f"dataset.effects[{name}]" for c in ([source] if isinstance(source, str) else source)})
    return needs


def source_digests(dataset: Mapping) -> dict[str, str]:
    """sha256 of every file the table is read from: the canonical table's metadata, and the
    import's rerun trigger (a file copied in with an older date than the table is new data too)."""
    return {file: hashlib.sha256(table_path(dataset["dir"], spec).read_bytes()).hexdigest()
            for file, spec in specs(dataset).items()}


def specs(dataset: Mapping) -> dict[str, Mapping]:
    """file -> its table spec (the trial table's, or a descriptor table's)."""
    out = {dataset["trials"]["file"]: dataset["trials"]}
    for group in dataset["descriptors"].values():
        if group["table"] is not None:
            out.setdefault(group["table"]["file"], group["table"])
    return out


def check_headers(dataset: Mapping) -> None:
    """Every file of the contract exists and its header has every column the contract names
    (before any job starts: ``snakemake -n``)."""
    all_specs = specs(dataset)
    for file, wanted in contract_columns(dataset).items():
        spec = all_specs[file]
        names = header(dataset["dir"], spec)
        for column, what in wanted.items():
            require_columns(table_path(dataset["dir"], spec), names, [column], what)


def read_table(dataset_dir: str | Path, spec: Mapping):
    """The whole table as a DataFrame of text cells, stripped. A row may end in empty fields
    beyond the header's columns (trailing delimiters, as some of the public sets' rows and
    spreadsheet exports have); any other row of the wrong length is refused, naming its line."""
    import pandas as pd

    path = table_path(dataset_dir, spec)
    names = header(dataset_dir, spec)
    rows, lines = [], []
    records = _records(path, spec)
    if spec["header"] is True:
        next(records)
    for line, row in records:
        if len(row) > len(names) and not any(cell.strip() for cell in row[len(names):]):
            row = row[:len(names)]
        if len(row) != len(names):
            raise DatasetError(path, f"{len(row)} fields, expected the header's {len(names)} "
                                     f"(delimiter {spec['delimiter']!r})", line=line)
        rows.append([cell.strip() for cell in row])
        lines.append(line)
    table = pd.DataFrame(rows, columns=names, dtype=str)
    table.attrs["path"], table.attrs["lines"] = path, lines
    return table


def line_of(table, row: int) -> int:
    """The file line of ``table``'s row ``row`` (from 0), as :func:`read_table` read it."""
    return table.attrs["lines"][row]
