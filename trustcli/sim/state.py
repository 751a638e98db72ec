"""The state of one run, as the compiled run keeps it: named records of arrays, and named
places in them.

A run (`engine.simulate_run`) is one kernel call (`mission.execute`) over these arrays;
Python builds its `Inputs` and reads its `Result`. Inside, the kernels pass two records:
`Run`, what the run reads (its constants, the world, the planner's graph, the operator, the
objects), and `State`, what it changes: floats in `S` (`State.floats`), integers in `N`
(`State.ints`), one row per object in the object arrays, and the log in two arrays of events
(`operator.log`). Each record is a NamedTuple, which numba compiles as the tuple it is: a
field is read by name at no cost.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from trustcli.sim.compiled import kernel

# S, float64: the robot [m, m/s], the clock [s], the clear disc [m], the camera's slack [m].
X, Y, VX, VY, T, STEPPED = 0, 1, 2, 3, 4, 5
FREE_X, FREE_Y, FREE_R = 6, 7, 8
SLACK_X, SLACK_Y, SLACK, SLACK_RUNNING = 9, 10, 11, 12
#: When the run was interrupted [s].
INTERRUPTED_AT = 13
S_SIZE = 14

# N, int64.
#: How the run ended: 0 not yet, or COMPLETED, INTERRUPTED, FAILED (`operator`).
END = 0
LATE_CHECKED = 1
CONTACTS, FALSE_POSITIVES, FALSE_NEGATIVES = 2, 3, 4
#: pymunk steps taken, the step a contact last parted at.
STEPS, PARTED_AT = 5, 6
#: Events logged, path points recorded.
EVENTS, PATH = 7, 8
#: The interruption's reason (`operator.REASON_*`) and its phrase's index; the failure's code.
REASON, PHRASE, FAILURE = 9, 10, 11
#: Objects waiting to be approached (`queue`'s length), objects located (`order`'s length).
NUM_QUEUED, NUM_LOCATED = 12, 13
#: Why the run stopped short, if it did: it needs more draws or more room in the log
#: (Python gives them and runs it again, `engine`), or found no room for its objects.
NEEDS = 14
I_SIZE = 15

NEEDS_DRAWS, NEEDS_ROOM, NEEDS_PLACES = 1, 2, 3

# Per object (rows of `objects`): (x, y, visibility, radius, dangerous, trace, clutter, its
# appearance's index in the world's).
(OBJ_X, OBJ_Y, OBJ_VISIBILITY, OBJ_RADIUS, OBJ_DANGEROUS, OBJ_TRACE, OBJ_CLUTTER,
 OBJ_LOOK) = range(8)  # fmt: skip
OBJ_COLUMNS = 8
# Per object (rows of `marks`, int64): what the camera saw (0 unnoticed, 1 unnoticed in range,
# 2 detected or missed), whether missed, located again on the way (refined), what it was
# called (-1 not yet, 0 harmless, 1 dangerous), whether located at all.
SENSING, MISSED, REFINED, SAID, LOCATED = range(5)
MARKS = 5


@kernel
def fresh(objects):
    """New state arrays for a run with `objects` objects: S, N, marks (objects, MARKS),
    sensed (objects, 2): where the robot believes each located object is, order (objects,):
    the objects in the order they were first located, queue (objects,)."""
    s = np.zeros(S_SIZE)
    s[SLACK] = -math.inf
    s[SLACK_RUNNING] = math.inf
    i = np.zeros(I_SIZE, dtype=np.int64)
    i[PARTED_AT] = -1_000_000_000
    marks = np.zeros((objects, MARKS), dtype=np.int64)
    marks[:, SAID] = -1
    return s, i, marks, np.zeros((objects, 2)), np.zeros(objects, dtype=np.int64), np.zeros(
        objects, dtype=np.int64
    )

# M, float64: the run's constants besides the controller's (`motion.advance` reads those).
(SIGMA, RADIUS, CORNER_SPEED, GOAL_TOLERANCE, SCAN_TIME, SCAN_DISTANCE, LOCATE_NOISE, RANGE,
 GOAL_X, GOAL_Y, TIME_LIMIT, TIME_CAP, CONTROL, SUBSTEPS, SUBSTEP, RECORD, CAP, TRACE_RATE,
 TRACE_DECAY, FALSE_ALARM_BASE, FALSE_ALARM_DISTANCE, FALSE_ALARM_TIME, DETECTION_RATE,
 BLUR_SPEED, START_X, START_Y, PERSISTENCE) = range(27)  # fmt: skip
M_SIZE = 27


# C, float64: the controller's constants (`motion.advance` reads them): the robot's
# acceleration [m/s²], mass [kg], response time [s], look-ahead [s] and its least [m],
# braking [m/s²], top speed [m/s], how long without progress is stuck [s], the control
# period and the physics step [s], steps a period, 1 / mass [1/kg], radius [m]; the path's
# own, set by `motion.follow` for each path: its tolerance, end (x, y) and length [m]; the
# actuation noise, the sensor's range [m], the operator's time limit and the time cap [s],
# the camera's detection rate [1/s] and blur speed [m/s].
(C_A_MAX, C_MASS, C_TAU, C_LOOK_S, C_LOOK_MIN, C_BRAKE, C_TOP, C_STUCK_AFTER, C_CONTROL,
 C_SUBSTEP, C_SUBSTEPS, C_INVERSE_MASS, C_RADIUS, C_TOLERANCE, C_END_X, C_END_Y, C_TOTAL,
 C_NOISE, C_RANGE, C_TIME_LIMIT, C_TIME_CAP, C_DETECTION_RATE,
 C_BLUR_SPEED) = range(23)  # fmt: skip
C_SIZE = 23


class Inputs(NamedTuple):
    """What Python makes for a run (`engine.RunInputs`) and `mission.execute` reads."""

    controller: np.ndarray  # the controller's constants (`motion.advance`)
    constants: np.ndarray  # the run's other constants (M, above)
    shapes: tuple  # the static world as `Patrol.shape_arrays` gives it
    graph: tuple  # the planner's corner graph for the padding (`kernel_args`)
    statics: tuple  # the static obstacles a detour keeps clear of (packed `Polygons`)
    obstacles: tuple  # the static obstacles as `Patrol.obstacle_arrays` gives them
    operator: np.ndarray  # the operator's probabilities (`operator.operator_array`)
    placing: tuple  # what the objects are placed by (`placing.placing_arrays`)


class Run(NamedTuple):
    """What the kernels of a run read, made by `mission.execute` from its `Inputs`."""

    controller: np.ndarray
    constants: np.ndarray
    world: tuple  # (ground, rects, circles, walls): the static shapes and the objects'
    graph: tuple
    statics: tuple
    obstacles: tuple
    operator: np.ndarray
    objects: np.ndarray  # a row per object (OBJ_*)


class State(NamedTuple):
    """What the kernels of a run change."""

    floats: np.ndarray  # S
    ints: np.ndarray  # N
    marks: np.ndarray  # a row per object (SENSING, MISSED, ...)
    sensed: np.ndarray  # (objects, 2): where the robot believes each located object is
    order: np.ndarray  # the objects in the order they were first located
    queue: np.ndarray  # the objects waiting to be approached
    log_ints: np.ndarray  # the log's integers, a row per event (`operator.log`)
    log_floats: np.ndarray  # the log's floats
    path: np.ndarray  # (t [s], x, y [m]) per control period, when recorded


class Result(NamedTuple):
    """What `mission.execute` returns, for `engine.RunResult` to read."""

    floats: np.ndarray
    ints: np.ndarray
    marks: np.ndarray
    objects: np.ndarray
    log_ints: np.ndarray
    log_floats: np.ndarray
    path: np.ndarray
