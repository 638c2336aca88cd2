"""Property-based fuzzing: whatever a world file holds, the answer is a run, one line per
problem (exit 2) or a fault (exit 1), never a traceback; and ``check`` answers every numeric key
at the extremes of floats and whole numbers. ``tools/dev/fuzz.py`` runs thousands."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from tools.shared.fuzzing import (
    corrupted_worlds,
    expected_of_valid,
    extreme_cases,
    extremes,
    outcome_of_command,
    outcome_of_extreme,
    outcome_of_file,
    outcome_of_world,
    valid_worlds,
    yaml_texts,
)

OUTCOMES = ("ran", "bad input", "fault", "known finding")   # FINDINGS: tools/shared/fuzzing.py
SUITE = settings(max_examples=50, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@SUITE
@given(valid_worlds())
def test_a_generated_valid_world_loads_and_steps(world):
    assert outcome_of_world(world) in expected_of_valid(world)


@SUITE
@given(corrupted_worlds())
def test_a_corrupted_world_runs_or_is_refused_in_words_or_faults(world):
    assert outcome_of_world(world) in OUTCOMES


@SUITE
@given(yaml_texts())
def test_any_world_file_text_runs_or_is_refused_in_words_or_faults(data):
    assert outcome_of_file(data) in OUTCOMES


@settings(SUITE, max_examples=20)
@given(yaml_texts())
def test_the_command_line_answers_any_world_file_with_exit_0_1_or_2(data):
    assert outcome_of_command(data, run=True) in OUTCOMES


@settings(SUITE, max_examples=40)
@given(extreme_cases())
def test_check_answers_any_numeric_key_at_an_extreme_in_words(case):
    assert outcome_of_extreme(case) in ("ran", "bad input")


def test_the_extremes_reach_every_numeric_key_of_the_schema():
    keys = {".".join(str(t) for t in at if not isinstance(t, int)) for _, at, _ in extremes()}
    for key in ("herd.start.radius", "herd.count", "herd.spacing", "robots.start.radius",
                "robots.unicycle.grip", "terrain.cow_speed_factor", "physics.hash_cell",
                "controller.explore.ramp", "controller.collision_aware.back_off_speed",
                "danger.k_obst", "fences.thickness", "output.record_cows.every", "seed",
                "time.substeps"):
        assert key in keys, key
