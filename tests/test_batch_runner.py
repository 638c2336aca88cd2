"""The batch runner: every job of many runs goes through run_tasks, whose values come back in
the tasks' order whatever order they finished in, and Kept, which lets a stopped batch go on."""

from __future__ import annotations

import json

import pytest

from herdphys.experiments.batch.runner import Kept, run_tasks
from herdphys.schema.errors import UsageError


class Backwards:
    """An executor that finishes its tasks last first (as a pool may), and says if closed."""

    description = "backwards"
    slots = 1
    closed: bool | None = None

    def map_unordered(self, fn, tasks):
        for task in reversed(list(tasks)):
            try:
                yield task, fn(task), None
            except Exception as exc:
                yield task, None, exc

    def close(self, abort=False):
        self.closed = abort


def test_the_values_come_back_in_the_tasks_order_whatever_order_they_finished_in():
    finished = []
    values = run_tasks(lambda x: x * x, [1, 2, 3, 4], executor=Backwards(),
                       each=lambda task, value: finished.append(task))
    assert values == [1, 4, 9, 16]
    assert finished == [4, 3, 2, 1]


def test_a_task_given_twice_has_a_value_in_each_of_its_places():
    task = (1,)
    assert run_tasks(str, [task, (2,), task], executor=Backwards()) == ["(1,)", "(2,)", "(1,)"]


def test_a_failed_task_stops_the_batch_unless_it_is_made_a_value():
    def half(x):
        if x == 3:
            raise ValueError("odd")
        return x / 2

    with pytest.raises(ValueError, match="odd"):
        run_tasks(half, [2, 3, 4], executor="serial")
    got = run_tasks(half, [2, 3, 4], executor=Backwards(),
                    failed=lambda task, error: f"{task}: {error}")
    assert got == [1.0, "3: odd", 2.0]


def test_an_executor_given_is_left_open_and_none_is_made_for_no_tasks():
    given = Backwards()
    run_tasks(abs, [-1], executor=given)
    assert given.closed is None
    assert run_tasks(abs, [], executor="no such executor") == []   # nothing to run: none made


def test_kept_values_go_on_where_a_stopped_batch_stopped(tmp_path):
    path = tmp_path / "out" / "kept.jsonl"
    kept = Kept(path, {"batch": 1}, lambda v: {"x": v}, lambda d: d["x"])
    kept.add(Kept.key((1, 0)), 0.1 + 0.2)
    kept.add(Kept.key((2, 0)), 1e-300)
    with path.open("a") as fh:
        fh.write('{"key": "[3, 0]", "val')      # cut short when the process was killed
    again = Kept(path, {"batch": 1}, lambda v: {"x": v}, lambda d: d["x"])
    again.load("a batch")
    assert again.values == {"[1, 0]": 0.1 + 0.2, "[2, 0]": 1e-300}   # the same bits
    again.add(Kept.key((3, 0)), 3.0)
    lines = path.read_text().splitlines()
    assert json.loads(lines[0]) == {"batch": 1}
    assert len(lines) == 4 and all(json.loads(line) for line in lines)


def test_another_batchs_kept_file_is_refused_in_one_line(tmp_path):
    path = tmp_path / "kept.jsonl"
    Kept(path, {"runs": 2}, str, str).add("a", "x")
    with pytest.raises(UsageError, match=r"holds a calibration with other arguments \(kept"):
        Kept(path, {"runs": 3}, str, str).load("a calibration")
