"""Planning a loaded world's path: the step after validation that turns ``path: {plan: ...}``
into waypoints.

:func:`herdphys.io.loading.load_world` takes this step itself (``plan=True``, the default), so a
run folder's ``world.yaml`` holds the planned waypoints and reruns without planning;
``herdphys plan`` loads with ``plan=False`` and calls :func:`path_plan_for` to show the plan. A
world with no path, or with waypoints of its own, is left as it is. When no path exists the error
names ``path.plan`` (or ``path.plan.method`` when OMPL is missing), as the file's or as
``--set``'s, like every loading error.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from herdphys.io.overrides import set_paths_of, source_of
from herdphys.schema.errors import WorldError
from herdphys.schema.renames import old_names
from herdphys.schema.wording import Loc, key_path
from herdphys.schema.world import World

if TYPE_CHECKING:
    from herdphys.planning import PathPlan

__all__ = ["path_plan_for", "plan_world_path", "planned", "planning_module"]

__getattr__ = old_names(__name__, {"plan_for": "path_plan_for"}, globals())

Fail = Callable[[Loc, str], WorldError]
"""Makes the error for a problem at a key (naming the file or ``--set``)."""


def planning_module() -> Any:
    """:mod:`herdphys.planning`, imported on first use (it loads shapely)."""
    import herdphys.planning

    return herdphys.planning


def planned(world: World, source: str, set_paths: Sequence[Loc] = ()) -> World:
    """``world`` with its ``path.plan`` planned into waypoints (the world itself if it has no
    plan); ``set_paths`` are the keys ``--set`` gave, for naming who asked for what."""
    if world.path is None or world.path.plan is None:
        return world
    result = plan_world_path(world, _failing(source, set_paths))
    return planning_module().planned_world(world, result)


def plan_world_path(world: World, fail: Fail) -> PathPlan:
    """Plan ``world``'s ``path.plan``: a :class:`herdphys.planning.PathPlan`, or a
    WorldError at ``path.plan`` (from ``fail(loc, message)``) when there is no path."""
    planning = planning_module()
    try:
        return planning.plan_path(world)
    except planning.PlannerMissing as exc:
        raise fail(("path", "plan", "method"), f"rrt_star needs OMPL: {exc}") from None
    except planning.NoPath as exc:
        raise fail(("path", "plan"), str(exc)) from None


def path_plan_for(world: World, source: str, overrides: Sequence[str] = ()) -> PathPlan:
    """:func:`plan_world_path` with errors naming ``source``, or ``--set`` where one of the
    ``overrides`` set the key, as the loader names them."""
    return plan_world_path(world, _failing(source, set_paths_of(overrides)))


def _failing(source: str, set_paths: Sequence[Loc]) -> Fail:
    def fail(loc: Loc, message: str) -> WorldError:
        return WorldError(source_of(loc, source, set_paths), key_path(loc), message)

    return fail
