"""Plots of worst-case epochs with matplotlib (PNG and SVG, byte-stable across runs)."""

from __future__ import annotations

import base64
import binascii
import hashlib
from pathlib import Path

__all__ = ["epoch_plots", "integer_ticks"]


def pyplot_module():
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "verifier"
    import matplotlib.pyplot as plt
    return plt


def integer_ticks(ax, x: bool = True, y: bool = True) -> None:
    """Ticks at whole numbers only on the axes that count (robots, epochs, configurations):
    a small n would otherwise get ticks such as 1.5 robots. An axis spanning less than two
    units (one n) is widened to two around its middle, where the locator finds whole numbers."""
    from matplotlib.ticker import MaxNLocator
    for wanted, axis, limits in ((x, ax.xaxis, ax.set_xlim), (y, ax.yaxis, ax.set_ylim)):
        if wanted:
            lo, hi = axis.get_view_interval()
            if hi - lo < 2:
                middle = (lo + hi) / 2
                limits(middle - 1, middle + 1)
            axis.set_major_locator(MaxNLocator(integer=True))


def save_figure(fig, directory: Path, stem: str) -> list[str]:
    names = []
    for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        fig.savefig(directory / f"{stem}.{ext}", metadata=meta, dpi=100)
        names.append(f"{stem}.{ext}")
    return names


def figures_of(result) -> list[dict]:
    """What the epoch plots show, as plain data: every number and text :func:`draw_figures` puts on
    them, so that this (with matplotlib's version and this file) is their cache key."""
    from ..models.epochs import bounds
    rows = [r for r in result.per_n if r["worst_epochs"] is not None]
    ns = [r["n"] for r in rows]
    figures = [{"stem": "epochs", "ns": ns, "worst": [r["worst_epochs"] for r in rows],
                "paper": [bounds(n)["paper"] for n in ns], "later_2n": [bounds(n)["later_2n"] for n in ns],
                "lower": [bounds(n)["lower_n_over_2"] for n in ns],
                "fsync": [[r["n"], r["fsync_worst_rounds"]] for r in rows if r["fsync_worst_rounds"] is not None],
                "title": f"{result.table.name}: worst-case epochs under {result.scheduler.upper()}"}]
    if result.epochs_distribution:
        keys = sorted(result.epochs_distribution)
        classes = "translation and mirror" if result.mirror_reduced else "translation"
        figures.append({"stem": "epochs-distribution", "keys": keys,
                        "counts": [result.epochs_distribution[k] for k in keys],
                        "title": f"n = {ns[-1]}: {sum(result.epochs_distribution.values())} initial "
                                 f"configurations (up to {classes})"})
    return figures


def draw_figures(figures: list[dict], directory: Path) -> list[str]:
    """Draw :func:`figures_of`'s plots into ``directory`` in matplotlib's default style (a
    matplotlibrc does not change the report); return the file names."""
    import matplotlib
    plt = pyplot_module()
    names = []
    with plt.style.context("default"), matplotlib.rc_context({"svg.hashsalt": "verifier"}):
        for spec in figures:
            fig, ax = plt.subplots(figsize=(6, 4))
            (_epochs if spec["stem"] == "epochs" else _distribution)(ax, spec)
            names += save_figure(fig, directory, spec["stem"])
            plt.close(fig)
    return names


def _epochs(ax, spec: dict) -> None:
    ns = spec["ns"]
    ax.plot(ns, spec["worst"], "o-", label="worst case (exact)")
    ax.plot(ns, spec["paper"], "--", label="5/2 (n+1), Theorem 4")
    ax.plot(ns, spec["later_2n"], ":", label="2n, later work")
    ax.plot(ns, spec["lower"], "-.", label="n/2, Theorem 3's argument")
    if spec["fsync"]:
        ax.plot(*zip(*spec["fsync"]), "x", label="FSYNC worst rounds")
    ax.set_xlabel("robots n")
    ax.set_ylabel("epochs")
    ax.set_title(spec["title"])
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    integer_ticks(ax)


def _distribution(ax, spec: dict) -> None:
    ax.bar(spec["keys"], spec["counts"])
    ax.set_xlabel("worst-case epochs of the initial configuration")
    ax.set_ylabel("initial configurations")
    ax.set_title(spec["title"], fontsize=10)
    ax.set_xticks(spec["keys"])
    integer_ticks(ax, x=False)


def _plots_key(figures: list[dict]) -> str:
    """The cache key of the plots of ``figures``: their data, matplotlib's version and this
    file's source (which draws them)."""
    from importlib import metadata

    from ..cache import key
    return key("plots", {"figures": figures, "matplotlib": metadata.version("matplotlib"),
                         "source": hashlib.sha256(Path(__file__).read_bytes()).hexdigest()})


def epoch_plots(result, directory: Path) -> list[str]:
    """Worst-case epochs against n with the three bounds, and the distribution at the largest n.

    The files are taken from :mod:`verifier.cache` when the same plots were drawn before
    (then matplotlib is not imported: it and the drawing take most of a small check's
    start-up); otherwise drawn and stored there. Either way the bytes are those drawing gives.
    """
    from ..cache import load, store
    figures = figures_of(result)
    digest = _plots_key(figures)
    files = _cached_files(load("plots", digest), figures)
    if files is None:
        names = draw_figures(figures, directory)
        store("plots", digest, [[name, base64.b64encode((directory / name).read_bytes()).decode("ascii")]
                                for name in names])
        return names
    for name, data in files:
        (directory / name).write_bytes(data)
    return [name for name, _ in files]


def _cached_files(value, figures: list[dict]) -> list[tuple[str, bytes]] | None:
    """The files of a cache entry's ``value`` (``[[name, base64], ...]``), or ``None`` if it is
    not the list of files :func:`draw_figures` writes for ``figures``."""
    try:
        files = [(name, base64.b64decode(data, validate=True)) for name, data in value]
    except (TypeError, ValueError, binascii.Error):  # None (no entry), or not an entry of ours
        return None
    expected = [f"{spec['stem']}.{ext}" for spec in figures for ext in ("png", "svg")]
    return files if [name for name, _ in files] == expected else None
