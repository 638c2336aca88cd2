"""tools/studies/layers_table.py: the layers study's tables, with paired differences."""

from __future__ import annotations

import csv
from pathlib import Path

from tools.studies import layers_table

FIELDS = ("world", "variant", "seed", "status", "reached_goal", "robot_cow_strikes",
          "time_to_goal", "formation_error_mean", "cow_fence_seconds", "leader_blocked_seconds")


def write_runs(folder: Path, rows: list[tuple]) -> None:
    with (folder / "runs.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(FIELDS)
        writer.writerows(rows)


def test_a_variant_is_paired_by_seed_with_its_worlds_baseline(tmp_path):
    write_runs(tmp_path, [
        ("crossing-m1", "none", "1", "ok", "true", "10", "100", "0", "0", "4"),
        ("crossing-m1", "none", "2", "ok", "true", "20", "200", "0", "0", "6"),
        ("crossing-m1", "gentle", "1", "ok", "true", "1", "110", "0", "0", "4"),
        ("crossing-m1", "gentle", "2", "ok", "false", "3", "", "0", "0", "6"),
    ])
    lines = layers_table.tables(tmp_path / "runs.csv", "none")
    assert lines[0] == "#### crossing"
    none, gentle = lines[4], lines[5]
    assert none.startswith("| Method 1 | none | 100% | 15.0 | 150 |")
    # strikes: differences -9 and -17, mean -13; time: only seed 1 reached in both, so no pair
    assert gentle.startswith("| Method 1 | gentle | 50% | 2.0 (-13.0 [")
    assert "| 110 |" in gentle


def test_a_folder_without_runs_is_one_line_and_exit_2(tmp_path, capsys):
    assert layers_table.main([str(tmp_path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
