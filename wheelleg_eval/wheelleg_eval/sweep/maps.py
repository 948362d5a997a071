"""Pictures of a study's results (matplotlib, Agg backend; PNG beside the table):

- :func:`outcome_map` over two parameters. One case per cell (e.g. the jump envelope,
  speed x wheel clearance): the cell's colour is its outcome (cleared, short, rejected,
  fell, error) and its text the clearance margin [cm] of its worst jump; several cases
  per cell (e.g. over seeds): the share that passes of the cases judged, coloured red to
  green, with k/n, and how many the planner rejected (grey: all of them).
- :func:`distributions`: histograms of the main figures over all cases (e.g. a noise-seed
  study), with the pass rate.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from wheelleg_eval.sweep.study import Study, finite  # noqa: E402

#: Outcomes in map order, and their colours (the path scenario's beside the jumps').
OUTCOMES = ("cleared", "short", "rejected", "fell", "error")
COLOURS = ("#4caf50", "#ffb300", "#9e9e9e", "#e53935", "#212121")
SAME_COLOUR = {"completed": "cleared", "touched": "short", "stopped": "rejected"}
#: A map over one parameter is drawn for at most this many values.
MAX_STRIP = 40
#: Figures whose distributions are drawn (when the study has them).
DISTRIBUTED = ("jump1_clearance", "jump2_clearance", "min_clearance_ratio", "max_pitch",
               "max_roll", "speed_error_rms", "height_error_rms", "cross_track_median",
               "cross_track_max", "lap2_odometry_error")


def _sorted_values(values: Sequence[Any]) -> list[Any]:
    unique = list(dict.fromkeys(values))
    try:
        return sorted(unique)
    except TypeError:
        return unique


def _label(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _worst_margin(row: dict[str, Any]) -> float:
    margins = [v for k, v in row.items() if k.endswith("_margin") and finite(v)]
    return min(margins) if margins else math.nan


def outcome_map(rows: list[dict[str, Any]], x: str, y: str | None, path: Path,
                title: str = "") -> Path:
    """The map of ``rows`` over parameters ``x`` and ``y`` (None: one strip over x),
    written to ``path``."""
    xs = _sorted_values([r[x] for r in rows])
    ys = _sorted_values([r[y] for r in rows]) if y else [""]
    cells: dict[tuple[int, int], list[dict[str, Any]]] = {}
    for row in rows:
        cells.setdefault((xs.index(row[x]), ys.index(row[y]) if y else 0), []).append(row)
    several = any(len(c) > 1 for c in cells.values())
    grid = [[math.nan] * len(xs) for _ in ys]
    fig, ax = plt.subplots(figsize=(max(5.0, 2.5 + 0.75 * len(xs)),
                                    max(3.0, 1.2 + 0.5 * len(ys))))
    for (i, j), chosen in cells.items():
        if several:  # the share that passes of those judged; rejected ones apart
            passed = sum(r["status"] == "pass" for r in chosen)
            rejected = sum(r["status"] == "rejected" for r in chosen)
            judged = len(chosen) - rejected
            grid[j][i] = passed / judged if judged else math.nan
            text = f"{passed}/{judged}" if judged else ""
            if rejected:
                text += f"{chr(10) if judged else ''}{rejected} R"
        else:
            row = chosen[0]
            outcome = SAME_COLOUR.get(row["outcome"], row["outcome"])
            grid[j][i] = OUTCOMES.index(outcome) if outcome in OUTCOMES else 4
            margin = _worst_margin(row)
            text = (f"{margin * 100:+.1f}" if outcome in ("cleared", "short")
                    and finite(margin) else row["outcome"][0].upper())
        ax.text(i, j, text, ha="center", va="center", fontsize=7,
                color="white" if not several and grid[j][i] >= 3 else "black")
    if several:
        cmap = matplotlib.colormaps["RdYlGn"].with_extremes(bad=COLOURS[2])
        image = ax.imshow(grid, origin="lower", cmap=cmap, vmin=0.0, vmax=1.0,
                          aspect="auto")
        fig.colorbar(image, ax=ax, label="share that passes (R: rejected, grey: all)")
    else:
        ax.imshow(grid, origin="lower", cmap=ListedColormap(COLOURS), vmin=-0.5,
                  vmax=len(OUTCOMES) - 0.5, aspect="auto")
        names = {o: " / ".join([o] + [k for k, v in SAME_COLOUR.items() if v == o])
                 for o in OUTCOMES}
        ax.legend(handles=[Patch(color=c, label=names[o]) for o, c in zip(OUTCOMES, COLOURS)],
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
                  title="text: worst margin [cm]", title_fontsize=7)
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs], fontsize=7,
                  rotation=45 if len(xs) > 8 else 0)
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys], fontsize=7)
    ax.set_xlabel(x)
    ax.set_ylabel(y or "")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def distributions(rows: list[dict[str, Any]], path: Path, title: str = "") -> Path | None:
    """Histograms of the :data:`DISTRIBUTED` figures of ``rows`` (those with at least
    two finite values), written to ``path``; None if there are none."""
    chosen = [(name, [r[name] for r in rows if finite(r.get(name))]) for name in DISTRIBUTED]
    chosen = [(name, values) for name, values in chosen if len(values) >= 2]
    if not chosen:
        return None
    columns = min(4, len(chosen))
    lines = -(-len(chosen) // columns)
    fig, axes = plt.subplots(lines, columns, figsize=(3.2 * columns, 2.6 * lines),
                             squeeze=False)
    for ax in axes.flat[len(chosen):]:
        ax.set_visible(False)
    for ax, (name, values) in zip(axes.flat, chosen):
        ax.hist(values, bins=min(40, max(5, len(values) // 10)), color="#1976d2")
        ax.set_title(f"{name}\nmedian {sorted(values)[len(values) // 2]:.4g}", fontsize=8)
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.xaxis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=7)
    passed = sum(r["status"] == "pass" for r in rows)
    fig.suptitle(f"{title}: {len(rows)} cases, {passed} pass "
                 f"({100.0 * passed / len(rows):.1f} %)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_maps(study: Study, rows: list[dict[str, Any]], folder: Path) -> list[Path]:
    """Every picture of ``study`` from its ``rows`` into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    axes = study.default_map_axes()
    if axes and axes[1] is None and len({r[axes[0]] for r in rows}) > MAX_STRIP:
        axes = None  # one axis of many values (seeds): the distributions show it
    if axes and rows:
        written.append(outcome_map(rows, axes[0], axes[1], folder / "map.png",
                                   f"{study.name}: {study.scenario} scenario"))
    if len(rows) >= 2:
        path = distributions(rows, folder / "distributions.png", study.name)
        if path is not None:
            written.append(path)
    return written
