"""One command for the table: ``revolt-eval -m sweep=results_table`` (fixed layout, resumable), then
``revolt-report --table`` (paired tables; exit 2 naming a short or missing row)."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

from revolt.eval.report import load_run, paired_markdown, paired_rows
from revolt.eval.report import Run
from revolt.eval.table import ABLATION_BASELINE, BASELINE, CONTRASTS, ablation_rows, contrast_markdown, sweep_rows

CONF = Path(__file__).resolve().parents[2] / "revolt" / "conf"
ROWS = ["frontier", "random", "revolt_i", "abl_no_bonus"]


def test_the_sweep_lists_every_table_row_once_in_table_order():
    rows = sweep_rows()
    assert sorted(rows) == sorted(p.stem for p in (CONF / "table_row").glob("*.yaml")) and len(set(rows)) == len(rows)
    assert rows[0] == BASELINE and ABLATION_BASELINE in rows
    assert ablation_rows(rows) == ["abl_no_priors", "abl_no_bonus", "abl_no_distance", "abl_cooccurrence"]


def _sweep(cli_env, tmp_path: Path, sweep_dir: Path) -> subprocess.CompletedProcess:
    # a few rows, shrunk: 2 val episodes of one small house each, 30 steps
    return subprocess.run(
        ["revolt-eval", "-m", "sweep=results_table", f"table_row={','.join(ROWS)}", "split=val", "episodes=2",
         "dataset.houses=1", "dataset.episodes_per_house=2", "simulator.grammar=default", "eval.max_steps=30",
         "eval.progress=false", f"hydra.sweep.dir={sweep_dir}"],
        env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=900)


def _report(cli_env, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["revolt-report", "--table", *args], env=cli_env, cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)


def test_sweep_runs_the_rows_into_a_fixed_layout_resumes_and_report_rebuilds_the_paired_tables(cli_env, tmp_path):
    sweep = tmp_path / "table"
    out = _sweep(cli_env, tmp_path, sweep)
    assert out.returncode == 0, out.stderr[-3000:]
    for row in ROWS:  # <sweep dir>/<row>/, each row its own configuration and label
        meta = json.loads((sweep / row / "run.json").read_text())
        assert meta["name"] == row and meta["selected"] == 2
        assert len((sweep / row / "episodes.jsonl").read_text().splitlines()) == 2
    agents = {row: json.loads((sweep / row / "run.json").read_text())["config"]["agent"] for row in ROWS}
    assert agents["frontier"]["type"] == "frontier" and agents["random"]["type"] == "random"
    assert agents["revolt_i"]["type"] == "revolt" and agents["abl_no_bonus"]["type"] == "revolt"
    # value: null, agent=revolt's own (scene_graph)
    assert json.loads((sweep / "revolt_i" / "run.json").read_text())["config"].get("value") is None
    assert json.loads((sweep / "abl_no_bonus" / "run.json").read_text())["config"]["reasoner"]["type"] == "uct"
    def records() -> dict[str, list[str]]:  # a resume rewrites the kept records in index order: compare as sets
        return {row: sorted((sweep / row / "episodes.jsonl").read_text().splitlines()) for row in ROWS}

    before = records()

    # the same command again resumes every row: nothing is run twice
    again = _sweep(cli_env, tmp_path, sweep)
    assert again.returncode == 0, again.stderr[-3000:]
    assert records() == before  # the same records, timings included: none was run again
    assert (again.stdout + again.stderr).count("2 already finished, 0 to run") == len(ROWS)

    # the table from those rows: the same numbers as revolt-report's paired rows
    rep = _report(cli_env, tmp_path, str(sweep), "--rows", ",".join(ROWS))
    assert rep.returncode == 0, rep.stderr
    md = (sweep / "table.md").read_text()
    assert md.strip() == rep.stdout.strip()
    runs = {r: load_run(sweep / r) for r in ROWS}
    for r in runs:
        runs[r].name = r
    vs_frontier = paired_markdown(paired_rows(list(runs.values()), "frontier"))
    vs_full = paired_markdown(paired_rows([runs["revolt_i"], runs["abl_no_bonus"]], "revolt_i"))
    assert vs_frontier in md and vs_full in md
    assert "Paired differences against **frontier**" in md and "Paired differences against **revolt_i**" in md
    assert "## How the episodes ended" in md and "| random | 2 |" in md

    # every row of the preset by default: the first one not run is named, exit 2
    full = _report(cli_env, tmp_path, str(sweep))
    assert full.returncode == 2 and full.stderr.strip().splitlines() == [
        f"error: row room_oracle: no run in {sweep / 'room_oracle'} (run `revolt-eval -m sweep=results_table`, "
        "or `table_row=room_oracle` for this row)"]
    # a row with fewer episodes than it selected
    ep = sweep / "random" / "episodes.jsonl"
    ep.write_text(ep.read_text().splitlines()[0] + "\n")
    short = _report(cli_env, tmp_path, str(sweep), "--rows", ",".join(ROWS))
    assert short.returncode == 2 and short.stderr.strip().splitlines() == [
        f"error: row random: 1 of 2 episodes finished in {sweep / 'random'}; re-run the sweep command to resume it"]


def test_every_table_row_composes_and_builds_its_agent(compose):
    from omegaconf import OmegaConf

    from revolt.agents.base import build_agent

    for row in sweep_rows():
        cfg = compose("eval", ["sweep=results_table", f"table_row={row}", "dataset.houses=2",
                               "dataset.episodes_per_house=1"], return_hydra_config=True)
        assert cfg.name == row and cfg.split == "test" and cfg.episodes == 300
        assert cfg.hydra.sweep.subdir == row and OmegaConf.select(cfg, "hydra.sweep.dir") == "multirun/results_table"
        if row in ("frontier_c", "revolt_c"):
            assert cfg.eval.mode == "continuous"
        if row == "sf_scene_graph":
            assert cfg.agent.type == "semantic_frontier" and cfg.value.type == "scene_graph"
        if row not in ("category_oracle",):  # its table is estimated on the train split when built (test_configs)
            build_agent(cfg)


def _run(name: str, spl: list[float]) -> Run:
    recs = [{"id": f"e{i}", "success": float(v > 0), "spl": v, "softspl": v, "dts": 1.0 - v} for i, v in enumerate(spl)]
    return Run(name=name, dirs=[], meta={}, records=recs)


def test_the_contrasts_pair_the_rows_that_answer_one_question_each():
    rows = sweep_rows()
    for row, against, _ in CONTRASTS:  # every contrast names rows of the table
        assert row in rows and against in rows
    # revolt_i − sf_scene_graph: SPL 0.4 vs 0.2 on the two common episodes (a third only one row has)
    runs = [_run("revolt_i", [0.4, 0.4, 0.9]), _run("sf_scene_graph", [0.2, 0.2]), _run("frontier", [0.1, 0.3])]
    md = contrast_markdown(runs)
    lines = [ln for ln in md.splitlines() if ln.startswith("| revolt_i − sf_scene_graph")]
    assert len(lines) == 1
    cells = [c.strip() for c in lines[0].split("|")[1:-1]]
    assert cells[2] == "2" and cells[4].startswith("0.200") and cells[5] == "2.00×"
    assert "frontier_c" not in md  # its rows were not asked
    assert contrast_markdown([_run("frontier", [0.1])]) == ""
