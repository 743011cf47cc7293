"""Result tables with 95 % confidence intervals (the paper's Tables II–III), shard merging.

Every number in a table is recomputed from a run's ``episodes.jsonl`` (the per-episode
records), never copied from ``results.json``, so a table always matches its episodes and
the shards of a sharded evaluation merge into exactly the table of the unsharded run.
Records are put in the run's selection order (their ``index``) before any sum.

Confidence intervals (95 %, ``z = 1.96``):

* **SR** — Wilson score interval for a binomial proportion :math:`\\hat p = k/n`:

  .. math::
      \\frac{\\hat p + z^2/2n}{1 + z^2/n} \\pm \\frac{z}{1 + z^2/n}
      \\sqrt{\\frac{\\hat p(1-\\hat p)}{n} + \\frac{z^2}{4n^2}}

  (well behaved at SR = 0 or 1, unlike the normal approximation).
* **SPL, SoftSPL, DTS** — Student-t interval of the mean,
  :math:`\\bar x \\pm t_{0.975,\\,n-1}\\, s/\\sqrt n` (``s`` with ``n - 1`` degrees of freedom),
  clipped to the metric's range (``[0, 1]`` for SPL/SoftSPL, ``≥ 0`` for distances).
* ``ci="bootstrap"`` instead uses the percentile bootstrap (10 000 resamples, fixed seed 0,
  so reruns print the same numbers) for every metric.
"""
from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from revolt.eval.metrics import mean_metrics
from revolt.eval.outcomes import failure_markdown, outcome_summary

Z95 = 1.959963984540054
CI_METHODS = ("t", "bootstrap")

RUN_FILE = "run.json"  # written when a run starts: name, fingerprints, shard, selection size
RESULTS_FILE = "results.json"  # written when a run ends
EPISODES_FILE = "episodes.jsonl"  # one line per finished episode


# -- confidence intervals ------------------------------------------------------------------
def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion (see the module docstring).

    Args:
        successes: :math:`k`.
        n: :math:`n` trials.
        z: the normal quantile (1.96 for 95 %).

    Returns:
        ``(lo, hi)`` in ``[0, 1]``; ``(nan, nan)`` for ``n = 0``.
    """
    if n <= 0:
        return float("nan"), float("nan")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def t_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float]:
    """Student-t interval of the mean, :math:`\\bar x \\pm t_{(1+c)/2, n-1} s / \\sqrt n`.

    Returns:
        ``(lo, hi)``; ``(nan, nan)`` for fewer than two values; ``(x, x)`` when all are equal.
    """
    x = np.asarray(values, dtype=np.float64)
    n = len(x)
    if n < 2:
        return float("nan"), float("nan")
    from scipy import stats

    m = float(x.mean())
    s = float(x.std(ddof=1))
    half = float(stats.t.ppf((1 + confidence) / 2, n - 1)) * s / math.sqrt(n)
    return m - half, m + half


def bootstrap_interval(
    values: Sequence[float], confidence: float = 0.95, n_resamples: int = 10_000, seed: int = 0
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean (deterministic: seeded resampling).

    Returns:
        ``(lo, hi)``; ``(nan, nan)`` for no values.
    """
    x = np.asarray(values, dtype=np.float64)
    if len(x) == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(x), size=(n_resamples, len(x)))
    means = x[idx].mean(axis=1)
    a = (1 - confidence) / 2
    return float(np.quantile(means, a)), float(np.quantile(means, 1 - a))


# -- summaries -------------------------------------------------------------------------------
def _finite(v: Any) -> bool:
    return v is not None and isinstance(v, (int, float)) and math.isfinite(float(v))


def summarize(records: Iterable[dict[str, Any]], ci: str = "t") -> dict[str, Any]:
    """Means and 95 % intervals of one set of episodes.

    SR, SPL and SoftSPL average over every episode (an episode that raised counts as a
    failure, 0); DTS and ``dts_boundary_1m`` over the episodes that ended with a finite distance.

    Args:
        records: per-episode records (``episodes.jsonl`` lines).
        ci: ``"t"`` (Wilson for SR, Student-t otherwise) or ``"bootstrap"``.

    Returns:
        ``{"episodes", "sr", "sr_ci", "spl", "spl_ci", "softspl", "softspl_ci", "dts", "dts_ci",
        "dts_boundary_1m", "dts_boundary_1m_ci", "failed_with_error", "steps", "path_length",
        "outcomes"}`` (``outcomes``: :func:`revolt.eval.outcomes.outcome_summary`, the rate of each
        outcome with its interval).
    """
    if ci not in CI_METHODS:
        raise ValueError(f"unknown confidence interval method {ci!r}; expected one of {', '.join(CI_METHODS)}")
    recs = list(records)
    out: dict[str, Any] = {"episodes": len(recs)}
    out.update(mean_metrics(recs))
    succ = [float(r.get("success") or 0.0) for r in recs]
    out["sr_ci"] = (
        list(wilson_interval(int(round(sum(succ))), len(succ))) if ci == "t" else list(bootstrap_interval(succ))
    )
    for key in ("spl", "softspl", "dts", "dts_boundary_1m"):
        if key in ("spl", "softspl"):
            vals = [float(r.get(key) or 0.0) for r in recs]
            lo_b, hi_b = 0.0, 1.0
        else:
            vals = [float(r[key]) for r in recs if _finite(r.get(key))]
            lo_b, hi_b = 0.0, math.inf
        lo, hi = t_interval(vals) if ci == "t" else bootstrap_interval(vals)
        out[f"{key}_ci"] = [min(max(lo, lo_b), hi_b), min(max(hi, lo_b), hi_b)]  # NaN stays NaN
    out["failed_with_error"] = sum(1 for r in recs if r.get("error"))
    out["dts_unreachable"] = sum(1 for r in recs if not r.get("error") and not _finite(r.get("dts")))
    steps = [r["steps"] for r in recs if _finite(r.get("steps"))]
    out["steps"] = float(np.mean(steps)) if steps else float("nan")
    pl = [r["path_length"] for r in recs if _finite(r.get("path_length"))]
    out["path_length"] = float(np.mean(pl)) if pl else float("nan")
    out["outcomes"] = outcome_summary(recs, ci)  # success / wrong_stop / out_of_steps / error rates
    return out


def per_category(records: Iterable[dict[str, Any]], ci: str = "t") -> dict[str, dict[str, Any]]:
    """:func:`summarize` per target category (sorted by name)."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(str(r.get("target")), []).append(r)
    return {c: summarize(groups[c], ci) for c in sorted(groups)}


# -- runs on disk ------------------------------------------------------------------------------
@dataclass
class Run:
    """One run (or the merge of a sharded run's shards) read back from disk.

    Args:
        name: the label in tables (``run.json``'s ``name``).
        dirs: its run directories (several for merged shards).
        meta: ``run.json`` (or ``results.json``) of the first directory.
        records: per-episode records in selection order.
        complete: every selected episode has a record (and every shard is present).
        notes: remarks printed below the tables.
    """

    name: str
    dirs: list[Path]
    meta: dict[str, Any]
    records: list[dict[str, Any]]
    complete: bool = True
    notes: list[str] = field(default_factory=list)
    #: ``"FILE:LINE: why"`` of every unreadable record left out (:func:`read_episodes`)
    skipped: list[str] = field(default_factory=list)

    @property
    def invalid(self) -> int:
        return int(self.meta.get("invalid", 0) or 0)


def read_episodes(path: Path, skipped: list[str] | None = None) -> list[dict[str, Any]]:
    """The records of an ``episodes.jsonl`` (a later record of the same ``id`` replaces an earlier one).

    An unreadable line (not JSON, not a record with an ``id``; a truncated last line is what a
    killed run leaves) is skipped, and, where ``skipped`` is given, described there as
    ``"FILE:LINE: why"`` so that a report says what it left out.
    """
    out: dict[str, dict[str, Any]] = {}
    if not path.exists():
        return []
    lines = path.read_text(errors="replace").split("\n")
    last = max((i for i, x in enumerate(lines) if x.strip()), default=-1)
    for i, line in enumerate(lines):
        line = line.strip()
        if not line:
            continue
        why = ""
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as e:
            rec = None
            why = ("truncated last line (an interrupted write)" if i == last and not lines[i].endswith("}")
                   else f"not valid JSON ({e.msg} at column {e.colno})")
        if rec is not None and not (isinstance(rec, dict) and "id" in rec):
            why = "not an episode record (no 'id')"
        if why:
            if skipped is not None:
                skipped.append(f"{path}:{i + 1}: unreadable record skipped: {why}")
            continue
        out[str(rec["id"])] = rec
    return sorted(out.values(), key=lambda r: (r.get("index", 0), str(r["id"])))


def _natural_key(p: Path) -> list[Any]:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", str(p))]


def discover_runs(paths: Iterable[str | Path], max_depth: int = 4) -> list[Path]:
    """Run directories under ``paths``: a directory holding ``run.json`` or ``results.json``
    is a run; any other directory is searched (a multirun sweep dir holds one per job).

    Raises:
        FileNotFoundError: a path that does not exist, or holds no run at all.
    """
    found: list[Path] = []
    for p in paths:
        root = Path(p)
        if not root.exists():
            raise FileNotFoundError(f"{root}: no such run directory")
        hits: list[Path] = []

        def walk(d: Path, depth: int) -> None:
            if (d / RUN_FILE).exists() or (d / RESULTS_FILE).exists():
                hits.append(d)
                return
            if depth >= max_depth:
                return
            for c in sorted((c for c in d.iterdir() if c.is_dir()), key=_natural_key):
                walk(c, depth + 1)

        walk(root, 0)
        if not hits:
            raise FileNotFoundError(f"{root}: no run found (a run directory holds {RUN_FILE} / {RESULTS_FILE})")
        found.extend(h for h in hits if h not in found)
    return found


def _read_meta(d: Path) -> dict[str, Any]:
    meta: dict[str, Any] = {}
    for f in (RUN_FILE, RESULTS_FILE):
        p = d / f
        if p.exists():
            try:
                meta.update(json.loads(p.read_text()))
            except json.JSONDecodeError as e:
                raise ValueError(f"{p}: not valid JSON ({e})") from e
    meta["_finished"] = (d / RESULTS_FILE).exists()
    return meta


def load_run(d: str | Path) -> Run:
    """Read one run directory (finished or not)."""
    d = Path(d)
    meta = _read_meta(d)
    skipped: list[str] = []
    recs = read_episodes(d / EPISODES_FILE, skipped=skipped)
    name = str(meta.get("name") or d.name)
    run = Run(name, [d], meta, recs, skipped=skipped)
    if skipped:
        run.notes.append(f"{name}: {len(skipped)} unreadable record(s) skipped: " + "; ".join(skipped))
    if "provenance" in meta or (d / RUN_FILE).exists():
        from revolt.eval.provenance import summary

        run.notes.append(f"{name}: provenance: {summary(meta.get('provenance'))}")
    total = meta.get("selected")
    if total is not None and len(recs) < int(total):
        run.complete = False
        run.notes.append(f"{name}: {len(recs)}/{total} episodes finished ({d})")
    return run


def merge_shards(runs: Sequence[Run]) -> list[Run]:
    """Merge the shards of a sharded evaluation into one run each.

    Runs whose metadata name a shard ``i/n`` and share the run fingerprint (the config minus
    the shard and the machinery keys) and the episode-set fingerprint are merged: records are
    concatenated and put in selection order, so the merge's table equals the unsharded run's.
    A missing or doubled shard is reported in the run's notes and marks it incomplete.
    """
    groups: dict[tuple[str, str, int], list[Run]] = {}
    order: list[Any] = []
    for r in runs:
        shard = r.meta.get("shard")
        if not shard:
            order.append(r)
            continue
        key = (str(r.meta.get("fingerprint")), str(r.meta.get("episode_set")), int(shard["count"]))
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(r)
    merged: dict[Any, Run] = {}
    for key, members in groups.items():
        n = key[2]
        indices = sorted(int(m.meta["shard"]["index"]) for m in members)
        recs: dict[str, dict[str, Any]] = {}
        for m in members:
            for rec in m.records:
                recs[str(rec["id"])] = rec
        first = members[0]
        run = Run(first.name, [d for m in members for d in m.dirs], dict(first.meta),
                  sorted(recs.values(), key=lambda r: (r.get("index", 0), str(r["id"]))))
        run.meta["shard"] = None
        run.complete = all(m.complete for m in members) and indices == list(range(n))
        if indices != list(range(n)):
            missing = sorted(set(range(n)) - set(indices))
            doubled = sorted({i for i in indices if indices.count(i) > 1})
            run.notes.append(
                f"{run.name}: shards of {n}: missing {missing or 'none'}, given twice {doubled or 'none'}"
            )
            run.name = f"{run.name} (shards {len(set(indices))}/{n})"
        run.notes.append(f"{run.name}: merged {len(members)} shard(s) of {n}: " + ", ".join(str(d) for d in run.dirs))
        for m in members:
            run.notes.extend(x for x in m.notes)
            run.skipped.extend(m.skipped)
        merged[key] = run
    return [merged[o] if not isinstance(o, Run) else o for o in order]


# -- tables ------------------------------------------------------------------------------------
SUMMARY_COLUMNS = ("run", "episodes", "sr", "sr_lo", "sr_hi", "spl", "spl_lo", "spl_hi", "softspl", "softspl_lo",
                   "softspl_hi", "dts", "dts_lo", "dts_hi", "dts_boundary_1m", "dts_boundary_1m_lo",
                   "dts_boundary_1m_hi", "wrong_stop", "wrong_stop_lo", "wrong_stop_hi", "out_of_steps",
                   "out_of_steps_lo", "out_of_steps_hi", "failed_with_error", "invalid", "complete",
                   "skipped_records")
CATEGORY_COLUMNS = ("run", "category") + SUMMARY_COLUMNS[1:-4]


def _flat(name: str, s: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"run": name, "episodes": s["episodes"]}
    for k in ("sr", "spl", "softspl", "dts", "dts_boundary_1m"):
        row[k] = s[k]
        row[f"{k}_lo"], row[f"{k}_hi"] = s[f"{k}_ci"]
    for o in ("wrong_stop", "out_of_steps"):
        row[o] = s["outcomes"][o]["rate"]
        row[f"{o}_lo"], row[f"{o}_hi"] = s["outcomes"][o]["ci"]
    row["failed_with_error"] = s["failed_with_error"]
    return row


def _fmt(v: float, lo: float, hi: float, scale: float, digits: int) -> str:
    if not math.isfinite(v):
        return "–"
    s = f"{v * scale:.{digits}f}"
    if math.isfinite(lo) and math.isfinite(hi):
        s += f" [{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"
    return s


def _md_row(row: dict[str, Any], first: Sequence[str]) -> str:
    cells = [str(row[c]) for c in first] + [
        str(row["episodes"]),
        _fmt(row["sr"], row["sr_lo"], row["sr_hi"], 100.0, 1),
        _fmt(row["spl"], row["spl_lo"], row["spl_hi"], 1.0, 3),
        _fmt(row["softspl"], row["softspl_lo"], row["softspl_hi"], 1.0, 3),
        _fmt(row["dts"], row["dts_lo"], row["dts_hi"], 1.0, 2),
        _fmt(row["dts_boundary_1m"], row["dts_boundary_1m_lo"], row["dts_boundary_1m_hi"], 1.0, 2),
    ]
    return "| " + " | ".join(cells) + " |"


def summary_rows(runs: Sequence[Run], ci: str = "t") -> list[dict[str, Any]]:
    """One flat row per run (the CSV's rows; intervals as ``*_lo``/``*_hi``)."""
    rows = []
    for r in runs:
        row = _flat(r.name, summarize(r.records, ci))
        row["invalid"] = r.invalid
        row["complete"] = r.complete
        row["skipped_records"] = len(r.skipped)
        rows.append(row)
    return rows


def category_rows(runs: Sequence[Run], ci: str = "t") -> list[dict[str, Any]]:
    """One flat row per (run, target category)."""
    rows = []
    for r in runs:
        for cat, s in per_category(r.records, ci).items():
            row = _flat(r.name, s)
            row["category"] = cat
            rows.append(row)
    return rows


def markdown_tables(runs: Sequence[Run], ci: str = "t") -> str:
    """The markdown report: the summary table, how the episodes ended (the failure breakdown), a
    per-category table, then notes."""
    how = "Wilson (SR), Student-t (others)" if ci == "t" else "percentile bootstrap, 10k resamples"
    head = "| episodes | SR (%) | SPL | SoftSPL | DTS (m) | DTS to 1 m boundary (m) |"
    sep = "|---|---:|---:|---:|---:|---:|---:|"
    lines = [f"## Results (95 % CI: {how})", "", "| run " + head, sep]
    srows = summary_rows(runs, ci)
    # a run with unreadable records left out is marked in the table itself, not only in the notes
    lines += [_md_row({**r, "run": f"{r['run']} ⚠ {r['skipped_records']} unreadable record(s) skipped"}
                      if r["skipped_records"] else r, ["run"]) for r in srows]
    extra = [f"{r['run']}: {r['failed_with_error']} episode(s) raised (counted as failures)"
             for r in srows if r["failed_with_error"]]
    extra += [f"{r['run']}: {r['invalid']} invalid episode(s) skipped (no goal of the category in the house)"
              for r in srows if r["invalid"]]
    lines += ["", failure_markdown(runs, ci)]
    agent = agent_metrics_markdown(runs)
    if agent:
        lines += ["", agent]
    lines += ["", "## Per category", "", "| run | category " + head, "|---" + sep]
    lines += [_md_row(r, ["run", "category"]) for r in category_rows(runs, ci)]
    notes = extra + [n for r in runs for n in r.notes]
    if notes:
        lines += ["", "Notes:", ""] + [f"- {n}" for n in notes]
    return "\n".join(lines) + "\n"


def agent_metric_means(records: Iterable[dict[str, Any]]) -> dict[str, tuple[float, float, float, int]]:
    """Per ``agent_metrics`` key (:meth:`revolt.core.Agent.episode_metrics`): the mean over the
    episodes that report it, its 95 % t-interval and the number of episodes; ``{}`` when none does."""
    vals: dict[str, list[float]] = {}
    for r in records:
        for k, v in (r.get("agent_metrics") or {}).items():
            if _finite(v):
                vals.setdefault(str(k), []).append(float(v))
    return {k: (float(np.mean(v)), *t_interval(v), len(v)) for k, v in sorted(vals.items())}


def agent_metrics_markdown(runs: Sequence[Run]) -> str:
    """The agents' own episode statistics (e.g. the reasoner's branch counts), means per episode
    with 95 % t-intervals, one column per run; ``""`` when no run's records carry any."""
    means = {r.name: agent_metric_means(r.records) for r in runs}
    keys = sorted({k for m in means.values() for k in m})
    if not keys:
        return ""
    names = [r.name for r in runs]
    lines = ["## Agent statistics (mean per episode [95 % t-interval])", "",
             "| statistic | " + " | ".join(names) + " |", "|---" + "|---:" * len(names) + "|"]
    for k in keys:
        cells = [_fmt(*means[n][k][:3], 1.0, 2) if k in means[n] else "–" for n in names]
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _csv(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()


#: the metrics compared episode by episode in :func:`paired_rows`
PAIRED_METRICS = ("success", "spl", "softspl", "dts")


def paired_rows(runs: Sequence[Run], baseline: str | None = None, confidence: float = 0.95) -> list[dict[str, Any]]:
    r"""Paired per-episode comparison of every run with ``baseline`` (a run name; default the first).

    Only episodes both runs finished count (matched by episode id). For each metric :math:`m` of
    :data:`PAIRED_METRICS` the row holds the mean difference :math:`\bar d = \frac1n\sum_e
    (m_e^{run} - m_e^{base})` with its Student-t interval (:func:`t_interval` of the differences), and
    the ratio of the two means on those episodes (``spl_ratio``: run SPL / baseline SPL).

    Raises:
        ValueError: no run of that name.
    """
    if not runs:
        return []
    names = [r.name for r in runs]
    base_name = baseline if baseline is not None else names[0]
    if base_name not in names:
        raise ValueError(f"--paired: no run named {base_name!r} (runs: {', '.join(names)})")
    base = next(r for r in runs if r.name == base_name)
    by_id = {r["id"]: r for r in base.records}
    rows = []
    for run in runs:
        if run.name == base_name:
            continue
        pairs = [(by_id[r["id"]], r) for r in run.records if r["id"] in by_id]
        _check_same_episodes(base, run, pairs)
        row: dict[str, Any] = {"run": run.name, "baseline": base_name, "episodes": len(pairs)}
        for m in PAIRED_METRICS:
            d = [float(b[m]) - float(a[m]) for a, b in pairs if _finite(a.get(m)) and _finite(b.get(m))]
            lo, hi = t_interval(d, confidence)
            row[f"d_{m}"] = float(np.mean(d)) if d else float("nan")
            row[f"d_{m}_lo"], row[f"d_{m}_hi"] = lo, hi
        base_spl = float(np.mean([float(a["spl"]) for a, _ in pairs])) if pairs else float("nan")
        run_spl = float(np.mean([float(b["spl"]) for _, b in pairs])) if pairs else float("nan")
        row["spl_ratio"] = run_spl / base_spl if base_spl > 0 else float("nan")
        rows.append(row)
    return rows


def _episode_digest(run: Run, rec: dict[str, Any]) -> str | None:
    d = (rec.get("inputs") or {}).get("episode") if isinstance(rec.get("inputs"), dict) else None
    if d is None:
        d = ((run.meta.get("provenance") or {}).get("episodes") or {}).get(str(rec["id"]))
    return d


def _check_same_episodes(base: Run, run: Run, pairs: Sequence[tuple[dict[str, Any], dict[str, Any]]]) -> None:
    """Refuse to pair two runs whose records of one episode id come from different episodes
    (their provenance digests differ: another start, goal or house under the same id)."""
    differ = []
    for a, b in pairs:
        da, db = _episode_digest(base, a), _episode_digest(run, b)
        ha = (a.get("inputs") or {}).get("house") if isinstance(a.get("inputs"), dict) else None
        hb = (b.get("inputs") or {}).get("house") if isinstance(b.get("inputs"), dict) else None
        if (da and db and da != db) or (ha and hb and ha != hb):
            differ.append(str(a["id"]))
    if differ:
        raise ValueError(
            f"--paired: runs {base.name!r} and {run.name!r} evaluated different episodes under the same ids "
            f"({len(differ)} of {len(pairs)} differ in their episode or house digest, e.g. {', '.join(differ[:3])}); "
            "a paired comparison needs the same episodes: re-run one of them on the other's episode file")


def paired_markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The rows of :func:`paired_rows` as a markdown table (differences with 95% intervals)."""
    if not rows:
        return ""
    head = (f"Paired differences against **{rows[0]['baseline']}** (same episodes; mean [95% t-interval]):\n\n"
            "| run | episodes | ΔSR (points) | ΔSPL | SPL ratio | ΔSoftSPL | ΔDTS (m) |\n|---|---:|---:|---:|---:|---:|---:|")
    out = [head]
    for r in rows:
        cell = {m: _fmt(r[f"d_{m}"], r[f"d_{m}_lo"], r[f"d_{m}_hi"], 100.0 if m == "success" else 1.0,
                        1 if m == "success" else (2 if m == "dts" else 3)) for m in PAIRED_METRICS}
        out.append(f"| {r['run']} | {r['episodes']} | {cell['success']} | {cell['spl']} | {r['spl_ratio']:.2f}× | "
                   f"{cell['softspl']} | {cell['dts']} |")
    return "\n".join(out)


def build_report(paths: Iterable[str | Path], ci: str = "t") -> dict[str, Any]:
    """Discover, load and merge the runs under ``paths``; build the tables.

    Returns:
        ``{"runs": [Run], "markdown": str, "summary_csv": str, "category_csv": str}``.
    """
    runs = merge_shards([load_run(d) for d in discover_runs(paths)])
    return {
        "runs": runs,
        "markdown": markdown_tables(runs, ci),
        "summary_csv": _csv(summary_rows(runs, ci), SUMMARY_COLUMNS),
        "category_csv": _csv(category_rows(runs, ci), CATEGORY_COLUMNS),
    }


def write_report(paths: Sequence[str | Path], out_dir: str | Path | None = None, ci: str = "t") -> dict[str, Any]:
    """:func:`build_report`, then write ``report.md``, ``report.csv`` and
    ``report_per_category.csv`` into ``out_dir`` (default: the first path given).

    Returns:
        :func:`build_report`'s dict plus ``"files"``: the written paths.
    """
    rep = build_report(paths, ci)
    out = Path(out_dir) if out_dir is not None else Path(paths[0])
    out.mkdir(parents=True, exist_ok=True)
    files = {"markdown": out / "report.md", "summary_csv": out / "report.csv", "category_csv": out / "report_per_category.csv"}
    for k, p in files.items():
        p.write_text(rep[k])
    rep["files"] = files
    return rep
