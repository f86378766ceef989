"""The report's figures (matplotlib, Agg backend), as PNG bytes.

``error_figure``: per operation, the normwise error in eps against θ on log–log axes, one series
per target (its points and their moving maximum over bins of log θ), the exemplary
implementation drawn in black as the floor; θ = 0 and θ below 1e-16 (subnormal, tiny) get
their own narrow panels so the 1e-16 … 4π range stays readable; NaN/inf outputs are crosses
and valid but non-principal ones triangles along the top edge; the dashed line is the
threshold. One row per dtype.

``speed_accuracy_figure``: per dtype, x = throughput (points/s), y = the worst normwise error
over the case's regimes, one marker per operation, one colour per target.
"""

from __future__ import annotations

import io
import math

import numpy as np

from verify.metrics import Failure, Flag
from verify.report.findings import THRESHOLD_EPS

FLOOR_COLOUR = "black"
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#17becf", "#bcbd22", "#7f7f7f")
Y_FLOOR = 1e-2  # errors below are drawn on the bottom edge
Y_CEILING = 1e17  # and errors above (a wrong answer of order 1, in eps) at this height
TINY_EDGE = 1e-16
DPI = 80


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _plain_log_axes(ax) -> None:
    """Decade ticks labelled 1e-8 (no mathtext: much faster), no minor ticks."""
    from matplotlib.ticker import FuncFormatter, NullLocator

    fmt = FuncFormatter(lambda v, _: "0" if v <= 0 else
                        ("1" if round(math.log10(v)) == 0 else f"1e{round(math.log10(v))}"))
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_minor_locator(NullLocator())
        if axis.get_scale() == "log":
            axis.set_major_formatter(fmt)


def colours(names: list[str]) -> dict[str, str]:
    out, k = {}, 0
    for nm in names:
        if nm == "exemplary":
            out[nm] = FLOOR_COLOUR
        else:
            out[nm] = COLOURS[k % len(COLOURS)]
            k += 1
    return out


def png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    _plt().close(fig)
    return buf.getvalue()


def _moving_max(x: np.ndarray, y: np.ndarray, lo: float, hi: float, per_decade: float):
    """(bin centre, max) over bins of log10 x between lo and hi."""
    if x.size == 0:
        return np.array([]), np.array([])
    edges = np.arange(math.log10(lo), math.log10(hi) + 1 / per_decade, 1 / per_decade)
    k = np.clip(np.digitize(np.log10(x), edges) - 1, 0, len(edges) - 2)
    cx, cy = [], []
    for b in np.unique(k):
        sel = k == b
        cx.append(10 ** ((edges[b] + edges[b + 1]) / 2))
        cy.append(np.max(y[sel]))
    return np.array(cx), np.array(cy)


PI_LO = 1.2246467991473532e-16  # π − float64(π)


def series_of(cr, theta: np.ndarray) -> dict:
    """Per-point arrays of one case for plotting."""
    e = cr.errors
    ok = e.failure == Failure.OK
    other = ((e.flags & Flag.OTHER_BRANCH) != 0) & ((e.flags & Flag.BRANCH_CUT) == 0)
    bad = (e.failure == Failure.NAN) | (e.failure == Failure.INF)
    good = ok & ~other & np.isfinite(e.normwise)
    near_pi = np.asarray(cr.samples.regimes, dtype=object) == "near_pi"
    err = np.clip(np.nan_to_num(e.normwise, nan=0.0, posinf=Y_CEILING), Y_FLOOR, Y_CEILING)
    return {"theta": theta, "err": err,
            "good": good, "bad": bad, "other": other, "near_pi": near_pi,
            "pi_offset": np.abs((theta - math.pi) - PI_LO)}


# (title, width, x of each point, which points, x range or None for the θ = 0 strip)
def _panels(s: dict):
    th = s["theta"]
    jitter = (np.arange(th.size) % 7) / 7 * 0.6 + 0.2
    off = np.maximum(s["pi_offset"], 1e-17)
    return (
        ("θ = 0", 0.35, jitter, th == 0, None),
        ("0 < θ < 1e-16", 1.3, th, (th > 0) & (th < TINY_EDGE), (3e-324, TINY_EDGE, 0.25)),
        ("θ", 4.6, th, th >= TINY_EDGE, (TINY_EDGE, 20.0, 4)),
        ("near π: |θ − π|", 1.6, off, s["near_pi"], (1e-17, 1e-2, 2)),
    )


def error_figure(title: str, rows: dict[str, list[tuple[str, dict]]], colour: dict[str, str]):
    """``rows``: dtype → [(target name, series_of(...)), …]."""
    plt = _plt()
    dtypes = [d for d in ("float64", "float32") if rows.get(d)]
    widths = [p[1] for p in _panels(rows[dtypes[0]][0][1])]
    fig, axes = plt.subplots(len(dtypes), len(widths), figsize=(12, 3.1 * len(dtypes)),
                             squeeze=False, sharey="row",
                             gridspec_kw={"width_ratios": widths, "wspace": 0.05})
    for r, dt in enumerate(dtypes):
        series = rows[dt]
        top = max([THRESHOLD_EPS * 4] + [float(np.max(s["err"][s["good"]]))
                                         for _, s in series if np.any(s["good"])])
        top = min(10.0 ** math.ceil(math.log10(top * 2)), Y_CEILING * 10)
        for name, s in series:
            c = colour[name]
            floor = name == "exemplary"
            lw = 1.8 if floor else 1.1
            kw = dict(s=4 if not floor else 3, color=c, alpha=0.35 if not floor else 0.5,
                      linewidths=0)
            for k, (_, _, x, sel, rng) in enumerate(_panels(s)):
                ax = axes[r][k]
                good = sel & s["good"]
                ax.scatter(x[good], s["err"][good], **kw)
                if rng is None:
                    if np.any(good):
                        ax.plot([0, 1], [s["err"][good].max()] * 2, color=c, lw=lw)
                else:
                    mx, my = _moving_max(x[good], s["err"][good], max(rng[0], 5e-324),
                                         rng[1], rng[2])
                    ax.plot(mx, my, color=c, lw=lw, drawstyle="steps-mid",
                            label=(f"{name} (floor)" if floor else name) if k == 2 else None)
                for mask, marker in ((s["bad"], "x"), (s["other"], "^")):
                    m = sel & mask
                    if np.any(m):
                        ax.scatter(x[m], np.full(int(m.sum()), top / 1.6), marker=marker,
                                   color=c, s=22)
        for k, (label, _, _, _, rng) in enumerate(_panels(series[0][1])):
            ax = axes[r][k]
            ax.set_yscale("log")
            ax.set_ylim(Y_FLOOR / 1.5, top)
            ax.axhline(THRESHOLD_EPS, color="grey", lw=0.8, ls="--")
            ax.grid(True, which="major", lw=0.3, alpha=0.6)
            if rng is None:
                ax.set_xlim(0, 1)
                ax.set_xticks([0.5], ["0"])
            else:
                ax.set_xscale("log")
                ax.set_xlim(rng[0], rng[1])
            if k == 1:
                ax.set_xticks([1e-300, 1e-200, 1e-100])
            if k == 3:
                ax.set_xticks([1e-16, 1e-12, 1e-8, 1e-4])
            if k == 2:
                ax.axvline(math.pi, color="grey", lw=0.5, ls=":")
                ax.axvline(2 * math.pi, color="grey", lw=0.5, ls=":")
            if k > 0:
                ax.tick_params(axis="y", left=False, labelleft=False)
            if r == len(dtypes) - 1:
                ax.set_xlabel(label, fontsize=8)
            _plain_log_axes(ax)
        axes[r][0].set_ylabel(f"{dt}: error (eps)")
        if r == 0:
            axes[r][2].legend(loc="upper left", fontsize=7, ncol=2, framealpha=0.8)
    fig.suptitle(title + "  (× NaN/inf, ▲ non-principal; dashed: "
                 f"{THRESHOLD_EPS:g} eps)", fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.99, top=0.9, bottom=0.14)
    return fig


def speed_accuracy_figure(points: dict[str, list[tuple[str, float, float]]],
                          colour: dict[str, str]):
    """``points``: dtype → [(target, points/s, max error eps), …]."""
    plt = _plt()
    dtypes = [d for d in ("float64", "float32") if points.get(d)]
    fig, axes = plt.subplots(1, max(1, len(dtypes)), figsize=(5.2 * max(1, len(dtypes)), 4),
                             squeeze=False)
    for ax, dt in zip(axes[0], dtypes):
        seen = set()
        for name, x, y in points[dt]:
            if not (x and x > 0):
                continue
            ax.scatter([x], [max(y, Y_FLOOR)], color=colour.get(name, "grey"), s=14,
                       alpha=0.75, label=None if name in seen else name, linewidths=0)
            seen.add(name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.axhline(THRESHOLD_EPS, color="grey", lw=0.8, ls="--")
        ax.set_xlabel("throughput (points/s, batched)")
        ax.set_ylabel("worst error over regimes (eps)")
        ax.set_title(f"speed vs accuracy, {dt} (one marker per operation)", fontsize=9)
        ax.grid(True, lw=0.3, alpha=0.6)
        _plain_log_axes(ax)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
