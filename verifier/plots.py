"""Plots of worst-case epochs with matplotlib (PNG and SVG, byte-stable across runs)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["epoch_plots", "integer_ticks"]


def _pyplot():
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


def _save(fig, directory: Path, stem: str) -> list[str]:
    names = []
    for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        fig.savefig(directory / f"{stem}.{ext}", metadata=meta, dpi=100)
        names.append(f"{stem}.{ext}")
    return names


def epoch_plots(result, directory: Path) -> list[str]:
    """Worst-case epochs against n with the three bounds, and the distribution at the largest n."""
    from .epochs import bounds
    plt = _pyplot()
    rows = [r for r in result.per_n if r["worst_epochs"] is not None]
    ns = [r["n"] for r in rows]
    names = []
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ns, [r["worst_epochs"] for r in rows], "o-", label="worst case (exact)")
    ax.plot(ns, [bounds(n)["paper"] for n in ns], "--", label="5/2 (n+1), Theorem 4")
    ax.plot(ns, [bounds(n)["later_2n"] for n in ns], ":", label="2n, later work")
    ax.plot(ns, [bounds(n)["lower_n_over_2"] for n in ns], "-.", label="n/2, Theorem 3's argument")
    fsync = [(r["n"], r["fsync_worst_rounds"]) for r in rows if r["fsync_worst_rounds"] is not None]
    if fsync:
        ax.plot(*zip(*fsync), "x", label="FSYNC worst rounds")
    ax.set_xlabel("robots n")
    ax.set_ylabel("epochs")
    ax.set_title(f"{result.table.name}: worst-case epochs under {result.scheduler.upper()}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    integer_ticks(ax)
    names += _save(fig, directory, "epochs")
    plt.close(fig)
    if result.epochs_distribution:
        fig, ax = plt.subplots(figsize=(6, 4))
        keys = sorted(result.epochs_distribution)
        ax.bar(keys, [result.epochs_distribution[k] for k in keys])
        ax.set_xlabel("worst-case epochs of the initial configuration")
        ax.set_ylabel("initial configurations")
        classes = "translation and mirror" if result.mirror_reduced else "translation"
        ax.set_title(f"n = {ns[-1]}: {sum(result.epochs_distribution.values())} initial configurations "
                     f"(up to {classes})", fontsize=10)
        ax.set_xticks(keys)
        integer_ticks(ax, x=False)
        names += _save(fig, directory, "epochs-distribution")
        plt.close(fig)
    return names
