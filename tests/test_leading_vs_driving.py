"""The shipped leading-vs-driving study loads and plans (its numbers are
docs/leading-vs-driving.md's, from running it; no run here)."""

from __future__ import annotations

from pathlib import Path

from herdphys.experiments.compare.plan import plan_compare
from herdphys.experiments.compare.variants import find_variants, load_variants

WORLDS = Path(__file__).resolve().parent.parent / "worlds"
WELFARE = ("cow_flight_seconds", "cow_running_seconds", "max_cow_speed", "herd_pressure_mean")


def study():
    return load_variants(find_variants("leading-vs-driving"), WORLDS)


def test_the_study_ships_and_is_found_by_its_name():
    path = find_variants("leading-vs-driving")
    assert path.is_file() and path.parent.name == "studies"


def test_it_pairs_leaders_and_drivers_on_each_herd_and_map_against_method_1():
    spec = study()
    assert spec.baseline == "M1"
    assert {v.name for v in spec.variants} >= {
        "M1", "M1 + layers", "M3", "M3 + layers", "collect_drive", "lead_herd",
        "collect_drive, 1 robot", "lead_herd, 1 robot"}
    names = {w.name for w in spec.worlds}
    for herd in ("members", "threat", "mixed-0.5", "strombom", "strombom-mixed-0.5",
                 "strombom-mixed-1"):
        assert {f"paper-{herd}", f"field-{herd}", f"{herd}-random-300"} <= names
    assert all(m in spec.metrics for m in (*WELFARE, "time_to_goal", "reached_goal",
                                           "cows_left_behind", "robot_cow_strikes"))


def test_its_quick_cut_plans_every_run_in_contact_mode(tmp_path):
    plan = plan_compare(study(), quick=True, out=tmp_path)
    assert len(plan.worlds) == 4
    assert {w.name for w in plan.worlds} == {"field-members", "field-threat", "field-strombom",
                                             "field-strombom-mixed-0.5"}
    for world in plan.worlds:
        assert "physics.collisions=true" in world.plan.overrides
        assert world.duration == 1500.0
        assert len(world.plan.combos) == 8 and len(world.plan.seeds) == 2
