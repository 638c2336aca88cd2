"""What an environment is made of besides its world: action, observation and reward options.

The options are frozen dataclasses (as Gymnasium's own parameters are), read from the keyword
arguments of ``gymnasium.make("herdphys/Herding-v0", world=PATH, **options)`` or
``herdphys.envs.parallel_env(world=PATH, **options)``; an unknown or bad option is a one-line
:class:`~herdphys.schema.errors.UsageError` naming it (an unknown one is also a ``TypeError``, in
Python's own words, as any constructor's: see :class:`UnknownOption`). No gymnasium import
here: the learned-policy controller rebuilds the same observation from these options without
the ``rl`` extra.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Literal

from herdphys.schema.errors import UsageError

DEFAULT_WORLD = "worlds/paper-fixed-gain.yaml"
"""The paper's world (the shipped one, found from any folder): what the environments
(``gymnasium.make``'s ids, ``env()``, ``parallel_env()``) run without a ``world``."""

ActionMode = Literal["leader", "robots"]
ObservationMode = Literal["vector", "dict"]
AfterEnd = Literal["raise", "noop", "reset"]
MissingAgents = Literal["error", "zero"]
ObservationScale = Literal["raw", "normalized"]


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's terms (see docs/rl.md). Each step's reward is

    ``progress * (metres the herd centre advanced) - outside * (seconds it spent outside the
    bounds) - danger * (cow-seconds inside danger regions) - strike * (robot-cow strikes)
    - time * (seconds) + goal * (1 on reaching the goal) - fault * (1 on a simulation fault)``.

    Progress is along the path (the arc length of the herd centre's nearest path point), or
    toward the goal in a world without a path. It telescopes: an episode's progress reward is the
    distance gained from start to end, so it cannot be farmed by going back and forth.
    """

    progress: float = 1.0
    """Per metre of progress of the herd centre."""
    outside: float = 0.1
    """Per second the herd centre is farther than the bound ``d`` from the path."""
    danger: float = 0.01
    """Per cow-second inside a danger region."""
    strike: float = 1.0
    """Per robot-cow strike (contact mode: a contact begun faster than metrics.strike_speed)."""
    time: float = 0.0
    """Per second, whatever happens (a push to finish sooner)."""
    goal: float = 100.0
    """Once, when the herd centre enters the goal."""
    fault: float = 100.0
    """Once, when the simulation ends on a state that is not physical (a robot run off far
    outside the map, say)."""

    def as_array(self) -> list[float]:
        return [self.progress, self.outside, self.danger, self.strike, self.time, self.goal,
                self.fault]


TERM_NAMES = ("progress", "outside", "danger", "strike", "time", "goal", "fault")
"""The reward's terms, in :meth:`RewardWeights.as_array`'s order (``info["reward_terms"]``)."""
TERM_SIGNS = (1.0, -1.0, -1.0, -1.0, -1.0, 1.0, -1.0)


@dataclass(frozen=True)
class EnvOptions:
    """Every option of the environments (all keyword arguments but ``world``)."""

    action: ActionMode = "leader"
    """``leader``: the action is the leader's velocity and the followers move by the world's
    formation; ``robots``: the action is every robot's velocity (the PettingZoo environment
    always gives each robot its own)."""
    observation: ObservationMode = "vector"
    """``vector``: one flat Box; ``dict``: a Dict space of the same named blocks."""
    max_speed: float | None = None
    """m/s an action of 1 stands for (each component); default ``robots.drive.max_speed``."""
    action_repeat: int = 1
    """Simulation steps each action is held for (one env step = this many ``dt``)."""
    danger: bool | None = None
    """Include the nearest danger region in the observation; default: if the world has any."""
    fence: bool | None = None
    """Include the nearest fence in the observation; default: if the world has any."""
    lookahead: float | None = None
    """How far ahead along the path (m) the ``path_ahead`` point is; default the bound ``d``."""
    length_scale: float | None = None
    """Metres that observed positions are divided by; default a quarter of the map's larger
    side (``raw``) or the map's diagonal (``normalized``)."""
    observation_scale: ObservationScale = "normalized"
    """``raw``: lengths over ``length_scale``, bounds any living state stays within (wide);
    ``normalized``: each block over its natural scale (map diagonal, herd radius, twice the
    path bound, ``max_speed``) and clipped to tight bounds, [-1, 1] or [0, 1] (docs/rl.md)."""
    reward: RewardWeights = field(default_factory=RewardWeights)
    overrides: tuple[str, ...] = ()
    """``key.path=value`` overrides of the world file, as ``--set`` takes them."""
    render_size: tuple[int, int | None] | None = (640, None)
    """Frame size of ``render_mode="rgb_array"`` (width, height or None: the world's aspect)."""
    render_speed: float = 300.0
    """``render_mode="human"``: sim seconds per wall second of the live window."""
    jit: bool | None = True
    """Compile the kernels (True), plain Python (False), or decide per world (None)."""
    max_cycles: int | None = None
    """Environment steps after which an episode is truncated (PettingZoo's name; each is
    ``action_repeat`` simulation steps); default: only the world's duration truncates."""
    after_end: AfterEnd = "raise"
    """A step after the episode's end: ``raise`` (an error: call reset), ``noop`` (nothing
    happens: the last observation again, reward 0, the same end flags; PettingZoo: empty
    dicts, no agent is left) or ``reset`` (Gymnasium's next-step autoreset: the step resets and
    returns the new episode's first observation, reward 0, not ended)."""
    missing_agents: MissingAgents = "error"
    """PettingZoo: a live agent missing from ``step``'s actions is an error naming it
    (``error``), or stands still (``zero``: a zero action). An unknown agent is always an
    error."""


_REWARD_FIELDS = {f.name for f in dataclasses.fields(RewardWeights)}


class UnknownOption(UsageError, TypeError):
    """A keyword the environment does not take. A ``TypeError`` worded as Python words one
    (``HerdingEnv.__init__() got an unexpected keyword argument 'frameskip'``), because
    libraries probe constructors that way (TorchRL's ``GymEnv`` passes ``frameskip`` and drops
    it on that error), and a :class:`~herdphys.schema.errors.UsageError`, so that ``except
    UsageError`` still catches it; the nearest option and the list follow Python's words."""


def parse_options(values: dict[str, Any], owner: str = "EnvOptions") -> EnvOptions:
    """Options from keyword arguments; ``reward`` may be a mapping of weights. ``owner`` is the
    class whose ``__init__`` took them (named in an unknown option's error)."""
    names = [f.name for f in dataclasses.fields(EnvOptions)]
    for key in values:
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise UnknownOption(f"{owner}.__init__() got an unexpected keyword argument "
                                f"'{key}' (herdphys env: unknown option '{key}'; {hint}"
                                f"options: {', '.join(names)})")
    values = dict(values)
    reward = values.get("reward")
    if isinstance(reward, dict):
        for key in reward:
            if key not in _REWARD_FIELDS:
                raise UsageError(f"herdphys env: reward.{key}: unknown term; terms: "
                                 f"{', '.join(TERM_NAMES)}")
        values["reward"] = RewardWeights(**{k: float(v) for k, v in reward.items()})
    elif reward is not None and not isinstance(reward, RewardWeights):
        raise UsageError("herdphys env: reward: must be a mapping of term weights")
    if "overrides" in values:
        values["overrides"] = tuple(values["overrides"])
    if "render_size" in values and values["render_size"] is not None:
        values["render_size"] = tuple(values["render_size"])
    options = EnvOptions(**values)
    _check(options)
    return options


def _check(o: EnvOptions) -> None:
    def bad(key: str, message: str) -> UsageError:
        return UsageError(f"herdphys env: {key}: {message}")

    if o.action not in ("leader", "robots"):
        raise bad("action", f"must be 'leader' or 'robots', not {o.action!r}")
    if o.observation_scale not in ("raw", "normalized"):
        raise bad("observation_scale", f"must be 'raw' or 'normalized', not "
                  f"{o.observation_scale!r}")
    if o.observation not in ("vector", "dict"):
        raise bad("observation", f"must be 'vector' or 'dict', not {o.observation!r}")
    if isinstance(o.action_repeat, bool) or not isinstance(o.action_repeat, int) \
            or o.action_repeat < 1:
        raise bad("action_repeat", "must be a whole number >= 1")
    for key in ("max_speed", "lookahead", "length_scale"):
        value = getattr(o, key)
        if value is not None and not (isinstance(value, int | float) and math.isfinite(value)
                                      and value > 0):
            raise bad(key, "must be a number > 0")
    for name, weight in zip(TERM_NAMES, o.reward.as_array(), strict=True):
        if not math.isfinite(weight):
            raise bad(f"reward.{name}", "must be a finite number")
    if o.max_cycles is not None and (isinstance(o.max_cycles, bool)
                                     or not isinstance(o.max_cycles, int) or o.max_cycles < 1):
        raise bad("max_cycles", "must be a whole number >= 1, or None")
    if o.after_end not in ("raise", "noop", "reset"):
        raise bad("after_end", f"must be 'raise', 'noop' or 'reset', not {o.after_end!r}")
    if o.missing_agents not in ("error", "zero"):
        raise bad("missing_agents", f"must be 'error' or 'zero', not {o.missing_agents!r}")
    if not o.render_speed > 0:
        raise bad("render_speed", "must be > 0")


def options_to_dict(options: EnvOptions) -> dict[str, Any]:
    """The options as plain data (what a saved policy keeps, to rebuild its observation)."""
    out = dataclasses.asdict(options)
    out["overrides"] = list(options.overrides)
    out["render_size"] = list(options.render_size) if options.render_size else None
    return out
