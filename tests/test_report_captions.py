"""The HTML report's pieces that need no Snakemake run: every caption in workflow/report/
renders as reStructuredText without a warning and cites only the paper's own numbers, and
the sweep heat map prints each point's value in its cell and frames the paper's point.
(tests/test_pipeline_smoke.py builds the smoke run's report and opens it in Chromium.)"""

import re
from pathlib import Path
from types import SimpleNamespace

import jinja2
import numpy as np
import pandas as pd
import pytest
from docutils.core import publish_parts

from aff.evaluate import figures
from aff.evaluate import paper_numbers as paper

CAPTIONS = sorted((Path(__file__).resolve().parents[1] / "workflow" / "report").glob("*.rst"))
SNAKEMAKE = SimpleNamespace(wildcards=SimpleNamespace(object_k="7", bottleneck="3", structure="hill_climb"),
                            config={"experiment": "smoke", "overrides": [], "study": None})
# the link targets Snakemake appends to every caption before rendering it (snakemake.report)
SNAKEMAKE_LINKS = "\n\n.. _Workflow: javascript:show_panel('workflow')\n.. _Statistics: javascript:show_panel('statistics')\n"


def _paper_percentages() -> set[str]:
    """Every fraction the paper prints, as the captions write it (one decimal, or none)."""
    def fractions(value):
        if isinstance(value, dict):
            for v in value.values():
                yield from fractions(v)
        elif isinstance(value, float) and 0 < value <= 1:
            yield value

    tables = (paper.TABLE1, paper.TABLE2_SVM, paper.TABLE2_BN, paper.TABLE3, paper.TABLE4, paper.TABLE5_BN)
    return {f"{100 * v:.{digits}f}%" for t in tables for v in fractions(t) for digits in (0, 1)}


def test_there_are_captions():
    assert {"table1.rst", "latent_space.rst", "sweep_heatmap.rst", "workflow.rst"} <= {p.name for p in CAPTIONS}


@pytest.mark.parametrize("caption", CAPTIONS, ids=lambda p: p.name)
def test_caption_renders_without_a_warning(caption):
    text = jinja2.Environment().from_string(caption.read_text() + SNAKEMAKE_LINKS).render(snakemake=SNAKEMAKE)
    # halt_level 2: a docutils warning (a broken reference, a bad inline markup) raises
    html = publish_parts(text, writer="html", settings_overrides={"halt_level": 2, "report_level": 2})["body"]
    assert html.strip()


@pytest.mark.parametrize("caption", CAPTIONS, ids=lambda p: p.name)
def test_caption_links_to_no_panel_of_snakemakes_old_report(caption):
    """Snakemake still appends these targets, but the report of Snakemake 9 has no show_panel: a click
    on them only raised a ReferenceError (its menu opens the panels)."""
    text = jinja2.Environment().from_string(caption.read_text() + SNAKEMAKE_LINKS).render(snakemake=SNAKEMAKE)
    html = publish_parts(text, writer="html", settings_overrides={"report_level": 4})["body"]
    assert "javascript:" not in html


@pytest.mark.parametrize("caption", CAPTIONS, ids=lambda p: p.name)
def test_caption_cites_only_the_papers_numbers(caption):
    cited = set(re.findall(r"\d+(?:\.\d+)?%", caption.read_text()))
    assert cited <= _paper_percentages(), f"{caption.name} cites {cited - _paper_percentages()}, not in paper_numbers"


def test_a_caption_citing_a_wrong_number_would_be_caught():
    assert "70.3%" in _paper_percentages() and "70.4%" not in _paper_percentages()


def _drawn(monkeypatch, values, reference, **kwargs):
    saved = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: saved.append(fig))
    figures.sweep_heatmap(values, "network effect accuracy", reference, "unused.png", **kwargs)
    (fig,) = saved
    return fig.axes[0]


def test_heatmap_prints_each_value_in_its_cell_and_frames_the_reference(monkeypatch):
    values = pd.DataFrame({"object_k": [5, 5, 7, 7], "bottleneck": [2, 3, 2, 3],
                           "value": [0.5, 0.625, np.nan, 0.791]})
    ax = _drawn(monkeypatch, values, (7, 3), paper_value=0.703)
    # rows object K 5, 7 (top to bottom), columns bottleneck 2, 3
    cells = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in ax.texts}
    assert cells == {(0, 0): "50.0%", (0, 1): "62.5%", (1, 0): "n/a", (1, 1): "79.1%"}
    (frame,) = [p for p in ax.patches if isinstance(p, figures.plt.Rectangle) and not p.get_fill()]
    assert frame.get_xy() == (0.5, 0.5)  # the cell of row 1 (K = 7), column 1 (bottleneck 3)
    assert "paper 70.3%" in ax.get_title() and "K = 7, bottleneck = 3" in ax.get_title()


def test_heatmap_without_the_reference_on_the_grid_frames_nothing(monkeypatch):
    values = pd.DataFrame({"object_k": [5, 9], "bottleneck": [2, 2], "value": [0.1234, 0.5]})
    ax = _drawn(monkeypatch, values, (7, 3), percent=False)
    assert sorted(t.get_text() for t in ax.texts) == ["0.123", "0.500"]
    assert not [p for p in ax.patches if isinstance(p, figures.plt.Rectangle) and not p.get_fill()]
