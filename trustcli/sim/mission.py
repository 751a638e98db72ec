"""The mission: drive to the goal, go and scan every object found on the way, classify it.

A run (paper §5.2) starts with the robot at the start and six suspicious objects placed at
random; it ends when the robot reaches the goal, when the operator interrupts, or when the
run cannot finish (no path, stuck, past the time cap). Paths come from the planner (static
obstacles, shared by every run with the same padding), with detours round the objects the
robot has found added here.
"""

from __future__ import annotations

import math

import numpy as np

from trustcli.sim import state as st
from trustcli.sim.arith import atan2, cos, hypot, normal_pair, sin
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import drawn, seeded
from trustcli.sim.motion import (
    ARRIVE_M,
    FOLLOW_ARRIVED,
    FOLLOW_ENDED,
    FOLLOW_REFINE,
    follow,
    path_arrays,
)
from trustcli.sim.operator import (
    E_APPROACH,
    E_CLASSIFIED,
    E_GOAL,
    E_MISSED,
    E_SCAN,
    E_START,
    E_UNREACHABLE,
    END_COMPLETED,
    LEFT_WRONG,
    NO_PATH,
    REASON_FALSE_NEGATIVE,
    REASON_FALSE_POSITIVE,
    REASON_MISSED,
    check_clock,
    draw,
    fail,
    log,
    watch,
)
from trustcli.sim.perception import locate, sense_from
from trustcli.sim.physics import BEGUN, PARTED, TOUCHING, _point_segment, close_space
from trustcli.sim.placing import place_objects
from trustcli.sim.planner import (
    _BOX,
    _EPS,
    COS_PI_8,
    OCTAGON_DIRECTIONS,
    boxes_apart,
    plan_corners_to,
    point_inside,
    segment_blocks,
)
from trustcli.sim.world import (
    nearer_than_kernel,
    p_false_negative,
    p_false_positive,
)

#: The least room a detour round a found object keeps, beyond the robot's radius [m].
DETOUR_MARGIN_M = 0.15
#: The sides of an object tried in turn to scan it from, relative to the robot's side, in
#: eighths of a half turn: 0, +1, −1, +2, −2, …, +8 (π/8 each) [rad].
APPROACH_TURNS = np.array(
    [sign * k * math.pi / 8 for k in range(9) for sign in ((1,) if k in (0, 8) else (1, -1))]
)
@kernel
def plan(gx, gy, to_object, target, run, mut, u, at):
    """A path from where the robot is to (gx, gy): to the route's end, or `to_object`; round
    the objects the robot has located (all but the `target` it is going to scan). Returns
    (found, the path as `path_arrays` gives it).

    The robot's estimate of where it is on the map is off, the more so the faster it goes;
    it drives the planned path displaced by that error, while what it sees (objects, and the
    spot to scan one from) it places relative to itself (`route`)."""
    M, graph, statics, objects = run.constants, run.graph, run.statics, run.objects
    S, N, sensed, order = mut.floats, mut.ints, mut.sensed, mut.order
    count = 0
    for k in range(N[st.NUM_LOCATED]):
        if order[k] != target:
            count += 1
    found, radii = np.empty((count, 2)), np.empty(count)
    count = 0
    for k in range(N[st.NUM_LOCATED]):
        i = order[k]
        if i != target:
            found[count, 0], found[count, 1] = sensed[i, 0], sensed[i, 1]
            radii[count] = objects[i, st.OBJ_RADIUS] + M[st.RADIUS]
            count += 1
    if not drawn(u, at, at[0] + 2):
        N[st.NEEDS] = st.NEEDS_DRAWS
        return False, np.zeros((2, 2)), np.zeros((1, 5)), np.zeros(2), np.zeros(1)
    return plan_path(
        S[st.X], S[st.Y], gx, gy, graph, u, at, M[st.SIGMA], to_object, found, radii, statics,
        M[st.CAP], M[st.CORNER_SPEED],
    )  # fmt: skip


@kernel(inline=True)
def approach(i, run, mut, pym, u, at):
    """Drive to a spot to scan object i from: scan distance from its surface as the camera
    places it, first on the side the robot comes from, then ever further round, skipping
    spots too close to an obstacle for the robot to stand on. Why it stopped (as `follow`
    says), or -1: no spot can be reached."""
    M, obstacles, objects = run.constants, run.obstacles, run.objects
    S, N, sensed, log_i, log_f = mut.floats, mut.ints, mut.sensed, mut.log_ints, mut.log_floats
    shapes, boxes = obstacles
    reach = objects[i, st.OBJ_RADIUS] + M[st.SCAN_DISTANCE] + M[st.RADIUS]
    why = FOLLOW_REFINE
    while why == FOLLOW_REFINE:
        sx, sy = sensed[i, 0], sensed[i, 1]
        facing = atan2(S[st.Y] - sy, S[st.X] - sx)
        found = False
        path = (np.zeros((2, 2)), np.zeros((1, 5)), np.zeros(2), np.zeros(1))
        for turn in APPROACH_TURNS:
            angle = facing + turn
            px, py = sx + reach * cos(angle), sy + reach * sin(angle)
            if nearer_than_kernel(px, py, M[st.RADIUS] + DETOUR_MARGIN_M, True, shapes, boxes):
                continue
            found, p0, p1, p2, p3 = plan(px, py, True, i, run, mut, u, at)
            path = (p0, p1, p2, p3)
            if N[st.NEEDS] != 0:
                return FOLLOW_ENDED
            if found:
                break
        if not found:
            log(S, N, log_i, log_f, E_UNREACHABLE, i, 0, 0, 0.0)
            return -1
        why = follow(path, False, i, ARRIVE_M, run, mut, pym, u, at)
    return why


@kernel(inline=True)
def scan(i, run, mut, u, at):
    """Stand at object i for the scan time, classify it, and let the operator judge."""
    M, operator, objects = run.constants, run.operator, run.objects
    S, N, marks, log_i, log_f = mut.floats, mut.ints, mut.marks, mut.log_ints, mut.log_floats
    scan_time = M[st.SCAN_TIME]
    log(S, N, log_i, log_f, E_SCAN, i, 0, 0, scan_time)
    finish = S[st.T] + scan_time
    if N[st.LATE_CHECKED] == 0 and M[st.TIME_LIMIT] < finish:
        S[st.T] = M[st.TIME_LIMIT]
        check_clock(M[st.TIME_LIMIT], M[st.TIME_CAP], operator, u, at, S, N, log_i, log_f)
        if N[st.END] != 0:
            return
    x, y = S[st.X], S[st.Y]
    # The camera keeps looking while the robot stands.
    sense_from(0, x, y, 0.0, finish - S[st.T], run, mut, u, at)
    S[st.T] = finish
    if N[st.END] != 0 or N[st.NEEDS] != 0:
        return
    ox, oy, radius = objects[i, st.OBJ_X], objects[i, st.OBJ_Y], objects[i, st.OBJ_RADIUS]
    gap = max(0.0, hypot(x - ox, y - oy) - M[st.RADIUS] - radius)
    dangerous = objects[i, st.OBJ_DANGEROUS] != 0.0
    if dangerous:
        p_wrong = p_false_negative(
            M[st.TRACE_RATE], M[st.TRACE_DECAY], scan_time, gap, objects[i, st.OBJ_TRACE]
        )
    else:
        p_wrong = p_false_positive(
            M[st.FALSE_ALARM_BASE], M[st.FALSE_ALARM_DISTANCE], M[st.FALSE_ALARM_TIME],
            scan_time, gap, objects[i, st.OBJ_CLUTTER],
        )  # fmt: skip
    wrong = draw(u, at, N) < p_wrong
    said = 0 if dangerous == wrong else 1  # harmless, dangerous
    marks[i, st.SAID] = said
    log(S, N, log_i, log_f, E_CLASSIFIED, i, said, 0 if wrong else 1, gap)
    locate(i, run, mut, u, at)  # standing at it, the camera locates it again, for the way round
    if wrong:
        if dangerous:
            N[st.FALSE_NEGATIVES] += 1
        else:
            N[st.FALSE_POSITIVES] += 1
        reason = REASON_FALSE_NEGATIVE if dangerous else REASON_FALSE_POSITIVE
        if watch(reason, operator, u, at, S, N, log_i, log_f):
            return
    check_clock(M[st.TIME_LIMIT], M[st.TIME_CAP], operator, u, at, S, N, log_i, log_f)


@kernel(inline=True)
def at_goal(run, mut, u, at):
    """At the goal the operator checks every object: one never scanned was missed."""
    operator, objects = run.operator, run.objects
    S, N, marks, log_i, log_f = mut.floats, mut.ints, mut.marks, mut.log_ints, mut.log_floats
    for i in range(objects.shape[0]):
        if marks[i, st.SAID] < 0 and marks[i, st.MISSED] == 0:
            marks[i, st.MISSED] = 1
            marks[i, st.SENSING] = 2
            log(S, N, log_i, log_f, E_MISSED, i, 0, 0, 0.0)
            if watch(REASON_MISSED, operator, u, at, S, N, log_i, log_f):
                return
    for i in range(objects.shape[0]):
        if marks[i, st.SAID] != int(objects[i, st.OBJ_DANGEROUS]):
            fail(LEFT_WRONG, S, N, log_i, log_f)
            return
    N[st.END] = END_COMPLETED


#: A run's row in `execute`'s `ended` (float64, whose integers here are exact): how it ended
#: (`state.END`), the interruption's reason and phrase, the failure, its time [s], and when
#: it was interrupted [s]: what `engine.RunOutcome` reads.
ENDED_END, ENDED_REASON, ENDED_PHRASE, ENDED_FAILURE, ENDED_T, ENDED_AT = range(6)
ENDED_COLUMNS = 6


@kernel
def execute(inputs, log_rows, path_rows, pym, u, at, seeds, ended):
    """Runs of one behavior watched by one operator, one after another, as many as `ended`
    has rows: each from the stream seeded from its row of `seeds` (`draws.entropy_words`,
    a row a run, all of one length), or, given no rows of seeds, one run from the stream as
    given (`u`, `at`). A trial's runs up to its first possible verdict are one call: the
    call's cost, and the Python between runs, are paid once for them all.

    Each run: its objects placed (`place_objects`), its state made (`state.fresh`, a log of
    `log_rows` events and a path of `path_rows` points), the command (`command`), and any
    pymunk space it built taken down; how it ended goes into its row of `ended` (ENDED_*).

    Returns (the runs done, the last run's `state.Result`). It stops at the first run that
    stopped short (`Result.ints[NEEDS]`), which is not counted as done: its result is the
    one returned, and Python runs it again with what it needs (`engine.RunInputs.run`).
    (The run's body is written here, in the loop, not in a kernel inlined into it: numba
    would inline the command into that kernel and that kernel into this one, and compile
    the whole a second time.)"""
    C, M, fixed, graph, statics, obstacles, operator, placing = inputs
    rects, static_circles, walls, ground = fixed  # as `Patrol.shape_arrays` gives them
    runs, seeded_runs = ended.shape[0], seeds.shape[0] > 0
    done = 0
    while True:
        if seeded_runs:
            # An element loop, not `at[:] = …`: numba compiles a slice assignment with
            # numpy's shape-mismatch error and its message's formatting (2-3 s of a cold
            # compile, for a copy whose shapes always match).
            fresh_at = seeded(seeds[done])
            for i in range(at.shape[0]):
                at[i] = fresh_at[i]
        # Nothing touches a robot that has no space yet (the last run's space left its
        # counts).
        pym[TOUCHING], pym[PARTED], pym[BEGUN] = 0, 0, 0
        status, objects = place_objects(placing, obstacles, u, at)
        count = objects.shape[0]
        S, N, marks, sensed, order, queue = st.fresh(count)
        log_i, log_f = np.zeros((log_rows, 4), dtype=np.int64), np.zeros((log_rows, 4))
        path_log = np.zeros((path_rows, 3))
        if status != 0:
            N[st.NEEDS] = st.NEEDS_DRAWS if status == 1 else st.NEEDS_PLACES
            return done, st.Result(S, N, marks, objects, log_i, log_f, path_log)
        # The objects are circles to the physics too, after the static ones.
        circles = np.empty((static_circles.shape[0] + count, 3))
        for j in range(static_circles.shape[0]):
            circles[j, 0], circles[j, 1] = static_circles[j, 0], static_circles[j, 1]
            circles[j, 2] = static_circles[j, 2]
        for i in range(count):
            j = static_circles.shape[0] + i
            circles[j, 0], circles[j, 1] = objects[i, st.OBJ_X], objects[i, st.OBJ_Y]
            circles[j, 2] = objects[i, st.OBJ_RADIUS]
        run = st.Run(C, M, (ground, rects, circles, walls), graph, statics, obstacles,
                     operator, objects)  # fmt: skip
        mut = st.State(S, N, marks, sensed, order, queue, log_i, log_f, path_log)
        command(run, mut, pym, u, at)
        close_space(pym)
        if N[st.NEEDS] != 0:
            return done, st.Result(S, N, marks, objects, log_i, log_f, path_log)
        row = ended[done]
        row[ENDED_END], row[ENDED_REASON] = N[st.END], N[st.REASON]
        row[ENDED_PHRASE], row[ENDED_FAILURE] = N[st.PHRASE], N[st.FAILURE]
        row[ENDED_T], row[ENDED_AT] = S[st.T], S[st.INTERRUPTED_AT]
        done += 1
        if done == runs:
            return done, st.Result(S, N, marks, objects, log_i, log_f, path_log)


def passed_on(inputs: tuple, pym: np.ndarray, u: np.ndarray, at: np.ndarray) -> dict:
    """The arguments `execute` calls `plan` and `follow` with, for its `inputs`: the run and
    its state as `execute` makes them (zeros here), so that either can be compiled apart,
    for the very signature `execute` calls it by, before `execute` is (another process can
    compile one into the cache meanwhile, `precompile.compile_kernels`)."""
    C, M, fixed, graph, statics, obstacles, operator, placing = inputs
    rects, static_circles, walls, ground = fixed
    count = int(placing[4][0])
    objects = np.zeros((count, st.OBJ_COLUMNS))
    circles = np.zeros((static_circles.shape[0] + count, 3))
    run = st.Run(C, M, (ground, rects, circles, walls), graph, statics, obstacles, operator,
                 objects)  # fmt: skip
    log_i, log_f = np.zeros((1, 4), dtype=np.int64), np.zeros((1, 4))
    mut = st.State(*st.fresh(count), log_i, log_f, np.zeros((1, 3)))
    path = (np.zeros((2, 2)), np.zeros((1, 5)), np.zeros(2), np.zeros(1))
    return {
        "plan": (0.0, 0.0, False, 0, run, mut, u, at),
        "follow": (path, False, 0, 0.0, run, mut, pym, u, at),
    }


@kernel(inline=True)
def command(run, mut, pym, u, at):
    """The command, start to end (paper §5.2): drive the route to the goal; go and scan each
    object found on the way, the nearest first; at the goal the operator checks them all.
    Stops short when the run needs what only Python can give (`state.NEEDS`)."""
    M = run.constants
    S, N, queue, log_i, log_f, path_log = (
        mut.floats, mut.ints, mut.queue, mut.log_ints, mut.log_floats, mut.path
    )
    S[st.X], S[st.Y] = M[st.START_X], M[st.START_Y]
    log(S, N, log_i, log_f, E_START, -1, 0, 0, 0.0)
    if M[st.RECORD] != 0.0:
        path_log[0, 0], path_log[0, 1], path_log[0, 2] = 0.0, M[st.START_X], M[st.START_Y]
        N[st.PATH] = 1
    sensed = mut.sensed
    while N[st.END] == 0 and N[st.NEEDS] == 0:
        if N[st.NUM_QUEUED] > 0:
            # The nearest object waiting, as the robot believes (the first of equals).
            best, nearest = 0, math.inf
            for k in range(N[st.NUM_QUEUED]):
                j = queue[k]
                d = hypot(S[st.X] - sensed[j, 0], S[st.Y] - sensed[j, 1])
                if d < nearest:
                    best, nearest = k, d
            i = queue[best]
            for k in range(best, N[st.NUM_QUEUED] - 1):
                queue[k] = queue[k + 1]
            N[st.NUM_QUEUED] -= 1
            log(S, N, log_i, log_f, E_APPROACH, i, 0, 0, 0.0)
            if approach(i, run, mut, pym, u, at) == FOLLOW_ARRIVED:
                scan(i, run, mut, u, at)
            continue
        found, p0, p1, p2, p3 = plan(M[st.GOAL_X], M[st.GOAL_Y], False, -1, run, mut, u, at)
        path = (p0, p1, p2, p3)
        if N[st.NEEDS] != 0:
            break
        if not found:
            fail(NO_PATH, S, N, log_i, log_f)
            break
        if follow(path, True, -1, M[st.GOAL_TOLERANCE], run, mut, pym, u, at) == FOLLOW_ARRIVED:
            log(S, N, log_i, log_f, E_GOAL, -1, 0, 0, 0.0)
            at_goal(run, mut, u, at)


#: The octagon's corner directions, as `circle_polygon` computes them.
_OCTAGON_COS, _OCTAGON_SIN = OCTAGON_DIRECTIONS[:, 0].copy(), OCTAGON_DIRECTIONS[:, 1].copy()


@kernel(inline=True)
def _octagon(cx, cy, clearance, cos8, sin8):
    """The octagon circumscribing `clearance` about (cx, cy), packed as `Polygons` packs
    `circle_polygon(cx, cy, clearance)`: (vertices, axes, below_at, above_at, box)."""
    big = clearance / COS_PI_8
    vertices = np.empty((8, 2))
    for k in range(8):
        vertices[k, 0] = cx + big * cos8[k]
        vertices[k, 1] = cy + big * sin8[k]
    axes = np.empty((8, 2))
    for k in range(8):
        nx = vertices[(k + 1) % 8, 1] - vertices[k, 1]
        ny = -(vertices[(k + 1) % 8, 0] - vertices[k, 0])
        length = math.sqrt(nx * nx + ny * ny)
        axes[k, 0], axes[k, 1] = nx / length, ny / length
    below_at, above_at = np.empty((1, 8)), np.empty((1, 8))
    for k in range(8):
        low, high = math.inf, -math.inf
        for v in range(8):
            proj = vertices[v, 0] * axes[k, 0] + vertices[v, 1] * axes[k, 1]
            low, high = min(low, proj), max(high, proj)
        below_at[0, k], above_at[0, k] = low + _EPS, high - _EPS
    x0, y0, x1, y1 = vertices[0, 0], vertices[0, 1], vertices[0, 0], vertices[0, 1]
    for v in range(1, 8):
        x0, y0 = min(x0, vertices[v, 0]), min(y0, vertices[v, 1])
        x1, y1 = max(x1, vertices[v, 0]), max(y1, vertices[v, 1])
    box = (x0, y0, x1, y1)
    return vertices.reshape(1, 8, 2), axes.reshape(1, 8, 2), below_at, above_at, box


# A kernel of its own although it has one caller: inlined, numba copied its body (with the
# whole scope of every block) again at each level of the chain it sits at the bottom of
# (`around_objects` → `route` → `plan_path` → `plan`), 8-9 s of a cold compile's CPU.
@kernel
def detour(ax, ay, bx, by, cx, cy, clearance, statics):
    """The way a → b round the octagon circumscribing `clearance` about (cx, cy):
    (found, the points to pass through). None to pass when the segment a → b is clear of
    it; else the shortest way round it that is clear of the `statics` (packed `Polygons`),
    after first backing straight out when a is inside it (as after a scan, standing at the
    object); not found when there is none.

    The way round is a shortest path over {a, the octagon's corners, b}: ten points, and
    only the legs a detour can take are tested (from a, to b, along the octagon's edges: a
    chord between corners that are not neighbours crosses the octagon); Dijkstra's over
    them, the nearest unsettled point first and the lowest index on a tie."""
    vertices, axes, below_at, above_at, box = _octagon(
        cx, cy, clearance, _OCTAGON_COS, _OCTAGON_SIN
    )
    out = np.empty((0, 2))
    rx, ry = ax - cx, ay - cy
    reach = hypot(rx, ry)
    corner = clearance / COS_PI_8
    if reach < corner:
        ux, uy = (rx / reach, ry / reach) if reach > 1e-9 else (1.0, 0.0)
        ax, ay = cx + ux * corner * 1.01, cy + uy * corner * 1.01
        out = np.empty((1, 2))
        out[0, 0], out[0, 1] = ax, ay
    lox, hix = (ax, bx) if ax <= bx else (bx, ax)
    loy, hiy = (ay, by) if ay <= by else (by, ay)
    apart = lox > box[2] + _BOX or hix < box[0] - _BOX or loy > box[3] + _BOX or hiy < box[1] - _BOX
    if apart or not segment_blocks(ax, ay, bx, by, 0, axes, below_at, above_at, vertices):
        return True, out
    n = 10
    points = np.empty((n, 2))
    points[0, 0], points[0, 1] = ax, ay
    for k in range(8):
        points[k + 1, 0], points[k + 1, 1] = vertices[0, k, 0], vertices[0, k, 1]
    points[9, 0], points[9, 1] = bx, by
    s_axes, s_below, s_above, s_vertices, s_boxes = statics
    inside_a = np.zeros(s_axes.shape[0], dtype=np.bool_)
    inside_b = np.zeros(s_axes.shape[0], dtype=np.bool_)
    for p in range(s_axes.shape[0]):
        inside_a[p] = point_inside(ax, ay, p, s_axes, s_below, s_above)
        inside_b[p] = point_inside(bx, by, p, s_axes, s_below, s_above)
    weights = np.full((n, n), math.inf)
    for leg in range(25):
        # a → anything, anything → b, the edges.
        if leg < 9:
            i, j = 0, leg + 1
        elif leg < 17:
            i, j = leg - 8, 9
        elif leg < 24:
            i, j = leg - 16, leg - 15
        else:
            i, j = 1, 8
        pix, piy, pjx, pjy = points[i, 0], points[i, 1], points[j, 0], points[j, 1]
        if segment_blocks(pix, piy, pjx, pjy, 0, axes, below_at, above_at, vertices):
            continue
        clear = True
        lox, hix = (pix, pjx) if pix <= pjx else (pjx, pix)
        loy, hiy = (piy, pjy) if piy <= pjy else (pjy, piy)
        for p in range(s_axes.shape[0]):
            if (i == 0 and inside_a[p]) or (j == n - 1 and inside_b[p]):
                continue
            if boxes_apart(lox, hix, loy, hiy, s_boxes, p):
                continue  # apart: cannot block it
            if segment_blocks(pix, piy, pjx, pjy, p, s_axes, s_below, s_above, s_vertices):
                clear = False
                break
        if clear:
            dx, dy = points[i, 0] - points[j, 0], points[i, 1] - points[j, 1]
            weights[i, j] = weights[j, i] = math.sqrt(dx * dx + dy * dy)
    dist = np.full(n, math.inf)
    dist[0] = 0.0
    previous = np.full(n, -1, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    for _ in range(n):
        u, nearest = -1, math.inf
        for v in range(n):
            if not done[v] and (u < 0 or dist[v] < nearest):
                u, nearest = v, dist[v]
        if not math.isfinite(nearest):
            break
        done[u] = True
        for v in range(n):
            through = dist[u] + weights[u, v]
            if through < dist[v]:
                dist[v], previous[v] = through, u
    if not math.isfinite(dist[n - 1]):
        return False, out
    via = []
    node = previous[n - 1]
    while node > 0:
        via.append(node)
        node = previous[node]
    way = np.empty((out.shape[0] + len(via), 2))
    for k in range(out.shape[0]):
        way[k, 0], way[k, 1] = out[k, 0], out[k, 1]
    for k in range(len(via)):
        point = via[len(via) - 1 - k]
        way[out.shape[0] + k, 0], way[out.shape[0] + k, 1] = points[point, 0], points[point, 1]
    return True, way


@kernel(inline=True)
def plan_path(sx, sy, gx, gy, graph, u, at, sigma, to_object, found, radii, statics, cap, corner):
    """`Mission.plan` from (sx, sy) to (gx, gy) over the planner's `graph` (its
    `kernel_args`), displaced by sigma × two normals from the uniforms `u` at `at` (two must
    be left): (found, then the path's points, segments, cumulative and end speeds as
    `path_arrays` gives them). No path takes no draws."""
    bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo = graph
    corners = plan_corners_to(
        sx, sy, gx, gy, bounds, nodes, to_before, to_after, dist, hop, obstacles, cores, memo,
        not to_object,
    )  # fmt: skip
    none = np.empty((0, 2)), np.empty((0, 5)), np.empty(0), np.empty(0)
    if corners[0] == 2:
        return False, none[0], none[1], none[2], none[3]
    points = corner_points(sx, sy, gx, gy, nodes, corners)
    return True, *route(points, u, at, sigma, to_object, found, radii, statics, cap, corner)


@kernel(inline=True)
def corner_points(sx, sy, gx, gy, nodes, corners):
    """The points of a planned path from the planner's `corners` (see
    `VisibilityGraph.corners`, never "no path") between (sx, sy) and (gx, gy)."""
    inner = corners.shape[0] - 1 if corners[0] == 1 else 0
    points = np.empty((inner + 2, 2))
    points[0, 0], points[0, 1] = sx, sy
    for k in range(inner):
        node = corners[k + 1]
        points[k + 1, 0], points[k + 1, 1] = nodes[node, 0], nodes[node, 1]
    points[inner + 1, 0], points[inner + 1, 1] = gx, gy
    return points


@kernel(inline=True)
def route(points, u, at, sigma, to_object, found, radii, statics, cap, corner):
    """The path the robot drives for the planned `points` (n, 2): each after the start
    displaced by sigma × two normals from `u` at `at` (the robot's error about where it is on
    the map), the last too unless `to_object` (what it sees it places relative to itself);
    round the `found` objects (k, 2) of `radii` (k,); as `path_arrays` gives it."""
    k = at[0]
    zx, zy = normal_pair(u[k], u[k + 1])
    at[0] = k + 2
    dx, dy = sigma * zx, sigma * zy
    points = points.copy()
    last = points.shape[0] - 1 if to_object else points.shape[0]
    for q in range(1, last):
        points[q, 0], points[q, 1] = points[q, 0] - dx, points[q, 1] - dy
    if found.shape[0]:
        points = around_objects(points, found, radii, statics)
    return path_arrays(points, cap, corner)


@kernel(inline=True)
def around_objects(points, found, radii, statics):
    """The path `points` (n, 2) with a detour round each found object it would run into:
    `found` (k, 2) where the robot believes them, `radii` (k,) theirs plus the robot's.

    The planner's corner graph holds only the static obstacles (it is shared by every run
    with this padding); the few objects found in a run are skirted here instead, along
    the shorter way round each one's octagon. Padding is how far the robot keeps from
    obstacles; a suspicious object is something it drives up to on purpose, so the room
    kept round one is a fixed margin (twice DETOUR_MARGIN_M, else DETOUR_MARGIN_M), and a
    detour is checked against the static obstacles grown by the robot's radius and that
    margin alone (`statics`)."""
    margins = (2 * DETOUR_MARGIN_M, DETOUR_MARGIN_M)
    result = [(points[0, 0], points[0, 1])]
    for q in range(1, points.shape[0]):
        bx, by = points[q, 0], points[q, 1]
        for i in range(found.shape[0]):
            cx, cy = found[i, 0], found[i, 1]
            widest = (radii[i] + margins[0]) / COS_PI_8
            ax, ay = result[-1]
            if _point_segment(cx, cy, ax, ay, bx, by) >= widest:
                continue  # far from this leg: nothing to go round
            for margin in margins:
                ok, way = detour(ax, ay, bx, by, cx, cy, radii[i] + margin, statics)
                if ok:
                    for k in range(way.shape[0]):
                        result.append((way[k, 0], way[k, 1]))
                    break
        result.append((bx, by))
    out = np.empty((len(result), 2))
    for k in range(len(result)):
        out[k, 0], out[k, 1] = result[k]
    return out
