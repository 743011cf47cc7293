"""docs/results.md's main test table, rebuilt from the run directories of one sweep.

``revolt-eval -m sweep=results_table`` runs every row of the table (``conf/table_row/``, listed in
``conf/sweep/results_table.yaml``) into a fixed layout, ``<sweep dir>/<row>/``; then::

    revolt-report --table multirun/results_table

prints and writes ``table.md`` there: the summary (SR / SPL / SoftSPL / DTS with 95 % intervals), how
the episodes ended (:mod:`revolt.eval.outcomes`), every row paired episode by episode against
:data:`BASELINE` (frontier), and the ablations (:func:`ablation_rows`) paired against
:data:`ABLATION_BASELINE` (the full agent, ReVoLT-i), and the :data:`CONTRASTS` (pairs of rows that
answer one question each, e.g. ReVoLT-i against the semantic frontier with the same value). The numbers are :mod:`revolt.eval.report`'s,
recomputed from each row's ``episodes.jsonl``.

A row that is missing, or has fewer finished episodes than its run selected (``run.json``'s
``selected``: 300 for most rows, every episode of its categories for ``revolt_i_small``), is an
:class:`~revolt.errors.InputError` naming the row: ``revolt-report`` prints it as one line and exits
with status 2. Re-running the sweep command resumes the short rows.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from revolt.errors import InputError

#: the row every other row is paired against
BASELINE = "frontier"
#: the row the ablations are paired against (the full agent)
ABLATION_BASELINE = "revolt_i"
#: pairs of rows that answer one question each: (row, paired against, the question); the table shows
#: those whose two rows were both asked
CONTRASTS: tuple[tuple[str, str, str], ...] = (
    ("revolt_i", "sf_scene_graph", "what the topological graph and the bandit add over the same value alone"),
    ("frontier_c", "frontier", "what memory of the house alone buys (continuous against independent mode)"),
    ("revolt_c", "frontier_c", "what ReVoLT adds when both keep the house in memory"),
)
#: the file written into the sweep dir
TABLE_FILE = "table.md"

_SWEEP = Path(__file__).resolve().parents[1] / "conf" / "sweep" / "results_table.yaml"


def sweep_rows() -> list[str]:
    """The rows ``sweep=results_table`` runs, in table order (its ``hydra.sweeper.params.table_row``)."""
    from omegaconf import OmegaConf

    params = OmegaConf.load(_SWEEP).hydra.sweeper.params
    return [r.strip() for r in str(params.table_row).split(",") if r.strip()]


def ablation_rows(rows: Sequence[str]) -> list[str]:
    """The ablation rows among ``rows`` (named ``abl_*``)."""
    return [r for r in rows if r.startswith("abl_")]


def load_rows(sweep_dir: str | Path, rows: Sequence[str] | None = None) -> list[Any]:
    """Each row's run (:func:`revolt.eval.report.load_run` of ``<sweep_dir>/<row>``), named by its row.

    Raises:
        InputError: a row without a run, or with fewer finished episodes than its run selected.
    """
    from revolt.eval.report import RESULTS_FILE, RUN_FILE, load_run

    root = Path(sweep_dir)
    if not root.is_dir():
        raise InputError("no such sweep directory (revolt-eval -m sweep=results_table writes it)", file=str(root))
    runs = []
    for row in rows if rows is not None else sweep_rows():
        d = root / row
        if not ((d / RUN_FILE).exists() or (d / RESULTS_FILE).exists()):
            raise InputError(f"row {row}: no run in {d} (run `revolt-eval -m sweep=results_table`, "
                             f"or `table_row={row}` for this row)")
        run = load_run(d)
        asked = run.meta.get("selected")
        if asked is None:
            raise InputError(f"row {row}: {d / RUN_FILE} does not say how many episodes the run selected")
        if len(run.records) < int(asked):
            raise InputError(f"row {row}: {len(run.records)} of {int(asked)} episodes finished in {d}; "
                             "re-run the sweep command to resume it")
        run.name = row
        runs.append(run)
    return runs


def contrast_markdown(runs: Sequence[Any]) -> str:
    """The :data:`CONTRASTS` whose two rows are among ``runs``, each paired episode by episode
    (``""`` when none is)."""
    from revolt.eval.report import _fmt, paired_rows

    by_name = {r.name: r for r in runs}
    out = []
    for row, against, question in CONTRASTS:
        if row in by_name and against in by_name:
            (p,) = paired_rows([by_name[against], by_name[row]], against)
            out.append(f"| {row} − {against} | {question} | {p['episodes']} | "
                       f"{_fmt(p['d_success'], p['d_success_lo'], p['d_success_hi'], 100.0, 1)} | "
                       f"{_fmt(p['d_spl'], p['d_spl_lo'], p['d_spl_hi'], 1.0, 3)} | {p['spl_ratio']:.2f}× |")
    if not out:
        return ""
    return "\n".join(["Contrasts (paired, same episodes; mean [95% t-interval]):", "",
                      "| contrast | question | episodes | ΔSR (points) | ΔSPL | SPL ratio |",
                      "|---|---|---:|---:|---:|---:|", *out])


def table_markdown(runs: Sequence[Any], ci: str = "t") -> str:
    """The summary, the failure breakdown and the paired tables of the rows' runs."""
    from revolt.eval.outcomes import failure_markdown
    from revolt.eval.report import _md_row, paired_markdown, paired_rows, summary_rows

    how = "Wilson (SR), Student-t (others)" if ci == "t" else "percentile bootstrap, 10k resamples"
    lines = [f"## The test table (95 % CI: {how})", "",
             "| run | episodes | SR (%) | SPL | SoftSPL | DTS (m) | DTS to 1 m boundary (m) |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    lines += [_md_row(r, ["run"]) for r in summary_rows(runs, ci)]
    lines += ["", failure_markdown(runs, ci)]
    names = [r.name for r in runs]
    ablations = set(ablation_rows(names))
    if BASELINE in names:
        lines += ["", paired_markdown(paired_rows(runs, BASELINE))]
    else:
        lines += ["", f"(no table paired against {BASELINE}: that row was not asked)"]
    abl = [r for r in runs if r.name == ABLATION_BASELINE or r.name in ablations]
    if ablations and ABLATION_BASELINE in names:
        lines += ["", "The ablations:", "", paired_markdown(paired_rows(abl, ABLATION_BASELINE))]
    elif ablations:
        lines += ["", f"(no ablation table: the row {ABLATION_BASELINE} they are paired against was not asked)"]
    contrasts = contrast_markdown(runs)
    if contrasts:
        lines += ["", contrasts]
    return "\n".join(lines) + "\n"


def write_table(sweep_dir: str | Path, rows: Sequence[str] | None = None, ci: str = "t",
                out: str | Path | None = None) -> tuple[str, Path]:
    """:func:`load_rows`, then :func:`table_markdown` written to ``out`` (default
    ``<sweep_dir>/table.md``). Returns the markdown and the file."""
    md = table_markdown(load_rows(sweep_dir, rows), ci)
    path = Path(out) if out is not None else Path(sweep_dir) / TABLE_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(md)
    return md, path


def main(run_dirs: Sequence[str], rows: str | None, ci: str, out: str | None) -> int:
    """``revolt-report --table SWEEP_DIR [--rows a,b] [--out DIR]``: print the table, write it; a
    missing or short row is one line on stderr and exit status 2."""
    import sys

    if len(run_dirs) != 1:
        print(f"error: --table takes one sweep directory, got {len(run_dirs)}", file=sys.stderr)
        return 2
    asked = [r.strip() for r in rows.split(",") if r.strip()] if rows else None
    try:
        md, path = write_table(run_dirs[0], asked, ci, Path(out) / TABLE_FILE if out else None)
    except (InputError, FileNotFoundError, ValueError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    print(md)
    print(f"wrote {path}", file=sys.stderr)
    return 0


__all__ = ["ABLATION_BASELINE", "BASELINE", "TABLE_FILE", "ablation_rows", "load_rows", "main", "sweep_rows",
           "table_markdown", "write_table"]
