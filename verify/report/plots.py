"""The report's figures (matplotlib, Agg backend), as PNG bytes.

``library_figure``: one target's small multiples, one panel per operation: the normwise error in
eps against θ on log–log axes, its points and their moving maximum over bins of log θ per
dtype, the exemplary implementation's moving maximum in black as the floor (θ = 0 and θ below
1e-17 on the left edge); NaN/inf outputs are crosses and valid but non-principal ones triangles
along the top edge; the dashed line is the threshold; red dotted lines mark the target's
defect onsets.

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
SMALL_DPI = 60  # the per-library small multiples
SMALL_PALETTE = 32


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


def png(fig, dpi: int = DPI, palette: int | None = None) -> bytes:
    """The figure as PNG; ``palette``: quantised to that many colours (a third of the bytes
    for line plots, which the one HTML page embeds by the hundred)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    _plt().close(fig)
    if palette is None:
        return buf.getvalue()
    from PIL import Image

    buf.seek(0)
    img = Image.open(buf).convert("RGB").quantize(colors=palette,
                                                  method=Image.Quantize.MEDIANCUT)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return out.getvalue()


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


# --- one library: small multiples ----------------------------------------------------------------

DTYPE_COLOUR = {"float64": "#1f77b4", "float32": "#ff7f0e"}
X_LO, X_HI = 1e-17, 20.0  # θ below X_LO (0 and the tiny regime) is drawn at the left edge
MAX_POINTS = 300  # per series: a figure stays small and quick


def thin(s: dict) -> dict:
    """Cut a series to the points a small panel needs: every failing or non-principal point,
    then the largest errors and an even spread of the rest (MAX_POINTS in all)."""
    n = s["theta"].size
    if n <= MAX_POINTS:
        return s
    keep = np.zeros(n, dtype=bool)
    keep |= s["bad"] | s["other"]
    order = np.argsort(-np.where(s["good"], s["err"], -1.0))
    keep[order[: MAX_POINTS // 4]] = True
    keep[np.linspace(0, n - 1, MAX_POINTS // 2).astype(int)] = True
    return {k: (v[keep] if isinstance(v, np.ndarray) and v.shape[:1] == (n,) else v)
            for k, v in s.items()}


def library_figure(title: str, panels: list[tuple[str, dict, dict, list]]):
    """``panels``: [(op key, {dtype: series}, {dtype: exemplary series}, onsets θ), …]: one
    small panel per operation, the library's points and moving maximum per dtype, the floor's
    moving maximum in black, defect onsets as red dotted lines."""
    plt = _plt()
    n = max(1, len(panels))
    ncol = min(6, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.1 * ncol, 1.6 * nrow + 0.4),
                             squeeze=False)
    for k, (key, series, floor, onsets) in enumerate(panels):
        ax = axes[k // ncol][k % ncol]
        top = THRESHOLD_EPS * 4
        for s in series.values():
            if np.any(s["good"]):
                top = max(top, float(np.max(s["err"][s["good"]])))
        top = min(10.0 ** math.ceil(math.log10(top * 2)), Y_CEILING * 10)
        for dt, s in floor.items():
            good = s["good"]
            x = np.clip(s["theta"][good], X_LO, X_HI)
            mx, my = _moving_max(x, s["err"][good], X_LO, X_HI, 1)
            ax.plot(mx, my, color=FLOOR_COLOUR, lw=1.0, drawstyle="steps-mid",
                    ls="-" if dt == "float64" else "--")
        for dt, s in series.items():
            c = DTYPE_COLOUR.get(dt, "grey")
            good = s["good"]
            x = np.clip(s["theta"], X_LO, X_HI)
            ax.scatter(x[good], s["err"][good], s=2, color=c, alpha=0.35, linewidths=0,
                       rasterized=True)
            mx, my = _moving_max(x[good], s["err"][good], X_LO, X_HI, 1)
            ax.plot(mx, my, color=c, lw=1.0, drawstyle="steps-mid")
            for mask, marker in ((s["bad"], "x"), (s["other"], "^")):
                if np.any(mask):
                    ax.scatter(x[mask], np.full(int(mask.sum()), top / 1.6), marker=marker,
                               color=c, s=12)
        for th in onsets:
            if th and th > 0:
                ax.axvline(min(max(th, X_LO), X_HI), color="#d00000", lw=0.9, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(X_LO / 2, X_HI)
        ax.set_ylim(Y_FLOOR / 1.5, top)
        ax.axhline(THRESHOLD_EPS, color="grey", lw=0.6, ls="--")
        ax.set_xticks([1e-16, 1e-8, 1])
        if k + ncol < len(panels):  # a panel below: the x labels there
            ax.tick_params(labelbottom=False)
        ax.set_title(key, fontsize=8, pad=2)
        ax.tick_params(labelsize=6, length=2, pad=1)
        _plain_log_axes(ax)
    for k in range(len(panels), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    fig.suptitle(f"{title}: error (eps) against θ", fontsize=9)
    fig.subplots_adjust(left=0.06, right=0.99, top=1 - 0.45 / (1.6 * nrow + 0.4) - 0.02,
                        bottom=0.08 if nrow > 1 else 0.14, hspace=0.45, wspace=0.25)
    return fig
