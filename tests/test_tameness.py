"""The shipped tameness study loads and plans (what has been run of it is docs/cattle.md's;
no run here)."""

from __future__ import annotations

from pathlib import Path

from herdphys.experiments.compare.plan import plan_compare
from herdphys.experiments.compare.variants import find_variants, load_variants

WORLDS = Path(__file__).resolve().parent.parent / "worlds"
HERDS = ("tame", "zone-2", "zone-5", "zone-10", "zone-20")


def study():
    return load_variants(find_variants("tameness"), WORLDS)


def test_it_pairs_every_controller_on_herds_from_tame_to_wild_against_method_1():
    spec = study()
    assert spec.baseline == "M1"
    assert {v.name for v in spec.variants} == {
        "M1", "M1 + layers", "M3", "M3 + layers", "lead_herd", "collect_drive", "stockman"}
    names = {w.name for w in spec.worlds}
    for herd in HERDS:
        assert {f"paper-{herd}", f"{herd}-random-300"} <= names
    assert all(m in spec.metrics for m in ("time_to_goal", "cows_left_behind",
                                           "robot_cow_strikes", "cow_flight_seconds",
                                           "cow_deep_flight_seconds"))


def test_its_zones_spread_by_a_quarter_of_their_radius_with_the_point_of_balance():
    spec = study()
    assert "physics.collisions=true" in spec.common.assignments
    assert len(spec.worlds) == 10 and spec.seeds == 10
    for world in spec.worlds:
        sets = world.partial.assignments
        radius = [o for o in sets if o.startswith("herd.robots_as.threat.radius=")]
        if "tame" in world.name:
            assert "herd.robots_as=member" in sets and not radius
            continue
        r = float(radius[0].split("=")[1])
        assert f"herd.robots_as.threat.radius_sd={r / 4}" in sets
        assert "herd.robots_as.threat.balance=true" in sets


def test_its_quick_form_runs_two_herds_of_the_papers_map_at_two_seeds(tmp_path):
    plan = plan_compare(study(), quick=True, out=tmp_path)
    assert {w.name for w in plan.worlds} == {"paper-tame", "paper-zone-10"}
    for world in plan.worlds:
        assert len(world.plan.combos) == 7 and len(world.plan.seeds) == 2
