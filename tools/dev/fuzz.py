"""Fuzz world loading and the first steps with many generated worlds (the suite runs a few).

    python tools/dev/fuzz.py --examples 2000 [--only valid corrupted text command extremes]
        [--seed N]
    python tools/dev/fuzz.py --findings --examples 500


Each kind of input (see ``tools/shared/fuzzing.py``) gets ``--examples`` examples: valid worlds,
corrupted worlds, world files as odd text, the command line on such files, and ``check`` of
worlds with one numeric key (any key of the schema) at an extreme of floats or whole numbers.
Every outcome must be a run, one line per problem (exit 2) or a fault (exit 1). The first
failure of a kind is shrunk by hypothesis to a small reproducer and printed; the tool exits 1 if
any kind failed.
Without ``--seed`` every call tries new examples.

``--findings`` looks past the rule: it steps generated worlds (valid and corrupted) for longer and
lists those whose bodies leave anything physical behind, or whose metrics are not numbers,
without a fault, each with its world as a reproducer.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from tools.shared.fuzzing import (
    corrupted_worlds,
    expected_of_valid,
    extreme_cases,
    outcome_of_command,
    outcome_of_extreme,
    outcome_of_file,
    outcome_of_world,
    simulation_findings,
    valid_worlds,
    yaml_texts,
)

KINDS = {
    "valid": (valid_worlds, outcome_of_world),
    "corrupted": (corrupted_worlds, outcome_of_world),
    "text": (yaml_texts, outcome_of_file),
    "command": (yaml_texts, lambda data: outcome_of_command(data, run=True)),
    "extremes": (extreme_cases, outcome_of_extreme),
}


def fuzz(kind: str, examples: int, base_seed: int | None) -> tuple[collections.Counter, str]:
    """Run one kind; returns the outcome counts and the failure report ('' if none)."""
    strategy, outcome = KINDS[kind]
    counts: collections.Counter = collections.Counter()

    @settings(max_examples=examples, deadline=None, database=None, print_blob=True,
              suppress_health_check=list(HealthCheck))
    @given(strategy())
    def prop(value: object) -> None:
        result = outcome(value)
        if kind == "valid":
            assert result in expected_of_valid(value), result  # type: ignore[arg-type]
        counts[result] += 1

    if base_seed is not None:
        prop = seed(base_seed)(prop)
    try:
        prop()
    except Exception as exc:
        notes = "\n".join(getattr(exc, "__notes__", []))
        return counts, "".join(traceback.format_exception(exc)) + notes
    return counts, ""


def findings(examples: int, base_seed: int | None, limit: int = 10) -> list[tuple[str, str]]:
    """Up to ``limit`` (finding, world as YAML) pairs, one per distinct kind of finding."""
    import yaml

    seen: dict[str, tuple[str, str]] = {}

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.one_of(valid_worlds(), corrupted_worlds()))
    def look(world: dict) -> None:
        for text in simulation_findings(world):
            kind = text.split(":", 1)[-1].split(" m ")[0][:40] if text.startswith("step") else text
            if kind not in seen and len(seen) < limit:
                seen[kind] = (text, yaml.safe_dump(world, sort_keys=False))

    if base_seed is not None:
        look = seed(base_seed)(look)
    look()
    return list(seen.values())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=500, help="examples per kind")
    parser.add_argument("--only", nargs="+", choices=list(KINDS), default=list(KINDS))
    parser.add_argument("--seed", type=int, default=None, help="repeat a fuzzing run exactly")
    parser.add_argument("--findings", action="store_true",
                        help="list worlds the simulation lets go unphysical without a fault")
    args = parser.parse_args()
    if args.findings:
        found = findings(args.examples, args.seed)
        for text, world in found:
            print(f"FINDING: {text}\n{world}")
        print(f"{len(found)} finding(s) in {args.examples} examples")
        return 0
    failed = False
    for kind in args.only:
        start = time.perf_counter()
        counts, failure = fuzz(kind, args.examples, args.seed)
        spent = time.perf_counter() - start
        tally = ", ".join(f"{n} {what}" for what, n in sorted(counts.items()))
        print(f"{kind:<10} {sum(counts.values()):>6} examples in {spent:6.1f} s: {tally}")
        if failure:
            failed = True
            print(f"FAILED ({kind}):\n{failure}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
