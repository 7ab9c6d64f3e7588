"""`rapidadapt run SCENARIO|FILE`: one scenario in virtual time, its summary, log and plots.

Writes DIR/log.csv (one row per tick, runs.write_log_csv), DIR/summary.json (the figures printed;
a time that never came within its period is null), DIR/scenario.json (the resolved scenario, which
`rapidadapt run DIR/scenario.json` runs again bit for bit) and, unless --no-plots, DIR/belief.png
and DIR/trajectory.png.

Also home of what `sweep` and `animate` share: resolving a scenario with its overrides, checking
parameter values, a progress bar, and JSON-safe numbers."""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..experiments import plots, runs
from .common import add_common, output_folder, positive_float

CRITERIA = ("decision", "observed")
SIGNIFICANCE_KEYS = ("theta", "u", "criterion")


# --- shared checks (also used by sweep and animate) ------------------------------------------

def check_theta(value: float, option: str = "--theta") -> float:
    if not (0.0 < value < 1.0):
        raise ValueError(f"{option} {value:g} is out of range: allowed are 0 < theta < 1")
    return value


def check_u(value: float, option: str = "--u") -> float:
    if not (0.0 < value <= 0.5):
        raise ValueError(f"{option} {value:g} is out of range: allowed are 0 < u <= 0.5")
    return value


def check_rate(value: float, option: str = "--rate") -> float:
    if not (1.0 <= value <= 1000.0):
        raise ValueError(f"{option} {value:g} is out of range: allowed are 1 <= rate <= 1000 (Hz)")
    return value


def check_criterion(value: str, option: str = "--criterion") -> str:
    if value not in CRITERIA:
        raise ValueError(f"{option} '{value}' is unknown: allowed are {', '.join(CRITERIA)}")
    return value


def load_scenario(name_or_path: str) -> dict[str, Any]:
    """runs.load_spec with an error that lists the built-in scenarios (the library's does)."""
    try:
        return runs.load_spec(name_or_path)
    except ValueError:
        raise
    except OSError as e:  # a file that exists but cannot be read
        raise ValueError(f"scenario '{name_or_path}': cannot read it ({e})") from None


def resolve_spec(scenario: str, *, seed: int | None = None, duration_s: float | None = None,
                 rate_hz: float | None = None, rule: str | None = None, theta: float | None = None,
                 u: float | None = None, criterion: str | None = None, forget: str | None = None) -> dict[str, Any]:
    """The scenario as a dict with these overrides (None: keep the scenario's), checked by building
    it once with no duration, so a bad value is reported before anything runs."""
    spec = load_scenario(scenario)
    significance = {k: v for k, v in (("theta", theta), ("u", u), ("criterion", criterion), ("forget", forget))
                    if v is not None}
    rule_dict = runs.rule_spec(rule) if rule is not None else None
    if significance:
        given = ", ".join(f"--{k}" for k in significance)
        verb = "applies" if len(significance) == 1 else "apply"
        if rule_dict is not None and rule_dict.get("kind", "significance") != "significance":
            raise ValueError(f"{given} {verb} only to the significance rule: with --rule {rule} leave "
                             f"{'it' if len(significance) == 1 else 'them'} out (or use --rule significance)")
        current = spec["learner"]["rule"]
        if rule_dict is None and current.get("kind", "significance") != "significance":
            raise ValueError(f"{given} {verb} only to the significance rule, and the scenario's rule is "
                             f"{runs.rule_label(current)}: add --rule significance to replace it")
    if theta is not None:
        check_theta(theta)
    if u is not None:
        check_u(u)
    if criterion is not None:
        check_criterion(criterion)
    if rate_hz is not None:
        check_rate(rate_hz)
    spec = runs.with_overrides(spec, seed=seed, duration_s=duration_s, rate_hz=rate_hz, rule=rule_dict,
                               **significance)
    check_spec(spec)  # the library's checks (window size, decay, ...) before anything runs
    return spec


def check_spec(spec: Mapping[str, Any]) -> None:
    """Builds the scenario with duration 0: the library's own checks, without running it."""
    from .. import _core as core

    core.Scenario.from_json(json.dumps({**spec, "duration_s": 0.0}), str(spec.get("name", "<spec>")))


def rule_of(spec: Mapping[str, Any]) -> dict[str, Any]:
    return dict(spec["learner"]["rule"])


COUNT_KEYS = {"kept", "wrong_stable", "ticks", "taught_ticks", "collisions"}


def finite_or_none(value: Any, key: str = "") -> Any:
    """A number for strict JSON: inf/nan (a time that never came, a figure that does not apply)
    become null; counts (COUNT_KEYS) are integers."""
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return None
        return int(value) if key in COUNT_KEYS and float(value) == int(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, dict):
        return {k: finite_or_none(v, k) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v, key) for v in value]
    return value


class Progress:
    """The commands' progress bar (rapidadapt.progress: tqdm on stderr, only on a terminal unless
    enabled=True); update(done) takes the steps done so far."""

    def __init__(self, total: int, label: str = "", enabled: bool | None = None) -> None:
        from ..progress import Bar

        self._bar = Bar(total, label, enabled=enabled)
        self.total, self.enabled = self._bar.total, self._bar.enabled

    @property
    def done(self) -> int:
        return self._bar.done

    def update(self, done: int) -> None:
        self._bar.set(done)

    def close(self) -> None:
        self._bar.close()


def add_scenario_argument(parser: argparse.ArgumentParser) -> None:
    from .. import _core as core

    parser.add_argument("scenario", metavar="SCENARIO|FILE",
                        help=f"a built-in scenario ({', '.join(core.scenario_names())}; '-' for '_' and the old "
                             "names are accepted too) or a scenario JSON file")


def scenario_seed_help(parser: argparse.ArgumentParser) -> None:
    """add_common(seed=None) means: the scenario's own seed; say so in --help."""
    for action in parser._actions:
        if action.dest == "seed":
            action.help = "random seed: the same seed gives the same run, bit for bit (default: the scenario's)"


# --- the run command -----------------------------------------------------------------------

def summary_of(result: runs.RunResult, source: str) -> dict[str, Any]:
    """The run's figures (all from its log, so deterministic for a seed)."""
    spec, log = result.spec, result.log
    ticks = int(len(log["time"]))
    rate = float(spec["rate_hz"])
    collisions = int(log["collisions"][-1]) if ticks else 0
    return {
        "scenario": str(spec.get("name", source)),
        "source": source,
        "seed": int(spec["seed"]),
        "rate_hz": rate,
        "duration_s": float(spec["duration_s"]),
        "rule": runs.rule_label(rule_of(spec)),
        "ticks": ticks,
        "simulated_s": ticks / rate,
        "taught_ticks": int(np.count_nonzero(np.asarray(log["teaching"], dtype=bool))),
        "collisions": collisions,
        "kept": float(result.kept[-1]) if ticks else 0.0,
        "switches": [dataclasses.asdict(s) for s in result.switches],
        # asking (design.md §4.12): only for runs with an ask rule, so other summaries are unchanged
        **({"asked_ticks": int(np.count_nonzero(np.asarray(log["asked"], dtype=bool)))} if "asked" in log else {}),
    }


def _fmt(x: Any, digits: int = 2) -> str:
    if x is None:
        return "never"
    if isinstance(x, float):
        if math.isnan(x):
            return "-"
        if math.isinf(x):
            return "never"
        return f"{x:.{digits}f}"
    return str(x)


def format_summary(summary: Mapping[str, Any], wall_s: float) -> str:
    lines = [
        f"scenario      {summary['scenario']} (seed {summary['seed']}, {summary['rule']})",
        f"ticks         {summary['ticks']} at {summary['rate_hz']:g} Hz",
        f"simulated     {summary['simulated_s']:.2f} s",
        f"wall          {wall_s:.3f} s",
        f"taught ticks  {summary['taught_ticks']}",
        f"collisions    {summary['collisions']}",
        f"kept data     {_fmt(summary['kept'], 0)}",
    ]
    if "asked_ticks" in summary:
        lines.append(f"asked ticks   {summary['asked_ticks']}")
    switches = summary["switches"]
    if not switches:
        lines.append("switches      none within the duration")
        return "\n".join(lines)
    header = ("switch", "time_s", "to", "adaptation_s", "settle_s", "teaching_s", "rapidness", "reach_95_s", "wrong_stable")
    rows = [[str(i + 1), _fmt(s["time_s"]), str(s["to"]), _fmt(s["adaptation_s"]), _fmt(s["settle_s"]), _fmt(s["teaching_s"]),
             _fmt(s["rapidness"], 1), _fmt(s["reach_95_s"]), str(s["wrong_stable"])] for i, s in enumerate(switches)]
    widths = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(header)]
    lines.append("")
    lines.append("  ".join(h.rjust(w) for h, w in zip(header, widths)))
    lines += ["  ".join(v.rjust(w) for v, w in zip(r, widths)) for r in rows]
    lines.append("(adaptation (argmax): until the new behavior is the unique argmax for good; settle: until its data "
                 "stop being kept (preferences; the end of the thesis' region g); teaching: of the adaptation, the time "
                 "demonstrated; reach_95: until P(new) >= 0.95; wrong_stable: wrong choices in the period's "
                 "second half)")
    return "\n".join(lines)


def plot_belief(result: runs.RunResult, path: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log, spec = result.log, result.spec
    t = np.asarray(log["time"], dtype=float)
    prior = np.asarray(log["prior"], dtype=float)
    belief = np.asarray(log["belief"], dtype=float)
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for ax, values, title in ((axes[0], prior, "prior P(B)"), (axes[1], belief, "Bel(B | sensors)")):
        for j in range(values.shape[1]):
            ax.plot(t, values[:, j], lw=1.0 if title.startswith("Bel") else 1.5, label=runs.behavior_name(j))
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(title)
        for k, s in enumerate(result.switches):
            ax.axvline(s.time_s, color="k", ls="--", lw=0.8, label="switch" if k == 0 else None)
            if math.isfinite(s.adaptation_s):
                ax.axvline(s.time_s + s.adaptation_s, color="tab:red", ls=":", lw=0.8,
                           label="adapted" if k == 0 else None)
    axes[0].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    axes[1].set_xlabel("simulated time (s)")
    axes[0].set_title(f"{spec.get('name', '')}: seed {spec['seed']}, {runs.rule_label(rule_of(spec))}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_trajectory(result: runs.RunResult, path: Path) -> Path:
    spec = result.spec
    return plots.trajectory(result, path, f"{spec.get('name', '')} ({spec['arena']}): path over "
                                          f"{len(result.log['time'])} ticks")


def _run(args: argparse.Namespace) -> int:
    spec = spec_from_args(args)
    if args.ask is not None:  # the user answers only when the robot asks (design.md §4.12)
        from ..experiments import interactive

        spec = interactive.asking_spec(spec, args.ask, response_delay_s=args.response_delay, correction=args.correction)
        check_spec(spec)
    elif args.response_delay or args.correction:
        raise ValueError("--response-delay and --correction apply to a teacher that answers only when asked: add --ask")
    out = output_folder(args.out)
    start = time.perf_counter()
    # the progress bar: the loop draws it on a terminal (runs.run_spec passes it on for preference runs)
    result = runs.run_spec(spec, progress=sys.stderr.isatty())
    wall = time.perf_counter() - start
    summary = summary_of(result, args.scenario)
    written = []
    runs.write_log_csv(result.log, out / "log.csv")
    written.append(out / "log.csv")
    (out / "summary.json").write_text(json.dumps(finite_or_none(summary), indent=1) + "\n")
    written.append(out / "summary.json")
    (out / "scenario.json").write_text(json.dumps(spec, indent=1, sort_keys=True) + "\n")
    written.append(out / "scenario.json")
    if not args.no_plots:
        written.append(plot_belief(result, out / "belief.png"))
        written.append(plot_trajectory(result, out / "trajectory.png"))
    if args.json:
        print(json.dumps(finite_or_none({**summary, "wall_s": wall}), indent=1))
    else:
        print(format_summary(summary, wall))
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0


def rate_value(text: str) -> float:
    value = positive_float(text)
    if not 1.0 <= value <= 1000.0:
        raise argparse.ArgumentTypeError(f"{text} is out of range: allowed are 1 <= rate <= 1000 (Hz)")
    return value


def theta_value(text: str) -> float:
    try:
        return check_theta(float(text))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e).replace("--theta ", "")) from None


def u_value(text: str) -> float:
    try:
        return check_u(float(text))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e).replace("--u ", "")) from None


def add_scenario_options(p: argparse.ArgumentParser, out: str) -> None:
    """SCENARIO|FILE, --seed, --out and the options that change the scenario (also `teach`'s)."""
    add_scenario_argument(p)
    add_common(p, out=out, seed=None)
    scenario_seed_help(p)
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated seconds (default: the scenario's)")
    p.add_argument("--rate", type=rate_value, default=None, metavar="HZ",
                   help="control rate, 1..1000 Hz (default: the scenario's)")
    p.add_argument("--rule", default=None, metavar="RULE",
                   help="keeping rule: significance, keep_all, window:N, forgetting:DECAY (default: the scenario's)")
    p.add_argument("--theta", type=theta_value, default=None, metavar="T",
                   help="significance threshold, 0 < T < 1 (default: the scenario's)")
    p.add_argument("--u", type=u_value, default=None, metavar="U",
                   help="integration limit, 0 < U <= 0.5 (default: the scenario's)")
    p.add_argument("--criterion", choices=CRITERIA, default=None, help="significance criterion (default: the scenario's)")


def spec_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The scenario of add_scenario_options' arguments, checked (resolve_spec)."""
    return resolve_spec(args.scenario, seed=args.seed, duration_s=args.duration, rate_hz=args.rate, rule=args.rule,
                        theta=args.theta, u=args.u, criterion=args.criterion, forget=getattr(args, "forget", None))


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run one scenario in virtual time: summary, log.csv, plots",
                       description="Runs one scenario in virtual time and reports its measures (design.md §9). "
                                   "Writes DIR/log.csv, DIR/summary.json, DIR/scenario.json and, unless "
                                   "--no-plots, DIR/belief.png and DIR/trajectory.png.")
    add_scenario_options(p, out="results/run")
    p.add_argument("--ask", nargs="?", const="thesis", default=None, choices=("thesis", "cba", "thrifty", "never"),
                   metavar="GATE", help="the user answers only when the robot asks; GATE decides when it asks: thesis "
                                        "(default: unfamiliar, ambiguous, contradicted), cba, thrifty, never (design.md §4.12)")
    p.add_argument("--response-delay", type=float, default=0.0, metavar="S",
                   help="with --ask: seconds from a request to the user's answer (default 0)")
    p.add_argument("--correction", type=float, default=0.0, metavar="P",
                   help="with --ask: probability that the user steps in unasked when the robot's action is wrong (default 0)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON instead of a table")
    p.add_argument("--no-plots", action="store_true", help="skip belief.png and trajectory.png")
    p.set_defaults(handler=_run)
