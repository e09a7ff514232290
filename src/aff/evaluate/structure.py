"""The structure stages' outputs: one structure's edge list, DAG figure and metrics, and the
comparison of every structure with the fixed graph (``structure/structure.md``).

A learned edge is *supported* when the fixed graph has it too, *dropped* when the fixed
graph has it and the learned one does not (the data do not need it given the other
edges), and *added* when only the learned graph has it (a dependence the paper's graph
cannot express, such as one effect node depending on another).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd

from aff.data.atomic import write_figure, write_text
from aff.learn.factored import read_node_table
from aff.learn.nodes import nodes_with
from aff.learn.structure import Edge, evaluate, fixed_edges
from aff.markdown import table as markdown_table
from aff.paths import STRUCTURE_FILES, required

EDGES, FIGURE, METRICS = STRUCTURE_FILES  # edges.csv, dag.png, metrics.json


def edge_table(edges: Sequence[Edge], roles: Mapping[str, str]) -> pd.DataFrame:
    fixed = set(fixed_edges(roles))
    return pd.DataFrame({"source": [a for a, _ in edges], "target": [b for _, b in edges],
                         "in_fixed_graph": [(a, b) in fixed for a, b in edges]})


def dag_height(roles: Mapping[str, str]) -> int:
    """Nodes in the DAG figure's taller column."""
    return max(len(nodes_with("action", roles) + nodes_with("object", roles)), len(nodes_with("effect", roles)))


def draw_dag(edges: Sequence[Edge], cardinality: Mapping[str, int], roles: Mapping[str, str], title: str, ax=None):
    """The DAG: causes (action, object nodes) left, effect nodes right; an edge the fixed
    graph has too in black, one beyond it in orange, a fixed edge it lacks dashed grey. On a
    figure of its own, or on ``ax`` (a panel of several DAGs)."""
    import matplotlib.pyplot as plt

    columns = [nodes_with("action", roles) + nodes_with("object", roles), nodes_with("effect", roles)]
    pos = {n: (x, -y + (len(col) - 1) / 2) for x, col in enumerate(columns) for y, n in enumerate(col)}
    height = dag_height(roles)
    fig, ax = plt.subplots(figsize=(8, 0.9 * height + 1.2)) if ax is None else (ax.figure, ax)
    edges, fixed = set(edges), set(fixed_edges(roles))
    for (a, b), style in [*((e, "dropped") for e in sorted(fixed - edges)), *((e, "kept") for e in sorted(edges))]:
        same_column = pos[a][0] == pos[b][0]
        color = {"dropped": "0.8", "kept": "black" if (a, b) in fixed else "tab:orange"}[style]
        ax.annotate("", xy=pos[b], xytext=pos[a],
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=1.4, shrinkA=22, shrinkB=22,
                                    linestyle="--" if style == "dropped" else "-",
                                    connectionstyle=f"arc3,rad={0.5 if same_column else 0.05}"))
    for n, (x, y) in pos.items():
        ax.text(x, y, f"{n}\n({cardinality[n]})", ha="center", va="center", fontsize=9,
                bbox=dict(boxstyle="round", fc="white", ec="tab:blue" if roles[n] == "effect" else "tab:green"))
    ax.set_xlim(-0.5, 1.5)
    ax.set_ylim(-height / 2, height / 2)
    ax.axis("off")
    ax.set_title(title + "\nblack: in the fixed graph too; orange: beyond it; dashed grey: fixed edge dropped",
                 fontsize=9)
    fig.tight_layout()
    return fig


def learn_structure(nodes_path: str | os.PathLike, states_path: str | os.PathLike, out_dir: str | os.PathLike, *,
                    structure: str, search: Mapping, bn: Mapping) -> tuple[dict, pd.DataFrame]:
    """Learn ``structure`` on the node table, write ``edges.csv`` and ``dag.png`` below
    ``out_dir``; return (metrics, edge table) for :func:`write_metrics`, which comes last."""
    table, roles, cardinality = read_node_table(nodes_path, states_path)
    network, metrics = evaluate(structure, table, roles, cardinality, search, bn)
    out_dir = Path(out_dir)
    edges = edge_table(network.edges, roles)
    write_text(edges.to_csv(index=False), out_dir / EDGES)
    title = (f"{structure}: {metrics['n_edges']} edges, {metrics['n_parameters']} parameters, "
             f"test log-likelihood {metrics['test_log_likelihood']:.3f} nats per row")
    write_figure(draw_dag(network.edges, network.cardinality, roles, title), out_dir / FIGURE, dpi=110)
    return metrics, edges


def write_metrics(metrics: Mapping, out_dir: str | os.PathLike) -> None:
    """``metrics.json``, written last: its presence says the structure is done."""
    write_text(json.dumps(dict(metrics), indent=1), Path(out_dir) / METRICS)


# --- the comparison -------------------------------------------------------------------

def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.1f}%"


def _list(edges) -> str:
    return ", ".join(f"{a} → {b}" for a, b in sorted(edges)) or "none"


def compare_structures(structure_dirs: Mapping[str, Path], states_path: str | os.PathLike) -> tuple[pd.DataFrame, str]:
    """(comparison table, structure.md) of the structures in ``structure_dirs`` (name -> folder)."""
    description = json.loads(required(states_path, "factor_nodes").read_text())["nodes"]
    roles = {n: d["role"] for n, d in description.items()}
    metrics = {name: json.loads(required(Path(d) / METRICS, f"learn_structure (bn.structure={name})").read_text())
               for name, d in structure_dirs.items()}
    edges = {name: {(r.source, r.target) for r in pd.read_csv(Path(d) / EDGES).itertuples()}
             for name, d in structure_dirs.items()}
    effect_nodes = nodes_with("effect", roles)
    rows = []
    for name, m in metrics.items():
        rows.append({"structure": name, "edges": m["n_edges"], "parameters": m["n_parameters"],
                     "test log-likelihood (nats/row)": round(m["test_log_likelihood"], 4),
                     **{f"{q} accuracy": m.get(f"accuracy.{q}") for q in ("effect", "object", "action")},
                     **{f"{n} accuracy": m.get(f"accuracy.effect.{n}") for n in effect_nodes},
                     "search seconds": m["search_seconds"], "edges imposed": m["n_imposed"]})
    table = pd.DataFrame(rows)
    shown = table.copy()
    for col in [c for c in shown.columns if c.endswith("accuracy")]:
        shown[col] = shown[col].map(_pct)

    fixed = set(fixed_edges(roles))
    any_metrics = next(iter(metrics.values()))
    lines = [
        "## Structure learning",
        "",
        f"The factored network: {len(roles)} nodes, fitted on {any_metrics['train_rows']} train rows, measured on "
        f"{any_metrics['test_rows']} test rows. `fixed` is the paper's graph over these nodes (every object node and "
        "the action a parent of every effect node). An accuracy is the share of test rows whose target nodes are all "
        "predicted right (the most probable joint state); an effect node's accuracy is that node alone, given the "
        "object and the action. Log-likelihood per test row, in nats (higher is better).",
        "",
        markdown_table(shown),
        "",
        "Nodes: " + "; ".join(f"`{n}` ({roles[n]}, {len(d['states'])} states): {d['meaning']}"
                              for n, d in description.items()) + ".",
        "",
    ]
    for name, found in edges.items():
        if name == "fixed":
            continue
        kept, dropped, added = found & fixed, fixed - found, found - fixed
        lines += [f"### {name}", "",
                  f"Of the fixed graph's {len(fixed)} edges the data support {len(kept)} and drop {len(dropped)}; "
                  f"{len(added)} edges are beyond it.", "",
                  f"- supported: {_list(kept)}", f"- dropped: {_list(dropped)}", f"- added: {_list(added)}", "",
                  "Parents of each node: " + "; ".join(
                      f"`{n}` ← {', '.join(sorted(a for a, b in found if b == n)) or '(none)'}" for n in roles) + ".",
                  ""]
    return table, "\n".join(lines)
