"""Report statistics, tables and shard merging on records written by hand."""
from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import pytest

from revolt.cli.report import main as report_main
from revolt.eval.report import (
    bootstrap_interval,
    build_report,
    discover_runs,
    load_run,
    merge_shards,
    summarize,
    t_interval,
    wilson_interval,
)


def test_wilson_interval_known_values():
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


def test_t_interval_known_values():
    # mean 3, s = sqrt(2.5), t_{0.975,4} = 2.7764: half width 1.9632
    assert t_interval([1, 2, 3, 4, 5]) == pytest.approx((1.0368, 4.9632), abs=1e-4)
    assert t_interval([2.0, 2.0, 2.0]) == (2.0, 2.0)
    assert all(math.isnan(x) for x in t_interval([1.0]))


def test_bootstrap_is_deterministic_and_brackets_the_mean():
    vals = [0.0, 0.0, 1.0, 0.5, 0.25, 0.75, 1.0, 0.0]
    a, b = bootstrap_interval(vals), bootstrap_interval(vals)
    assert a == b
    assert a[0] < sum(vals) / len(vals) < a[1]


def _rec(i: int, target: str, s: float, spl: float, dts: float | None, error: str | None = None) -> dict:
    return {"index": i, "id": f"ep{i}", "house": f"h{i % 2}", "target": target, "success": s, "spl": spl,
            "softspl": spl, "dts": dts, "dts_boundary_1m": None if dts is None else max(0.0, dts - 0.5),
            "steps": 10 + i, "path_length": 2.0 + i, "error": error}


RECORDS = [_rec(0, "chair", 1.0, 0.9, 0.05), _rec(1, "bed", 0.0, 0.0, 3.0), _rec(2, "chair", 1.0, 0.5, 0.0),
           _rec(3, "bed", 0.0, 0.0, None, error="RuntimeError: boom"), _rec(4, "chair", 0.0, 0.0, 2.0),
           _rec(5, "bed", 1.0, 0.7, 0.08)]


def test_summarize_matches_hand_means():
    s = summarize(RECORDS)
    assert s["episodes"] == 6 and s["failed_with_error"] == 1
    assert s["sr"] == pytest.approx(0.5)
    assert s["spl"] == pytest.approx(2.1 / 6)
    assert s["dts"] == pytest.approx((0.05 + 3.0 + 0.0 + 2.0 + 0.08) / 5)
    assert s["sr_ci"] == pytest.approx(list(wilson_interval(3, 6)))
    lo, hi = t_interval([0.9, 0, 0.5, 0, 0, 0.7])
    assert lo < 0 and s["spl_ci"] == pytest.approx([0.0, hi])  # clipped to SPL's range


def _write_run(d: Path, records: list[dict], **meta) -> Path:
    d.mkdir(parents=True)
    m = {"name": "frontier", "fingerprint": "f1", "episode_set": "e1", "shard": None, "selected": 6, "invalid": 2}
    m.update(meta)
    (d / "run.json").write_text(json.dumps(m))
    (d / "results.json").write_text(json.dumps(m))
    (d / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    return d


def test_table_matches_records_and_per_category(tmp_path: Path):
    _write_run(tmp_path / "run", RECORDS)
    rep = build_report([tmp_path / "run"])
    rows = list(csv.DictReader(io.StringIO(rep["summary_csv"])))
    assert len(rows) == 1 and rows[0]["run"] == "frontier"
    assert float(rows[0]["sr"]) == pytest.approx(0.5) and int(rows[0]["invalid"]) == 2
    assert float(rows[0]["spl"]) == pytest.approx(2.1 / 6)
    cats = {r["category"]: r for r in csv.DictReader(io.StringIO(rep["category_csv"]))}
    assert float(cats["chair"]["sr"]) == pytest.approx(2 / 3) and int(cats["bed"]["episodes"]) == 3
    assert float(cats["bed"]["spl"]) == pytest.approx(0.7 / 3)
    md = rep["markdown"]
    assert "| frontier | 6 | 50.0 [" in md
    assert "| frontier | chair | 3 | 66.7 [" in md
    assert "1 episode(s) raised" in md and "2 invalid episode(s)" in md


def test_shards_merge_into_the_unsharded_table(tmp_path: Path):
    _write_run(tmp_path / "full", RECORDS)
    shard_meta = dict(name="frontier", fingerprint="f1", episode_set="e1")
    _write_run(tmp_path / "s" / "0", [r for r in RECORDS if r["index"] % 2 == 0], shard={"index": 0, "count": 2},
               selected=3, **{k: v for k, v in shard_meta.items() if k != "name"})
    _write_run(tmp_path / "s" / "1", [r for r in RECORDS if r["index"] % 2 == 1], shard={"index": 1, "count": 2},
               selected=3, **{k: v for k, v in shard_meta.items() if k != "name"})
    full = build_report([tmp_path / "full"])
    merged = build_report([tmp_path / "s"])
    assert len(merged["runs"]) == 1 and merged["runs"][0].complete
    assert merged["summary_csv"] == full["summary_csv"]
    assert merged["category_csv"] == full["category_csv"]
    table = lambda md: md.split("Notes:")[0].rstrip()  # noqa: E731 - notes name the shard dirs
    assert table(merged["markdown"]) == table(full["markdown"])


def test_missing_shard_is_flagged(tmp_path: Path):
    _write_run(tmp_path / "s" / "0", RECORDS[::2], shard={"index": 0, "count": 3}, selected=2)
    runs = merge_shards([load_run(d) for d in discover_runs([tmp_path / "s"])])
    assert not runs[0].complete and "shards 1/3" in runs[0].name
    assert any("missing [1, 2]" in n for n in runs[0].notes)


def test_sweep_dir_gives_one_combined_table_and_cli_writes_files(tmp_path: Path, capsys):
    sweep = tmp_path / "multirun"
    _write_run(sweep / "0_agent=random", RECORDS[:2], name="random", fingerprint="a")
    _write_run(sweep / "1_agent=frontier", RECORDS, name="frontier", fingerprint="b")
    (sweep / "multirun.yaml").write_text("x: 1\n")
    assert report_main([str(sweep), "--out", str(tmp_path / "rep")]) == 0
    out = capsys.readouterr().out
    assert "| random | 2 |" in out and "| frontier | 6 |" in out
    rows = list(csv.DictReader((tmp_path / "rep" / "report.csv").open()))
    assert [r["run"] for r in rows] == ["random", "frontier"]
    assert (tmp_path / "rep" / "report.md").read_text() == out.rstrip("\n") + "\n"
    assert (tmp_path / "rep" / "report_per_category.csv").exists()


def test_interrupted_run_is_reported_incomplete_and_truncated_line_skipped(tmp_path: Path):
    d = _write_run(tmp_path / "run", RECORDS[:3])
    (d / "results.json").unlink()
    with (d / "episodes.jsonl").open("a") as f:
        f.write('{"index": 3, "id": "ep3", "succ')  # killed mid-write
    run = load_run(d)
    assert len(run.records) == 3 and not run.complete


def test_cli_errors_on_a_dir_without_runs(tmp_path: Path, capsys):
    assert report_main([str(tmp_path)]) == 2
    assert "no run found" in capsys.readouterr().err


def test_paired_rows_are_per_episode_differences_on_common_episodes(tmp_path):
    import numpy as np
    from scipy import stats

    from revolt.eval.report import Run, paired_markdown, paired_rows

    def rec(i, s, spl, dts):
        return {"id": f"e{i}", "success": s, "spl": spl, "softspl": spl, "dts": dts}

    base = Run("base", [tmp_path], {}, [rec(0, 1.0, 0.5, 0.1), rec(1, 0.0, 0.0, 3.0), rec(2, 1.0, 0.8, 0.2),
                                        rec(3, 0.0, 0.0, 5.0)])
    # e9 is not in the baseline and e3 not in this run: both are left out of the pairs
    new = Run("new", [tmp_path], {}, [rec(2, 1.0, 0.9, 0.1), rec(0, 1.0, 0.6, 0.0), rec(1, 1.0, 0.4, 0.5),
                                       rec(9, 1.0, 1.0, 0.0)])
    (row,) = paired_rows([base, new])
    assert row["run"] == "new" and row["baseline"] == "base" and row["episodes"] == 3
    d = np.array([0.6 - 0.5, 0.4 - 0.0, 0.9 - 0.8])
    half = stats.t.ppf(0.975, 2) * d.std(ddof=1) / np.sqrt(3)
    assert row["d_spl"] == pytest.approx(d.mean())
    assert (row["d_spl_lo"], row["d_spl_hi"]) == pytest.approx((d.mean() - half, d.mean() + half))
    assert row["d_success"] == pytest.approx(1 / 3)
    assert row["d_dts"] == pytest.approx(np.mean([-0.1, -2.5, -0.1]))
    assert row["spl_ratio"] == pytest.approx((0.6 + 0.4 + 0.9) / (0.5 + 0.0 + 0.8))
    assert "| new | 3 | 33.3 [" in paired_markdown([row])
    assert paired_rows([base, new], baseline="new")[0]["run"] == "base"
    with pytest.raises(ValueError, match="no run named 'nope'"):
        paired_rows([base, new], baseline="nope")


def test_agent_statistics_are_per_episode_means_of_the_records_that_carry_them(tmp_path: Path):
    from revolt.eval.report import agent_metric_means

    recs = [dict(r) for r in RECORDS]
    for r, (dec, back) in zip(recs, [(4, 1), (6, 3), (2, 0), (8, 2)]):
        r["agent_metrics"] = {"decisions": dec, "backtracks": back}
    recs[4]["agent_metrics"] = {"decisions": float("nan")}  # not finite: left out
    means = agent_metric_means(recs)
    assert set(means) == {"backtracks", "decisions"}
    m, lo, hi, n = means["decisions"]
    assert (m, n) == (pytest.approx(5.0), 4)
    assert (lo, hi) == pytest.approx(t_interval([4, 6, 2, 8]))
    assert means["backtracks"][0] == pytest.approx(1.5)
    _write_run(tmp_path / "run", recs)
    md = build_report([tmp_path / "run"])["markdown"]
    assert "## Agent statistics" in md
    lo, hi = t_interval([4, 6, 2, 8])
    assert f"| decisions | 5.00 [{lo:.2f}, {hi:.2f}] |" in md
    _write_run(tmp_path / "plain", RECORDS)  # records without agent statistics: no such section
    assert "Agent statistics" not in build_report([tmp_path / "plain"])["markdown"]
