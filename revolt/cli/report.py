"""``revolt-report``: tables of SR / SPL / DTS with 95 % confidence intervals.

Examples::

    revolt-report outputs/eval/2024-05-01_12-00-00            # one run
    revolt-report multirun/eval/2024-05-01_12-00-00           # a sweep: one combined table
    revolt-report shards/0 shards/1 shards/2 --out report/     # shards of one run, merged
"""
from __future__ import annotations

import argparse
import sys

from revolt.eval.report import CI_METHODS, write_report


def main(argv: list[str] | None = None) -> int:
    """Print the markdown tables and write report.md, report.csv, report_per_category.csv."""
    ap = argparse.ArgumentParser(
        prog="revolt-report",
        description="SR / SPL / DTS tables with 95%% confidence intervals from revolt-eval run directories "
        "(a run dir, a multirun sweep dir, or the shard run dirs of a sharded evaluation, merged).",
    )
    ap.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="run directories (searched for run.json / results.json)")
    ap.add_argument("--out", default=None, help="where to write report.md / report.csv / report_per_category.csv "
                    "(default: the first RUN_DIR)")
    ap.add_argument("--ci", choices=CI_METHODS, default="t",
                    help="t: Wilson interval for SR, Student-t for the others (default); bootstrap: percentile bootstrap")
    args = ap.parse_args(argv)
    try:
        rep = write_report(args.run_dirs, args.out, ci=args.ci)
    except (FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(rep["markdown"])
    for p in rep["files"].values():
        print(f"wrote {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
