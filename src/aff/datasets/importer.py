"""A dataset contract's files -> the canonical table (``aff.datasets``), every value checked.

Bad input is refused with the file, column and line (``DatasetError``), before anything is
written: a column the contract names but the file lacks, an action the contract does not declare,
a value that is no number where a node needs numbers, a missing value where a categorical node
needs a state or a group column a group, a file that is not UTF-8 (``aff.datasets.files``), an
entity of the trial table that no row of its descriptor table describes, a node or an action
column that holds one value only (a binned node all in one bin), a group column that leaves fewer
groups than folds, more joint states than the network can answer from
(``aff.datasets.states.check_joint_states``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from aff.datasets.files import DatasetError, check_headers, line_of, read_table, source_digests, specs
from aff.datasets.folds import grouped_folds

BASE_COLUMNS = ("trial", "group", "fold", "view", "action")


def descriptor_column(group: str, column: str) -> str:
    return f"{group}.{column}"


def effect_column(name: str) -> str:
    return f"effect.{name}"


def node_columns(dataset: Mapping, node: str) -> list[str]:
    """The canonical table's columns a node is made of."""
    if node in dataset["descriptors"]:
        return [descriptor_column(node, c) for c in dataset["descriptors"][node]["columns"]]
    return [effect_column(c) for c in dataset["nodes"][node]["columns"]]


def categorical_columns(dataset: Mapping) -> set[str]:
    """The canonical columns that hold text: those of categorical nodes."""
    out = set()
    for name, node in dataset["nodes"].items():
        if node["method"] != "categorical":
            continue
        if name in dataset["descriptors"]:
            out.update(descriptor_column(name, c) for c in dataset["descriptors"][name]["columns"])
        else:
            out.update(effect_column(c) for c in node["columns"])
    return out


# a cell that says nothing: empty, or what pandas and numpy write for a missing value
_MISSING_TEXT = ("", "nan")


def _values(table: pd.DataFrame, column: str, categorical: bool, what: str) -> np.ndarray:
    """A column's values: its text cells for a categorical node, each a state (so none may be
    missing: an empty cell would silently become a state of its own), else its numbers."""
    if not categorical:
        return _numbers(table, column, what)
    return _present(table, column, f"{what} is categorical and needs a state in every row")


def _present(table: pd.DataFrame, column: str, why: str) -> np.ndarray:
    """A text column's cells, none of them missing (``_MISSING_TEXT``); ``why`` says who needs them."""
    missing = table[column].str.lower().isin(_MISSING_TEXT).to_numpy()
    if missing.any():
        row = int(np.flatnonzero(missing)[0])
        raise DatasetError(table.attrs["path"], f"a missing value ({table[column].iloc[row]!r}); {why} "
                                                f"({int(missing.sum())} such rows)", column=column,
                           line=line_of(table, row))
    return table[column].to_numpy()


def _numbers(table: pd.DataFrame, column: str, what: str) -> np.ndarray:
    values = pd.to_numeric(table[column], errors="coerce")
    bad = values.isna().to_numpy() | ~np.isfinite(values.to_numpy(dtype=float))
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise DatasetError(table.attrs["path"], f"{table[column].iloc[row]!r} is not a number; {what} needs numbers "
                                                f"({int(bad.sum())} such rows)", column=column, line=line_of(table, row))
    return values.to_numpy(dtype=float)


def _rows_of(table: pd.DataFrame, keep) -> pd.DataFrame:
    """The rows ``keep`` of a table as read (``read_table``), with their file lines."""
    keep = np.asarray(keep, dtype=bool)
    out = table[keep].reset_index(drop=True)
    out.attrs = {**table.attrs, "lines": [line for line, kept in zip(table.attrs["lines"], keep) if kept]}
    return out


def _descriptor_rows(dataset: Mapping, name: str, tables: Mapping[str, pd.DataFrame], trials: pd.DataFrame,
                     text: set[str]) -> pd.DataFrame:
    """The group's descriptor rows per entity (``entity`` + its canonical columns + ``view``)."""
    group, spec = dataset["descriptors"][name], dataset["descriptors"][name]["table"]
    table = _rows_of(tables[spec["file"]], tables[spec["file"]][spec["key"]].isin(set(trials[group["entity"]])))
    path = table.attrs["path"]
    out = pd.DataFrame({"entity": table[spec["key"]]})
    for column in group["columns"]:
        canonical = descriptor_column(name, column)
        out[canonical] = _values(table, column, canonical in text, f"descriptor group {name!r}")
    known = set(out["entity"])
    missing = ~trials[group["entity"]].isin(known).to_numpy()
    if missing.any():
        row = int(np.flatnonzero(missing)[0])
        raise DatasetError(trials.attrs["path"], f"{trials[group['entity']].iloc[row]!r} has no row in {path} (column "
                                                 f"{spec['key']!r}); the descriptor group {name!r} needs one for every "
                                                 "trial", column=group["entity"], line=line_of(trials, row))
    columns = [descriptor_column(name, c) for c in group["columns"]]
    if group["views"] == "mean":  # of numbers only: the configuration refuses a categorical group's mean
        return out.groupby("entity", sort=False)[columns].mean().reset_index().assign(view=0)
    return out.assign(view=out.groupby("entity", sort=False).cumcount())


def _check_states(frame: pd.DataFrame, dataset: Mapping, tables: Mapping[str, pd.DataFrame]) -> None:
    """Every node, the action too, takes two values at least, and a binned node two bins: a node
    of one state has nothing to learn, and the structure searches' independence tests cannot
    judge it (pgmpy's PC made such a node a neighbour of every other)."""
    from aff.datasets.states import NodeStates  # it imports this module

    trials = tables[dataset["trials"]["file"]]
    actions = frame["action"].unique()
    if len(actions) < 2:
        raise DatasetError(trials.attrs["path"], f"every trial has the action {actions[0]!r}; the network needs "
                                                 f"two actions at least (dataset.action.values is "
                                                 f"{list(dataset['action']['values'])})",
                           column=dataset["action"]["column"])
    for node, spec in dataset["nodes"].items():
        columns = node_columns(dataset, node)
        group = dataset["descriptors"].get(node)
        path = (tables[group["table"]["file"]] if group and group["table"] else trials).attrs["path"]
        values = frame[columns].drop_duplicates()
        if len(values) < 2:
            source = group["columns"] if group else [dataset["effects"][c] for c in spec["columns"]]
            raise DatasetError(path, f"every row gives node {node!r} the same value {values.iloc[0].tolist()}: one "
                                     "state, nothing to learn; a node needs two values at least",
                               column=",".join(map(str, source)))
        if spec["method"] == "bins":  # its states are known before any fold: the bins its rows fall in
            used = np.unique(NodeStates(node, spec, columns).fit(frame, frame).transform(frame))
            if len(used) < 2:
                raise DatasetError(path, f"every row falls in one bin of node {node!r} ({list(spec['edges'])}): one "
                                         f"state, nothing to learn; expected edges inside the values "
                                         f"(dataset.nodes[{node}].edges)", column=",".join(c.split(".", 1)[1] for c in columns))


def build(dataset: Mapping, seed: int) -> pd.DataFrame:
    """The canonical table of the contract ``dataset`` (a plain mapping of the ``dataset`` section)."""
    check_headers(dataset)
    tables = {file: read_table(dataset["dir"], spec) for file, spec in specs(dataset).items()}
    trial_spec = dataset["trials"]
    trials = tables[trial_spec["file"]]
    path = trials.attrs["path"]
    if trials.empty:
        raise DatasetError(path, "no data rows")
    text = categorical_columns(dataset)

    action = dataset["action"]["column"]
    declared = list(dataset["action"]["values"])
    undeclared = ~trials[action].isin(declared).to_numpy()
    if undeclared.any():
        row = int(np.flatnonzero(undeclared)[0])
        raise DatasetError(path, f"action {trials[action].iloc[row]!r} is not declared; dataset.action.values is "
                                 f"{declared}", column=action, line=line_of(trials, row))

    frame = pd.DataFrame({"trial": np.arange(len(trials), dtype=np.int64)})
    if dataset["group"]:
        # an empty cell would make its trials one group of their own, and so, silently, a fold
        for column in dataset["group"]:
            _present(trials, column, "dataset.group names each trial's group, whose trials share a fold")
        columns = list(dataset["group"])
        # one column's value is the group; several columns' as a JSON list, which no two value
        # combinations share (joined by "|", ("x|y", "z") and ("x", "y|z") were one group)
        frame["group"] = (trials[columns[0]].to_numpy() if len(columns) == 1 else
                          np.array([json.dumps(list(cells)) for cells in trials[columns].itertuples(index=False)]))
    else:
        frame["group"] = frame["trial"].astype(str)
    frame["action"] = trials[action].to_numpy()
    for name, group in dataset["descriptors"].items():
        if group["table"] is None:
            for column in group["columns"]:
                canonical = descriptor_column(name, column)
                frame[canonical] = _values(trials, column, canonical in text, f"descriptor group {name!r}")
    for name, source in dataset["effects"].items():
        canonical = effect_column(name)
        if isinstance(source, str):
            frame[canonical] = _values(trials, source, canonical in text, f"effect column {name!r}")
        else:
            final, initial = (_numbers(trials, c, f"effect column {name!r}") for c in source)
            frame[canonical] = final - initial

    views = []
    for name, group in dataset["descriptors"].items():
        if group["table"] is None:
            continue
        rows = _descriptor_rows(dataset, name, tables, trials, text)
        # by trial id: an earlier group kept as view rows has made several rows of a trial already
        frame = frame.assign(entity=trials[group["entity"]].to_numpy()[frame["trial"]]).merge(
            rows.rename(columns={"view": f"view.{name}"}), on="entity", how="left", sort=False).drop(columns="entity")
        views.append(f"view.{name}")
    # one row per trial and combination of its groups' views, in trial order then view order
    frame = frame.sort_values(["trial", *views], kind="stable").reset_index(drop=True)
    frame["view"] = frame.groupby("trial").cumcount().astype(np.int64)
    frame = frame.drop(columns=views)

    _check_states(frame, dataset, tables)
    from aff.datasets.states import check_joint_states  # it imports this module

    check_joint_states(frame, dataset, path)
    n_groups = frame["group"].nunique()
    if n_groups < dataset["folds"]:
        what = f"the group columns {list(dataset['group'])}" if dataset["group"] else "the trials"
        raise DatasetError(path, f"{what} make {n_groups} group(s), fewer than dataset.folds = {dataset['folds']}: "
                                 "grouped cross-validation needs a group per fold at least",
                           column=",".join(dataset["group"]) or None)
    frame["fold"] = grouped_folds(frame["group"].to_numpy(), dataset["folds"], seed)
    columns = [*BASE_COLUMNS, *[c for c in frame.columns if c not in BASE_COLUMNS]]
    return frame[columns]


def write(frame: pd.DataFrame, dataset: Mapping, path: str | Path) -> None:
    """The canonical table, atomically, with the contract and its files' digests in the metadata."""
    import pyarrow as pa

    from aff.data.atomic import write_parquet

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = {b"aff.dataset": json.dumps(dict(dataset), default=str).encode(),
            b"aff.sources": json.dumps(source_digests(dataset)).encode()}
    write_parquet(table.replace_schema_metadata({**(table.schema.metadata or {}), **meta}), path)
