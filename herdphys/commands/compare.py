"""``herdphys compare VARIANTS.yaml --out DIR``: every variant against the baseline, paired by
seed, world by world.

Or without a file: ``compare --world W [--world W2] [--set KEY=VALUE] --variant
NAME='{yaml}' ... --baseline NAME --out DIR``. A bare name (``compare layers``) is a study
that ships with herdphys. The runs go through the sweep machinery (resume, pool or Dask,
plugins shipped, failed runs as failed rows); ``DIR/report.md``, ``runs.csv``,
``paired.csv`` and ``figures/`` are the answer. See :mod:`herdphys.experiments.compare.run`
and docs/compare.md.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from herdphys.commands.common import add_executor_arguments, check_executor_arguments
from herdphys.schema.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("variants", nargs="?", default=None, metavar="VARIANTS",
                        help="variants file (YAML); a bare name is a shipped study: layers, "
                             "robots")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder: report.md, runs.csv, paired.csv, figures/")
    parser.add_argument("--world", action="append", default=[], metavar="WORLD",
                        help="without a file: a world file or glob (repeatable)")
    parser.add_argument("--variant", action="append", default=[], metavar="NAME=YAML",
                        help="without a file: a variant, a partial world merged onto every "
                             "world (repeatable): gentle='{controller: {collision_aware: "
                             "[gentle]}}'")
    parser.add_argument("--set", dest="common", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="without a file: set a world key for every world and variant "
                             "(repeatable), as a run's --set: --set physics.collisions=true")
    parser.add_argument("--baseline", default=None, metavar="NAME",
                        help="without a file: the variant the others are compared with")
    parser.add_argument("--metric", action="append", default=[], metavar="NAME",
                        help="without a file: a metric to compare (repeatable; default a "
                             "standard set)")
    parser.add_argument("--seeds", type=int, default=None, metavar="N",
                        help="seeds per world and variant (default the file's, or 20)")
    parser.add_argument("--seed", type=int, default=None, metavar="BASE",
                        help="base seed of every world's runs (default each world's own)")
    parser.add_argument("--quick", action="store_true",
                        help="fewer seeds and shorter runs, as the file's quick: says "
                             "(default 3 seeds, runs cut at 1500 s); the report says what "
                             "was cut")
    add_executor_arguments(parser)
    parser.add_argument("--force", action="store_true",
                        help="discard what DIR holds and start over")
    parser.add_argument("--dry-run", action="store_true",
                        help="check everything, list the runs and the first run's command, "
                             "run nothing")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar and no report (warnings and errors still show)")


def main(args: argparse.Namespace) -> int:
    from herdphys.experiments.compare.plan import check_seed_options, plan_compare
    from herdphys.experiments.compare.variants import find_variants, inline_spec, load_variants

    check_executor_arguments(args)
    check_seed_options(args.seeds, args.seed)
    inline = [name for name, given in (("--world", args.world), ("--variant", args.variant),
                                       ("--baseline", args.baseline),
                                       ("--metric", args.metric), ("--set", args.common))
              if given]
    if args.variants is not None and inline:
        raise UsageError(f"{inline[0]}: give a variants file or --world, --variant and "
                         "--baseline, not both")
    if args.variants is not None:
        spec = load_variants(find_variants(args.variants))
    else:
        spec = inline_spec(args.world, args.variant, args.baseline, args.metric, args.common)
    plan = plan_compare(spec, quick=args.quick, seeds=args.seeds, base_seed=args.seed,
                        out=args.out)
    return run_compare_plan(plan, args, command_line(args))


def run_alias(old: str, study: str, args: argparse.Namespace,
              refused: dict[str, str]) -> int:
    """A study's old command (``layer-study``): say which comparison it is now, then run it
    with the same options; an option the comparison has no place for is one line naming
    what to run instead, and exit 2 (``refused``: the option and that advice)."""
    for flag, advice in refused.items():
        if getattr(args, "plugins" if flag == "--plugin" else flag.removeprefix("--"), None):
            raise UsageError(f"{old} {flag}: {old} is now compare {study}, which takes no "
                             f"{flag}; {advice}")
    argv = [study, "--out", str(args.out)]
    seeds = None if args.quick else args.seeds   # as the study did: --quick's seeds win
    for flag, value in (("--seeds", seeds), ("--seed", args.seed), ("--workers", args.workers)):
        if value is not None:
            argv += [flag, str(value)]
    if args.executor != "processes":
        argv += ["--executor", args.executor]
    argv += [flag for flag, on in (("--quick", args.quick), ("--force", args.force),
                                   ("--dry-run", args.dry_run), ("--quiet", args.quiet)) if on]
    plugins = list(getattr(args, "plugins", []))
    command = shlex.join(["python", "-m", "herdphys", "compare", *argv,
                          *(part for ref in plugins for part in ("--plugin", ref))])
    print(f"{old} is now compare {study} (the same runs and numbers; its report is "
          f"{args.out / 'report.md'}): running {command}", file=sys.stderr)
    parser = argparse.ArgumentParser(prog="herdphys compare")
    add_arguments(parser)
    compare_args = parser.parse_args(argv)
    compare_args.plugins = plugins
    return main(compare_args)


def run_compare_plan(plan: object, args: argparse.Namespace, command: str) -> int:
    """Print what will run, then run it (or, with ``--dry-run``, stop there)."""
    from herdphys.experiments.batch.sweep import SweepInterrupted
    from herdphys.experiments.compare.plan import ComparePlan
    from herdphys.experiments.compare.report import everywhere
    from herdphys.experiments.compare.run import run_compare
    from herdphys.io.world_warnings import world_warnings

    assert isinstance(plan, ComparePlan)
    seen: set[str] = set()
    for world in plan.worlds:
        for combo in world.plan.combos:
            for warning in world_warnings(combo.world, world.plan.world_path):
                if warning not in seen:
                    seen.add(warning)
                    print(f"warning: {warning}", file=sys.stderr)
    report = not args.quiet
    dry_run = getattr(args, "dry_run", False)
    if report or dry_run:
        n = len(plan.worlds)
        print(f"compare: {n} world{'s' if n != 1 else ''} x {len(plan.variants)} variants x "
              f"{plan.seeds} seeds = {plan.size} runs, against {plan.baseline} -> {args.out}")
        if plan.quick is not None:
            print(plan.quick.describe())
    if dry_run:
        for world in plan.worlds:
            print(f"  world {world.name}: {world.plan.world_path}"
                  + "".join(f" --set {s}" for s in world.plan.overrides))
        for combo in plan.worlds[0].plan.combos:
            print(f"  variant {combo.values[0]}: "
                  f"{' '.join(combo.assignments) or '(the world as it is)'}")
        print(f"first run alone: {plan.first_command()}")
        return 0
    try:
        result = run_compare(
            plan, args.out, executor=args.executor, workers=args.workers, force=args.force,
            progress=report and sys.stdout.isatty(),
            log=print if report else None, command=command)
    except SweepInterrupted as stop:
        print(f"interrupted: {stop.done} of {stop.total} runs of one world are in "
              f"{stop.out}; run the same command again to go on", file=sys.stderr)
        return 130
    if result.failed:
        print(f"warning: {result.failed} run(s) failed (see the error column of "
              f"{args.out / 'runs.csv'})", file=sys.stderr)
    if report:
        rate = result.runs_per_second
        if result.ran:
            print(f"ran {result.ran} runs in {result.elapsed_s:.1f} s on {result.executor}"
                  + (f": {rate:.2f} runs/s" if rate else ""))
        else:
            print(f"nothing to run: all {plan.size} runs are in {args.out / 'sweeps'}")
    if report:
        for line in [*everywhere(plan, result.paired), *everywhere(plan, result.contrasts)]:
            print(line.replace("**", "").replace("`", ""))
        print(f"report: {args.out / 'report.md'}")
    return 0


def command_line(args: argparse.Namespace) -> str:
    """The command that made a comparison, for its report (plugins included)."""
    parts = ["python", "-m", "herdphys", "compare"]
    if args.variants is not None:
        parts.append(args.variants)
    for flag, values in (("--world", args.world), ("--set", args.common),
                         ("--variant", args.variant), ("--metric", args.metric),
                         ("--plugin", getattr(args, "plugins", []))):
        for v in values:
            parts += [flag, v]
    if args.baseline is not None:
        parts += ["--baseline", args.baseline]
    for flag, v in (("--seeds", args.seeds), ("--seed", args.seed)):
        if v is not None:
            parts += [flag, str(v)]
    if args.quick:
        parts.append("--quick")
    parts += ["--out", str(args.out)]
    return shlex.join(parts)
