"""Unicycle robots: a heading, a top speed, a turn rate and acceleration limits.

A unicycle moves along its heading ``th`` at forward speed ``v`` and turns at rate ``w``. The
controllers keep commanding velocities (the paper's robots are ideal points); a **tracking
layer** turns each robot's commanded velocity ``u`` into ``(v, w)`` once per step, and the
robot's dynamics then realise ``(v, w)`` within its limits.

Tracking steers the robot's own centre along its command ``u``. With ``alpha`` the angle from
the heading to ``u``, the robot drives the command's component along its heading,
``v = u . (cos th, sin th)``, capped at its top speed (scaled by the terrain where it stands)
and at the speed of the arc to the point one step ahead, ``max_turn_rate |u| dt /
(2 sin alpha)`` (else that point lies inside its turning circle and it would circle it), and
turns toward ``u``, no faster than its turn rate nor than it can still stop turning in time,
``sqrt(2 max_turn_accel |alpha|)``. A robot on its course therefore moves exactly at its
command. A command more than 135 degrees behind is driven in reverse (the robot turns its back
to it) if ``max_reverse_speed`` allows; by default a robot drives forward only and turns on the
spot. A command that would move the robot less than ``tolerance`` in a step is not followed
(the robot holds). How fast it turns depends on the mode (below).

Why not feedback linearisation about a point ``P`` a distance ``l`` ahead (``v = u . e``,
``w = u . n / l``, which makes P an exact integrator)? The paper's controllers close their
loops on the robot's own position with a one-step gain (Method 3 commands the leader onto its
place beside the herd, the rigid formation each follower onto its slot): when P reaches the
target the centre is ``l`` short, is commanded on again and circles the target for ever at
``l / dt`` (tried: Method 3's leader wound its heading up by a hundred radians). Pure pursuit
needs a path and a look-ahead distance the velocity interface does not carry; pursuing the
point one step ahead, its arc ends with the heading ``alpha`` past the command and swings from
side to side.

Dynamics:

* Paper mode (kinematic): the exact discrete update ``p' = p + v dt (cos th, sin th)``,
  ``th' = th + w dt``, with ``|v|`` and ``|w|`` capped and their changes per step capped at
  ``max_accel dt`` and ``max_turn_accel dt`` (:func:`track_and_step`). The robot's velocity is
  written to pymunk, which moves it ``p += v h`` as it moves the cows. The heading set in a
  step is the one the robot moves along in the next, so the turn is ``TURN_GAIN`` times
  ``alpha`` less ``TURN_DAMPING`` times the last step's turn (turning by ``alpha`` itself
  would weave for ever; see :func:`track_and_step`).
* Contact mode (dynamic): a body with rotational inertia, whose own controller runs every
  substep (a robot tracks its command far faster than the herding controller's 1 s): the
  tracking above from the heading it has now, closing ``alpha`` within a substep where the
  limits allow (the braking bound then settles the heading, a double integrator under a
  bounded torque, without overshoot), then a motor loop drives its forward speed to ``v`` and
  its turn rate to ``w`` with a force along the heading and a torque, bounded by
  ``mass * max_accel`` and ``moment * max_turn_accel``, and holds its sideways speed at zero
  with a force bounded by ``mass * grip`` (the wheels' grip), so cows and fences stop, push
  and turn it (:func:`drive`, :func:`motor_forces`).

A step's ``speed_limited`` / ``turn_limited`` flags say that the tracking layer asked for more
than the top speed or the turn rate (the limit was binding); the accelerations limit how fast
the robot gets there.
"""

from __future__ import annotations

import math

import numpy as np

from herdphys.model.kernels import njit

# Slots of the tracking parameters.
T_MAX_SPEED, T_MAX_REVERSE, T_MAX_TURN, T_MAX_ACCEL, T_MAX_TURN_ACCEL = 0, 1, 2, 3, 4
T_DT, T_TOLERANCE, T_STEER = 5, 6, 7
N_TRACK = 8
TURN_GAIN = 1.5
TURN_DAMPING = 0.5
"""Paper mode's heading law, ``turn = TURN_GAIN * (angle to the command) - TURN_DAMPING *
(last step's turn)``: the poles of a lateral offset within radius 0.8 (see
:func:`track_and_step`)."""
REVERSE_BEYOND = 0.75 * math.pi
"""A robot that may reverse backs toward a command more than 135 degrees off its heading;
below that it turns toward it (a margin either side of 90 degrees keeps it from switching
back and forth)."""
# Slots of the motor parameters.
M_MASS, M_MOMENT, M_DAMPING, M_H, M_FORCE, M_GRIP_FORCE, M_TORQUE = 0, 1, 2, 3, 4, 5, 6
N_MOTOR = 7


@njit(cache=True)
def speed_along(th: float, ux: float, uy: float, factor: float, params: np.ndarray
                ) -> tuple[float, bool, bool]:
    """The forward speed a robot heading ``th`` drives for a command ``(ux, uy)``, with its
    top speeds scaled by ``factor`` (the terrain): ``(v, speed_limited, reverse)``, reverse
    saying that it backs toward the command. See the module's docs."""
    dt = params[T_DT]
    speed = math.sqrt(ux * ux + uy * uy)
    if speed * dt < params[T_TOLERANCE]:
        return 0.0, False, False
    c = math.cos(th)
    s = math.sin(th)
    along = ux * c + uy * s
    error = math.atan2(-ux * s + uy * c, along)        # from the heading to the command
    max_reverse = params[T_MAX_REVERSE] * factor
    top = params[T_MAX_SPEED] * factor
    reverse = max_reverse > 0.0 and abs(error) > REVERSE_BEYOND
    cap = max_reverse if reverse else top
    speed_limited = speed > cap
    v = along * cap / speed if speed_limited else along
    v = min(max(v, -max_reverse), top)
    # No faster than the arc to the point one step ahead allows at the top turn rate: else
    # that point lies inside the turning circle and the robot would circle it.
    bend = abs(math.sin(error))
    if bend > 0.0:
        arc = params[T_MAX_TURN] * min(speed, cap) * dt / (2.0 * bend)
        v = min(max(v, -arc), arc)
    return v, speed_limited, reverse


@njit(cache=True)
def heading_error(th: float, dx: float, dy: float, reverse: bool) -> float:
    """The angle (rad, in [-pi, pi]) from a robot's heading ``th`` (its back, in ``reverse``)
    to the direction ``(dx, dy)``; 0 for no direction."""
    if dx == 0.0 and dy == 0.0:
        return 0.0
    c = math.cos(th)
    s = math.sin(th)
    error = math.atan2(-dx * s + dy * c, dx * c + dy * s)
    if reverse:
        error = error - math.pi if error > 0.0 else error + math.pi
    return error


@njit(cache=True)
def limited_turn(turn: float, params: np.ndarray) -> tuple[float, bool]:
    """The turn rate that turns a robot by ``turn`` (rad) within ``params[T_STEER]`` seconds,
    no faster than its turn rate nor than it can stop turning in time,
    ``sqrt(2 max_turn_accel |turn|)``: ``(w, turn_limited)``."""
    w = min(abs(turn) / params[T_STEER],
            math.sqrt(2.0 * params[T_MAX_TURN_ACCEL] * abs(turn)))
    turn_limited = w > params[T_MAX_TURN]
    if turn_limited:
        w = params[T_MAX_TURN]
    return (w if turn >= 0.0 else -w), turn_limited


@njit(cache=True)
def track(th: float, ux: float, uy: float, factor: float, params: np.ndarray
          ) -> tuple[float, float, bool, bool]:
    """The tracking layer for one robot steering along its command (contact mode):
    ``(v, w, speed_limited, turn_limited)``."""
    if ux * ux + uy * uy < (params[T_TOLERANCE] / params[T_DT]) ** 2:
        return 0.0, 0.0, False, False
    v, fast, reverse = speed_along(th, ux, uy, factor, params)
    w, turning = limited_turn(heading_error(th, ux, uy, reverse), params)
    return v, w, fast, turning


@njit(cache=True)
def _toward(value: float, previous: float, step: float) -> float:
    return min(max(value, previous - step), previous + step)


@njit(cache=True)
def track_and_step(commands: np.ndarray, headings: np.ndarray, factors: np.ndarray,
                   params: np.ndarray, vw: np.ndarray, velocities: np.ndarray,
                   speed_limited: np.ndarray, turn_limited: np.ndarray) -> None:
    """Paper mode, one step of every robot: track its command, cap the changes of ``v`` and
    ``w`` (``vw`` (n, 2) holds last step's and gets this step's), write the velocity
    ``v (cos th, sin th)`` that moves it this step and turn it, ``th' = th + w dt``.

    The heading set now is the one the robot moves along next step, so turning by the whole
    angle to the command would weave for ever: a lateral offset ``y`` of a robot at speed
    ``V`` then obeys ``y' = y + V dt th``, ``th' = -y / (V dt)``, whose poles lie on the unit
    circle. The turn is ``TURN_GAIN`` times the angle, less ``TURN_DAMPING`` times the last
    step's turn, which puts every pole inside radius 0.8 (an offset shrinks by a fifth a
    step without a weave)."""
    dt = params[T_DT]
    dv = params[T_MAX_ACCEL] * dt
    dw = params[T_MAX_TURN_ACCEL] * dt
    for i in range(commands.shape[0]):
        th = headings[i]
        ux = commands[i, 0]
        uy = commands[i, 1]
        v, fast, reverse = speed_along(th, ux, uy, factors[i], params)
        v = _toward(v, vw[i, 0], dv)
        turning = False
        if ux * ux + uy * uy < (params[T_TOLERANCE] / dt) ** 2:
            w = 0.0
        else:
            turn = (TURN_GAIN * heading_error(th, ux, uy, reverse)
                    - TURN_DAMPING * vw[i, 1] * dt)
            w, turning = limited_turn(turn, params)
        w = _toward(w, vw[i, 1], dw)
        vw[i, 0] = v
        vw[i, 1] = w
        speed_limited[i] = fast
        turn_limited[i] = turning
        velocities[i, 0] = v * math.cos(th)
        velocities[i, 1] = v * math.sin(th)
        headings[i] = th + w * dt


@njit(cache=True)
def motor_forces(vw: np.ndarray, velocities: np.ndarray, headings: np.ndarray,
                 turn_rates: np.ndarray, params: np.ndarray, forces: np.ndarray,
                 torques: np.ndarray) -> None:
    """Contact mode, one substep: the bounded force (world frame, into ``forces`` (n, 2)) and
    torque that bring each robot's forward speed to ``vw[i, 0]``, its turn rate to
    ``vw[i, 1]`` and its sideways speed to zero within the substep.

    pymunk's substep gives ``v' = damping * v + f / mass * h`` (and the same for the turn rate
    with the moment), so the force asked for is ``mass * (target - damping * v) / h``."""
    mass = params[M_MASS]
    moment = params[M_MOMENT]
    d = params[M_DAMPING]
    h = params[M_H]
    max_f = params[M_FORCE]
    max_grip = params[M_GRIP_FORCE]
    max_t = params[M_TORQUE]
    for i in range(vw.shape[0]):
        c = math.cos(headings[i])
        s = math.sin(headings[i])
        vx = velocities[i, 0]
        vy = velocities[i, 1]
        along = vx * c + vy * s
        across = -vx * s + vy * c
        f_along = min(max(mass * (vw[i, 0] - d * along) / h, -max_f), max_f)
        f_across = min(max(-mass * d * across / h, -max_grip), max_grip)
        forces[i, 0] = f_along * c - f_across * s
        forces[i, 1] = f_along * s + f_across * c
        torques[i] = min(max(moment * (vw[i, 1] - d * turn_rates[i]) / h, -max_t), max_t)


@njit(cache=True)
def drive(commands: np.ndarray, headings: np.ndarray, velocities: np.ndarray,
          turn_rates: np.ndarray, factors: np.ndarray, track_params: np.ndarray,
          motor_params: np.ndarray, vw: np.ndarray, forces: np.ndarray, torques: np.ndarray,
          speed_limited: np.ndarray, turn_limited: np.ndarray, first: bool) -> None:
    """Contact mode, one substep of every robot's own controller: track the step's command
    from the robot's heading now (``vw`` gets the setpoints), then the motor loop's force and
    torque (:func:`motor_forces`). The limit flags say whether a limit bound in any substep
    of the step (``first``: this is its first substep)."""
    for i in range(commands.shape[0]):
        v, w, fast, turning = track(headings[i], commands[i, 0], commands[i, 1], factors[i],
                                    track_params)
        vw[i, 0] = v
        vw[i, 1] = w
        speed_limited[i] = fast or (speed_limited[i] and not first)
        turn_limited[i] = turning or (turn_limited[i] and not first)
    motor_forces(vw, velocities, headings, turn_rates, motor_params, forces, torques)


@njit(cache=True)
def free_speeds(vw: np.ndarray, velocities: np.ndarray, headings: np.ndarray,
                params: np.ndarray, substeps: int, out: np.ndarray) -> None:
    """The forward speed each robot's motor loop would reach by the end of the step without
    contacts (what a robot that is not blocked achieves), into ``out`` (n,)."""
    d = params[M_DAMPING]
    dv = params[M_FORCE] / params[M_MASS] * params[M_H]
    for i in range(vw.shape[0]):
        v = velocities[i, 0] * math.cos(headings[i]) + velocities[i, 1] * math.sin(headings[i])
        for _ in range(substeps):
            v = d * v + min(max(vw[i, 0] - d * v, -dv), dv)
        out[i] = v


@njit(cache=True)
def update_blocked_forward(free: np.ndarray, velocities: np.ndarray, headings: np.ndarray,
                           ratio: float, min_speed: float, dt: float, blocked: np.ndarray,
                           blocked_seconds: np.ndarray) -> None:
    """A unicycle is blocked in a step when its motor loop would have reached a forward (or
    reverse) speed of at least ``min_speed`` without contacts and it achieved, along its
    heading, less than ``ratio`` of it (:func:`herdphys.model.robots.update_blocked`, in the
    robot's own frame, so that turning is not mistaken for being blocked)."""
    for i in range(free.shape[0]):
        f = free[i]
        along = (velocities[i, 0] * math.cos(headings[i])
                 + velocities[i, 1] * math.sin(headings[i]))
        if f < 0.0:
            f = -f
            along = -along
        if f >= min_speed and along < ratio * f:
            blocked[i] = True
            blocked_seconds[i] += dt
        else:
            blocked[i] = False
            blocked_seconds[i] = 0.0
