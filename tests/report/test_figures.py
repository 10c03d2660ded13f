"""The report's own figures: printed vs corrected, every axis with its quantity and unit."""

from __future__ import annotations

import re

import pytest

from pendulab.report.figures import FIGURES, png

UNIT = re.compile(r"\((?:[^()]+)\)\s*$")  # "time (ms)", "Im z (–)"


@pytest.mark.parametrize("seed", sorted(FIGURES))
def test_every_axis_names_its_quantity_and_unit(seed):
    fn, caption = FIGURES[seed]
    fig = fn()
    assert caption
    axes = fig.get_axes()
    assert axes
    for ax in axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert UNIT.search(label), (seed, label)
        assert ax.get_legend() is not None or ax.get_title()  # printed and computed are told apart
    data = png(fig)
    assert data.startswith(b"\x89PNG") and len(data) > 5_000


def test_the_published_value_is_drawn():
    """000's figure marks Table 8's printed peak, 16.26 % at 10 ms, where Table 8 puts it."""
    import numpy as np

    fig = FIGURES["000"][0]()
    ax = fig.get_axes()[0]
    points = np.vstack([c.get_offsets() for c in ax.collections if len(c.get_offsets())])
    assert any(np.allclose(p, [10.0, 1.1626]) for p in points)
