"""Fixtures shared by the unit tests."""

from pathlib import Path

import pytest

from lce_cli.post import plots


@pytest.fixture
def captured(monkeypatch):
    """File name, titles, axis labels and legend entries of every figure the plots save."""
    texts: list[dict] = []
    save = plots._save

    def record(figure, target):
        axes = figure.get_axes()
        legends = [ax.get_legend() for ax in axes if ax.get_legend()] + list(figure.legends)
        texts.append({
            "file": Path(target).name,
            "titles": [ax.get_title() for ax in axes] + [figure.get_suptitle()],
            "xlabels": [ax.get_xlabel() for ax in axes],
            "ylabels": [ax.get_ylabel() for ax in axes],
            "legend": [t.get_text() for legend in legends for t in legend.get_texts()],
        })
        return save(figure, target)

    monkeypatch.setenv(plots.PROCESSES_ENV, "1")  # figures inspected in this process
    monkeypatch.setattr(plots, "_save", record)
    return texts
