"""Plots of the interactive experiment (experiments/interactive.py): the robot's requests over
time beside its belief. Matplotlib, Agg backend; every function writes one PNG and returns its path."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .runs import RunResult, behavior_name, periods  # noqa: E402

REASON_COLORS = {1: "tab:purple", 2: "tab:orange", 3: "tab:red"}
REASON_NAMES = {1: "unfamiliar", 2: "ambiguous", 3: "contradicted"}


def _rolling(x: np.ndarray, n: int) -> np.ndarray:
    if len(x) == 0:
        return x
    kernel = np.ones(n) / n
    return np.convolve(np.asarray(x, dtype=float), kernel, mode="same")


def asks_beside_belief(results: Mapping[str, RunResult], path: Path, title: str) -> Path:
    """Top: Bel (preferences: the prior P(B); policies: Bel of the behavior the user wants, averaged
    over 1 s) for each gate's run. Below, one panel per gate: its ask rate over 1 s windows, and a
    mark per asking tick, coloured by its reason."""
    gates = list(results)
    fig, axes = plt.subplots(len(gates) + 1, 1, figsize=(10, 2.0 + 1.6 * len(gates)), sharex=True)
    first = results[gates[0]]
    rate = float(first.spec["rate_hz"])
    policy = first.spec["teacher"]["kind"] == "policy"
    ax = axes[0]
    for g, r in results.items():
        t = np.asarray(r.log["time"])
        if policy:
            belief = np.asarray(r.log["belief"])
            intended = np.clip(np.asarray(r.log["intended"]), 0, belief.shape[1] - 1)
            ax.plot(t, _rolling(belief[np.arange(len(t)), intended], int(rate)), lw=1.0, label=f"{g}: Bel(wanted)")
        else:
            prior = np.asarray(r.log["prior"])
            for j in range(prior.shape[1]):
                ax.plot(t, prior[:, j], lw=1.0, ls=("-", "--", ":")[gates.index(g) % 3],
                        label=f"{g}: P({behavior_name(j)})")
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("Bel")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7)
    ax.set_title(title)
    for ax, g in zip(axes[1:], gates):
        r = results[g]
        t = np.asarray(r.log["time"])
        asked = np.asarray(r.log.get("asked", np.zeros(len(t))), dtype=float)
        reason = np.asarray(r.log.get("ask_reason", np.zeros(len(t))), dtype=int)
        ax.plot(t, _rolling(asked, int(rate)), color="k", lw=0.8, label="ask rate (1 s)")
        for code, color in REASON_COLORS.items():
            hit = asked.astype(bool) & (reason == code)
            if hit.any():
                ax.plot(t[hit], np.full(hit.sum(), 1.04), "|", color=color, ms=6, label=REASON_NAMES[code])
        for s in r.switches:
            if math.isfinite(s.adaptation_s):
                ax.axvline(s.time_s + s.adaptation_s, color="tab:green", ls="--", lw=0.8)
        ax.set_ylim(-0.02, 1.12)
        ax.set_ylabel(f"{g}\nasks")
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7)
    for ax in axes:
        for p in periods(first.spec, len(first.log["time"]))[1:]:
            ax.axvline(p.begin / rate, color="k", lw=0.8, ls=":")
    axes[-1].set_xlabel("simulated time (s); dotted: user changes; green dashed: adapted")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
