"""Plotting helpers (matplotlib).

The library leaves the backend to its user (matplotlib falls back to Agg where
there is no display); the ``fricomp`` command line picks Agg for itself.
"""

from __future__ import annotations

import matplotlib.pyplot as plt

__all__ = ["plt", "plot_response", "save"]


def plot_response(result, ax=None, label=None, reference=True):
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    if reference:
        ax.plot(result.t, result.reference, "k--", lw=1, label="reference")
    ax.plot(result.t, result.velocity, lw=1.2, label=label or result.controller)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("velocity [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return ax


def save(fig, path) -> None:
    """Save and close a figure (written to a temporary name first, then renamed)."""
    import os

    tmp = str(path) + ".tmp.png"
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    os.replace(tmp, path)
    plt.close(fig)
