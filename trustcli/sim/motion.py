"""Motion: the path the robot follows and the controller that drives it along.

While the robot manoeuvres (accelerates, brakes, turns) it is stepped at the scenario's time
step, with the controller and the camera updated every control period: away from every
shape the free body's motion is integrated here with Chipmunk's own arithmetic, bit for bit,
and pymunk steps it only near something (`physics`). While it cruises straight at its capped
speed no force acts (actuation noise scales with the commanded force, so it is zero too) and
nothing can be hit (a sweep checks), so it is moved in closed form to the next point where
anything changes: an object coming into sensor range, braking for a bend, a change of
ground, the operator's time limit.

The controller is one kernel, `advance`; `follow` drives a path with it, and steps pymunk,
tells the camera's findings and checks the clock between its calls.
"""

from __future__ import annotations

import math

import numpy as np

from trustcli.sim import state as st
from trustcli.sim.arith import cos, hypot, normal_pair, sin
from trustcli.sim.compiled import kernel
from trustcli.sim.draws import drawn
from trustcli.sim.operator import STUCK as FAILED_STUCK
from trustcli.sim.operator import check_clock, fail
from trustcli.sim.perception import camera, locate, seen, sense_from
from trustcli.sim.physics import (
    _DISC_SLACK,
    BEGUN,
    FREE_MARGIN_M,
    FREE_QUERY_M,
    SPACE,
    TOUCHING,
    clear_disc,
    nearest_distance,
    open_space,
    register_contacts,
    step_pymunk,
    sweep,
)

#: How near the robot must be to an approach point to scan from it, and how slowly moving.
ARRIVE_M, ARRIVE_MPS = 0.1, 0.15
#: Cruise is closed-form only when velocity error and cross-track error are below these.
CRUISE_MPS, CRUISE_M = 0.02, 0.03
#: Braking is planned at this share of the maximum acceleration, keeping margin for noise.
BRAKE_SHARE = 0.7
#: Nearer than this to an object it is about to scan, the robot locates it again [m].
REFINE_M = 2.0
#: A path bend smaller than this is driven through without slowing [rad] ...
STRAIGHT_RAD = math.pi / 12
#: ... that is, one whose segments' directions have a dot product above cos 15°, written
#: with sqrt alone so that it is the same double everywhere: (√6 + √2) / 4.
COS_STRAIGHT = (math.sqrt(6.0) + math.sqrt(2.0)) / 4.0
#: Why the `advance` kernel stopped, when the path's end, a check or its draws are why.
ARRIVED, STUCK, CHECK, NEED_DRAWS = 1, 2, 3, 4
#: The most uniforms one control period takes: two for the actuation noise's normals, then
#: one per object for the camera (`advance` stops before a period when fewer are left).
PERIOD_DRAWS = 2
#: Why `follow` stopped: at the path's end, the run ended (or stopped short, `state.NEEDS`),
#: an object found on the route, or the way to the target is to be planned again.
FOLLOW_ARRIVED, FOLLOW_ENDED, FOLLOW_DETECTED, FOLLOW_REFINE = 0, 1, 2, 3
#: `follow`'s calls of `advance` at most, for a path recorded period by period, or not.
_ONE, _ALL = 1, 1 << 40


@kernel
def path_arrays(points, cap, corner):
    """The path through the polyline `points` (n, 2): (its points without repeats, segments
    (m, 5) as (ax, ay, ux, uy, length), cumulative arc length (m + 1,), the speed allowed
    through each later point (m,): the cap for a bend below STRAIGHT_RAD, else the corner
    speed; a stop at the end) [m, m/s]."""
    kept = np.empty((max(2, points.shape[0]), 2))
    kept[0, 0], kept[0, 1] = points[0, 0], points[0, 1]
    n = 1
    for q in range(1, points.shape[0]):
        if hypot(points[q, 0] - kept[n - 1, 0], points[q, 1] - kept[n - 1, 1]) > 1e-9:
            kept[n, 0], kept[n, 1] = points[q, 0], points[q, 1]
            n += 1
    if n == 1:
        kept[1, 0], kept[1, 1] = kept[0, 0], kept[0, 1]
        n = 2
    kept = kept[:n].copy()
    segments = np.empty((n - 1, 5))
    cumulative = np.empty(n)
    cumulative[0] = 0.0
    for k in range(n - 1):
        ax, ay, bx, by = kept[k, 0], kept[k, 1], kept[k + 1, 0], kept[k + 1, 1]
        length = hypot(bx - ax, by - ay)
        if length > 0:
            ux, uy = (bx - ax) / length, (by - ay) / length
        else:
            ux, uy = 1.0, 0.0
        segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3] = ax, ay, ux, uy
        segments[k, 4] = length
        cumulative[k + 1] = cumulative[k] + length
    end_speeds = np.empty(n - 1)
    for k in range(1, n - 1):
        dot = segments[k - 1, 2] * segments[k, 2] + segments[k - 1, 3] * segments[k, 3]
        # The bend is below STRAIGHT_RAD exactly when the directions' cosine is above its.
        end_speeds[k - 1] = cap if dot > COS_STRAIGHT else _min2(cap, corner)
    end_speeds[n - 2] = 0.0
    return kept, segments, cumulative, end_speeds


@kernel
def _min2(a, b):
    """Python's `min(a, b)`: the first unless the second is smaller."""
    return b if b < a else a


@kernel
def _max2(a, b):
    """Python's `max(a, b)`: the first unless the second is larger."""
    return b if b > a else a


@kernel
def _locate(segments, cumulative, segment, x, y):
    """(arc length, distance, segment) of the path point nearest (x, y), searching from
    `segment` forward (never back), three segments at most."""
    best_s, best_d, best_k = 0.0, math.inf, segment
    for k in range(segment, min(segment + 3, segments.shape[0])):
        ax, ay, ux, uy, length = (
            segments[k, 0],
            segments[k, 1],
            segments[k, 2],
            segments[k, 3],
            segments[k, 4],
        )
        u = (x - ax) * ux + (y - ay) * uy
        if u < 0.0:
            u = 0.0
        elif u > length:
            u = length
        ex, ey = x - ax - u * ux, y - ay - u * uy
        # A segment whose nearer offset alone is beyond the best so far cannot be nearer:
        # hypot is never below the larger offset (by more than its rounding, which the
        # 1e-12 m covers), so the answer is the same without its hypot.
        if max(abs(ex), abs(ey)) >= best_d - 1e-9 + 1e-12:
            continue
        d = hypot(ex, ey)
        if d < best_d - 1e-9:
            best_s, best_d, best_k = cumulative[k] + u, d, k
    return best_s, best_d, best_k


@kernel
def _point_at(segments, cumulative, total, s):
    """The point at arc length s along the path (clamped to its ends) [m]."""
    if s < 0.0:
        s = 0.0
    elif s > total:
        s = total
    k = -1
    for j in range(cumulative.shape[0]):  # bisect_right(cumulative, s) - 1
        if cumulative[j] <= s:
            k = j
        else:
            break
    k = min(k, segments.shape[0] - 1)
    u = s - cumulative[k]
    return segments[k, 0] + u * segments[k, 2], segments[k, 1] + u * segments[k, 3]


@kernel
def _allowed_speed(cumulative, end_speeds, segment, s, brake):
    """The fastest speed at arc length s from which every later bend and the end can still
    be taken at its speed, braking at `brake` [m/s²]."""
    best = math.inf
    for k in range(segment, end_speeds.shape[0]):
        ahead = cumulative[k + 1] - s
        if ahead >= -1e-9:
            end = end_speeds[k]
            speed = math.sqrt(end * end + 2 * brake * (ahead if ahead > 0.0 else 0.0))
            if speed < best:
                best = speed
            if best * best < 2 * brake * ahead:
                break
    return best


@kernel
def _path_cruise_room(cumulative, end_speeds, segment, s, cap, brake):
    """How far past s the allowed speed stays at least `cap` [m]."""
    best = math.inf
    for k in range(segment, end_speeds.shape[0]):
        ahead = cumulative[k + 1] - s
        if ahead > 0:
            end = _min2(end_speeds[k], cap)
            best = _min2(best, ahead - (cap * cap - end * end) / (2 * brake))
    return best if best < math.inf else 0.0


@kernel
def _ground_factor(ground, x, y):
    """The speed cap's factor at (x, y): ground rows are (x0, y0, x1, y1, speed factor)."""
    factor = 1.0
    for g in range(ground.shape[0]):
        if ground[g, 0] <= x <= ground[g, 2] and ground[g, 1] <= y <= ground[g, 3]:
            factor = _min2(factor, ground[g, 4])
    return factor


@kernel
def _distance_to_ground_edge(ground, x, y, ux, uy):
    """How far along (ux, uy) from (x, y) until the ground changes [m]."""
    best = math.inf
    for g in range(ground.shape[0]):
        for axis in range(2):
            p, u = (x, ux) if axis == 0 else (y, uy)
            if abs(u) > 1e-12:
                for side in range(2):
                    edge = ground[g, axis + 2 * side]
                    s = (edge - p) / u
                    if s > 1e-9:
                        best = _min2(best, s)
    return best


@kernel
def _distance_to_range(objects, state, range_m, x, y, ux, uy):
    """How far along (ux, uy) until an unnoticed object comes into camera range [m];
    `state` per object: 0 unnoticed and out of range, 1 unnoticed in range, 2 detected or
    missed."""
    best = math.inf
    r2 = range_m * range_m
    for i in range(objects.shape[0]):
        if state[i] != 0:
            continue
        dx, dy = objects[i, 0] - x, objects[i, 1] - y
        along = dx * ux + dy * uy
        cross2 = dx * dx + dy * dy - along * along
        if cross2 >= r2:
            continue
        half = math.sqrt(r2 - cross2)
        if along - half > 0:
            best = _min2(best, along - half)
        elif along + half > 0:
            return 0.0
    return best


@kernel
def _free_steps(x, y, vx, vy, gx, gy, dt, substeps, radius, rects, circles, walls):
    """Whether every position the free body takes over `substeps` steps keeps the robot
    FREE_MARGIN_M clear of every shape, as a clear disc does for all at once."""
    for _ in range(substeps):
        x += vx * dt
        y += vy * dt
        vx += gx
        vy += gy
        d = nearest_distance(x, y, rects, circles, walls, FREE_QUERY_M)
        if d - _DISC_SLACK - radius - FREE_MARGIN_M <= 0.0:
            return False
    return True


# The state `advance` starts from and stops at (float64, read and written): the robot [m,
# m/s], the clock and the time stepped [s], the last progress (its time [s], the distance
# along the path [m]) and the segment it is on, the clear disc (x, y, r) [m], the camera's
# slack (`perception.camera`), whether the operator's time limit was checked, and whether
# the robot may be integrated here instead of by pymunk (1.0 or 0.0 each).
(P_X, P_Y, P_VX, P_VY, P_T, P_STEPPED, P_LAST_T, P_LAST_S, P_SEGMENT, P_FREE_X, P_FREE_Y,
 P_FREE_R, P_SLACK_X, P_SLACK_Y, P_SLACK, P_SLACK_RUNNING, P_LATE_CHECKED,
 P_DRIFT_OK) = range(18)  # fmt: skip
P_SIZE = 18


@kernel(inline=True)
def advance(path, robot, world, state, objects, sensing, refine_at, u, at, limit):
    """Control periods of `Motion.follow`, as many as need nothing but arithmetic and the
    run's draws, and at most `limit`: it stops before a period that needs pymunk (returning
    that period's force), after a period whose end Python must see (a clock event, the target
    near enough to locate again), inside a camera update at an object that was detected or
    passed by, at the path's end, when stuck, or when fewer than a period's draws are left.

    Returns (the object the camera stopped at or -1, what it saw (`perception.DETECTED` or
    `PASSED`), its distance [m], the camera update's speed [m/s] and time step [s]; whether
    the next period is pymunk's, its force (x, y) [N]; how the path ends, if it stopped for
    that: ARRIVED, STUCK, CHECK after a period whose end `after_period` must see, NEED_DRAWS).
    `state` then holds where it stopped, `sensing` what the camera saw, `at` the draws used.

    Args (arrays, so the call stays cheap):
        path: (segments (m, 5), cumulative (m + 1,), end_speeds (m,)).
        robot: the controller's constants (`state.C_*`), with the path's own
            (`C_TOLERANCE` … `C_TOTAL`) set by `follow`.
        world: (ground (g, 5), rects, circles, walls).
        state: where the periods start and stop (`P_*`, below) — read and written.
        objects, sensing: (x, y, visibility) per object, and its state (see
            `_distance_to_range`) — read and written.
        refine_at: (x, y, active): the target to locate again nearer than REFINE_M.
        u, at: the run's uniforms and how many of them are used (`draws.Draws`).
        limit: the most periods to run.
    """
    segments, cumulative, end_speeds = path
    ground, rects, circles, walls = world
    a_max, mass, tau = robot[st.C_A_MAX], robot[st.C_MASS], robot[st.C_TAU]
    look_s, look_min, brake = robot[st.C_LOOK_S], robot[st.C_LOOK_MIN], robot[st.C_BRAKE]
    top, stuck_after, control = robot[st.C_TOP], robot[st.C_STUCK_AFTER], robot[st.C_CONTROL]
    dt, substeps = robot[st.C_SUBSTEP], int(robot[st.C_SUBSTEPS])
    inverse_mass, radius = robot[st.C_INVERSE_MASS], robot[st.C_RADIUS]
    tolerance, ex, ey = robot[st.C_TOLERANCE], robot[st.C_END_X], robot[st.C_END_Y]
    total, noise_k, range_m = robot[st.C_TOTAL], robot[st.C_NOISE], robot[st.C_RANGE]
    time_limit, time_cap = robot[st.C_TIME_LIMIT], robot[st.C_TIME_CAP]
    detection_rate, blur_speed = robot[st.C_DETECTION_RATE], robot[st.C_BLUR_SPEED]
    x, y, vx, vy = state[P_X], state[P_Y], state[P_VX], state[P_VY]
    t, stepped = state[P_T], state[P_STEPPED]
    last_t, last_s, segment = state[P_LAST_T], state[P_LAST_S], int(state[P_SEGMENT])
    fcx, fcy, fr = state[P_FREE_X], state[P_FREE_Y], state[P_FREE_R]
    late_checked, drift_ok = state[P_LATE_CHECKED] != 0.0, state[P_DRIFT_OK] != 0.0
    slack = state[P_SLACK_X : P_SLACK_RUNNING + 1]
    need = PERIOD_DRAWS + objects.shape[0]
    done = 0
    stop, stop_kind, stop_distance, sense_speed, sense_dt = -1, 0, 0.0, 0.0, 0.0
    pymunk, pfx, pfy = False, 0.0, 0.0
    ending = 0
    while True:
        if done >= limit:
            ending = CHECK
            break
        if not drawn(u, at, at[0] + need):
            ending = NEED_DRAWS
            break
        speed = hypot(vx, vy)
        s, cross, seg = _locate(segments, cumulative, segment, x, y)
        to_end = hypot(ex - x, ey - y)
        if speed < ARRIVE_MPS and to_end < tolerance:
            ending = ARRIVED
            break
        lt, ls = last_t, last_s
        if s > ls + 0.5:
            lt, ls = t, s
        elif t - lt > stuck_after:
            ending = STUCK
            break
        cap = top * _ground_factor(ground, x, y)
        lookahead = look_s * speed
        if lookahead < look_min:
            lookahead = look_min
        # Braking is planned for where the robot will be one response time from now: the
        # velocity controller lags by that much, and braking later overshoots.
        lag = speed * tau
        if s + lookahead >= total:
            # Closing on the end: aim at it, at the braking speed for the straight distance,
            # which also brings the robot back if it overshot.
            hx0, hy0 = ex, ey
            wanted = _min2(cap, math.sqrt(2 * brake * _max2(0.0, to_end - lag)))
        else:
            hx0, hy0 = _point_at(segments, cumulative, total, s + lookahead)
            wanted = _min2(cap, _allowed_speed(cumulative, end_speeds, seg, s + lag, brake))
        hx, hy = hx0 - x, hy0 - y
        norm = hypot(hx, hy)
        if norm > 1e-9:
            wx, wy = hx / norm * wanted, hy / norm * wanted
        else:
            wx, wy = 0.0, 0.0
        errx, erry = wx - vx, wy - vy
        room = 0.0
        if (
            cross < CRUISE_M
            and wanted >= cap - 1e-9
            and s + lookahead < cumulative[seg + 1]
            and hypot(errx, erry) < CRUISE_MPS
        ):
            # Cruising: to the first of the lookahead reaching the next bend, the braking
            # point for a later bend or the end, an object coming into camera range, a change
            # of ground, the next clock event; one control period while an unnoticed object
            # is in range, so the camera keeps its rate. Never into anything (the sweep).
            ux, uy = segments[seg, 2], segments[seg, 3]
            tick = cap * control
            unnoticed = False
            for i in range(sensing.shape[0]):
                if sensing[i] == 1:
                    unnoticed = True
            if unnoticed:
                room = tick
            else:
                clock = time_cap if late_checked else _min2(time_cap, time_limit)
                room = _min2(
                    cumulative[seg + 1] - lookahead - s,
                    _path_cruise_room(cumulative, end_speeds, seg, s, cap, brake),
                )
                room = _min2(room, _distance_to_range(objects, sensing, range_m, x, y, ux, uy))
                room = _min2(room, _distance_to_ground_edge(ground, x, y, ux, uy))
                room = _max2(tick, _min2(room, (clock - t) * cap))
            if sweep(x, y, x + ux * room, y + uy * room, radius, rects, circles, walls):
                room = 0.0
        k = at[0]
        if room > 0.0:
            ux, uy = segments[seg, 2], segments[seg, 3]
            nx, ny = x + ux * room, y + uy * room
            nvx, nvy = ux * cap, uy * cap
            nt = t + room / cap
            nstepped = stepped
            sense_speed, sense_dt = cap, room / cap
        else:
            accx, accy = errx / tau, erry / tau
            magnitude = hypot(accx, accy)
            if magnitude > a_max:
                accx, accy = accx * a_max / magnitude, accy * a_max / magnitude
            if magnitude > 0:
                # Slip: the applied force errs in size and direction, in proportion to it.
                z0, z1 = normal_pair(u[k], u[k + 1])
                k += 2
                angle = noise_k * z0
                scale = 1.0 + noise_k * z1
                c, s_ = cos(angle), sin(angle)
                accx, accy = scale * (c * accx - s_ * accy), scale * (s_ * accx + c * accy)
            fx, fy = accx * mass, accy * mass
            # Chipmunk's free-body step, here, unless something is near (then pymunk's).
            gx, gy = fx * inverse_mass * dt, fy * inverse_mass * dt
            near = not drift_ok
            if drift_ok:
                # No step takes the robot further from (x, y) than this: k steps move it by
                # Σ_{m<k} |v + m·g|·dt ≤ k·dt·(|v| + (k-1)/2·|g|) [m].
                reach = substeps * dt * (speed + (substeps - 1) / 2 * hypot(gx, gy))
                if hypot(x - fcx, y - fcy) + reach >= fr:
                    fcx, fcy, fr = clear_disc(x, y, radius, rects, circles, walls)
                    # Beyond the disc, the positions themselves: pymunk only if one is near.
                    near = reach >= fr and not _free_steps(
                        x, y, vx, vy, gx, gy, dt, substeps, radius, rects, circles, walls
                    )
            if near:
                # The period is pymunk's: its draws, progress and segment are taken here.
                pymunk, pfx, pfy = True, fx, fy
                at[0] = k
                last_t, last_s, segment = lt, ls, seg
                break
            nx, ny, nvx, nvy = x, y, vx, vy
            for _ in range(substeps):
                nx += nvx * dt
                ny += nvy * dt
                nvx += gx
                nvy += gy
            nt = t + control
            nstepped = stepped + control
            sense_speed, sense_dt = hypot(nvx, nvy), control
        # A clock event, or the target near enough to locate again: the period is done here,
        # and what it leads to is `Motion.after_period`'s.
        check = ((not late_checked and nt >= time_limit) or nt >= time_cap) or (
            refine_at[2] != 0.0 and hypot(nx - refine_at[0], ny - refine_at[1]) < REFINE_M
        )
        x, y, vx, vy, t, stepped = nx, ny, nvx, nvy, nt, nstepped
        last_t, last_s, segment = lt, ls, seg
        at[0] = k
        done += 1
        stop, stop_kind, stop_distance = camera(
            objects, sensing, slack, x, y, sense_speed, sense_dt, 0, range_m, detection_rate,
            blur_speed, u, at,
        )  # fmt: skip
        if stop >= 0:
            break
        if check:
            ending = CHECK
            break
    state[P_X], state[P_Y], state[P_VX], state[P_VY] = x, y, vx, vy
    state[P_T], state[P_STEPPED], state[P_LAST_T], state[P_LAST_S] = t, stepped, last_t, last_s
    state[P_SEGMENT] = segment
    state[P_FREE_X], state[P_FREE_Y], state[P_FREE_R] = fcx, fcy, fr
    return stop, stop_kind, stop_distance, sense_speed, sense_dt, pymunk, pfx, pfy, ending


@kernel(inline=True)
def moved(x, y, vx, vy, run, mut, pym, u, at):
    """A pymunk-stepped control period's end: the robot at (x, y) moving at (vx, vy), the
    contacts it made told, the camera updated. Whether the run ended."""
    M, operator = run.constants, run.operator
    S, N, log_i, log_f = mut.floats, mut.ints, mut.log_ints, mut.log_floats
    S[st.X], S[st.Y], S[st.VX], S[st.VY] = x, y, vx, vy
    S[st.T] += M[st.CONTROL]
    S[st.STEPPED] += M[st.CONTROL]
    if pym[BEGUN] > 0:
        register_contacts(pym, operator, u, at, S, N, log_i, log_f)
        if N[st.END] != 0:
            return True
    sense_from(0, x, y, hypot(vx, vy), M[st.CONTROL], run, mut, u, at)
    return N[st.END] != 0 or N[st.NEEDS] != 0


@kernel(inline=True)
def after_period(route, target, known, run, mut, u, at):
    """What ends a control period of `follow`: why it stops now, or -1 to go on."""
    M, operator, objects = run.constants, run.operator, run.objects
    S, N, marks, log_i, log_f, path_log = (
        mut.floats, mut.ints, mut.marks, mut.log_ints, mut.log_floats, mut.path
    )
    if M[st.RECORD] != 0.0:
        n = N[st.PATH]
        if n >= path_log.shape[0]:
            N[st.NEEDS] = st.NEEDS_ROOM
            return FOLLOW_ENDED
        path_log[n, 0], path_log[n, 1], path_log[n, 2] = S[st.T], S[st.X], S[st.Y]
        N[st.PATH] = n + 1
    if N[st.END] == 0:
        check_clock(M[st.TIME_LIMIT], M[st.TIME_CAP], operator, u, at, S, N, log_i, log_f)
    if N[st.END] != 0 or N[st.NEEDS] != 0:
        return FOLLOW_ENDED
    if N[st.NUM_QUEUED] > 0 and route:
        return FOLLOW_DETECTED
    if N[st.NUM_LOCATED] > known:
        return FOLLOW_REFINE  # another object found on the way to this one: plan round it
    if target >= 0 and marks[target, st.REFINED] == 0:
        tx, ty = objects[target, st.OBJ_X], objects[target, st.OBJ_Y]
        if hypot(S[st.X] - tx, S[st.Y] - ty) < REFINE_M:
            marks[target, st.REFINED] = 1
            locate(target, run, mut, u, at)
            return FOLLOW_REFINE
    return -1


@kernel
def follow(path, route, target, tolerance, run, mut, pym, u, at):
    """Drive along `path` (`path_arrays`' points, segments, cumulative, end speeds): to the
    route's end when `route`, else towards the `target` object. Returns why it stopped
    (FOLLOW_ARRIVED, FOLLOW_ENDED, FOLLOW_DETECTED: an object found while on the route,
    FOLLOW_REFINE: on the way to the target, close enough to locate it again, or another
    object found, so the rest of the way is planned again)."""
    C, M, world, objects = run.controller, run.constants, run.world, run.objects
    S, N, marks = mut.floats, mut.ints, mut.marks
    points, segments, cumulative, end_speeds = path
    known = N[st.NUM_LOCATED]
    # The run's constants, with this path's tolerance, end and length.
    constants = C.copy()
    constants[st.C_TOLERANCE] = tolerance
    constants[st.C_END_X], constants[st.C_END_Y] = points[-1, 0], points[-1, 1]
    constants[st.C_TOTAL] = cumulative[-1]
    refine_at = np.zeros(3)
    if target >= 0 and marks[target, st.REFINED] == 0:
        refine_at[0], refine_at[1] = objects[target, st.OBJ_X], objects[target, st.OBJ_Y]
        refine_at[2] = 1.0
    limit = _ONE if M[st.RECORD] != 0.0 else _ALL
    substeps, dt = int(M[st.SUBSTEPS]), M[st.SUBSTEP]
    sensing = marks[:, st.SENSING]
    state = np.empty(P_SIZE)
    last_t, last_s, segment = S[st.T], -math.inf, 0
    while True:
        drift_ok = not (pym[TOUCHING] != 0 or N[st.STEPS] - N[st.PARTED_AT] <= M[st.PERSISTENCE])
        state[P_X], state[P_Y], state[P_VX], state[P_VY] = S[st.X], S[st.Y], S[st.VX], S[st.VY]
        state[P_T], state[P_STEPPED] = S[st.T], S[st.STEPPED]
        state[P_LAST_T], state[P_LAST_S], state[P_SEGMENT] = last_t, last_s, segment
        state[P_FREE_X], state[P_FREE_Y], state[P_FREE_R] = S[st.FREE_X], S[st.FREE_Y], S[st.FREE_R]
        state[P_SLACK_X], state[P_SLACK_Y] = S[st.SLACK_X], S[st.SLACK_Y]
        state[P_SLACK], state[P_SLACK_RUNNING] = S[st.SLACK], S[st.SLACK_RUNNING]
        state[P_LATE_CHECKED] = N[st.LATE_CHECKED]
        state[P_DRIFT_OK] = 1.0 if drift_ok else 0.0
        stop, stop_kind, distance, speed, period, pymunk, fx, fy, ending = advance(
            (segments, cumulative, end_speeds), constants, world, state, objects, sensing,
            refine_at, u, at, limit,
        )  # fmt: skip
        S[st.X], S[st.Y], S[st.VX], S[st.VY] = state[P_X], state[P_Y], state[P_VX], state[P_VY]
        S[st.T], S[st.STEPPED] = state[P_T], state[P_STEPPED]
        last_t, last_s, segment = state[P_LAST_T], state[P_LAST_S], int(state[P_SEGMENT])
        S[st.FREE_X], S[st.FREE_Y], S[st.FREE_R] = state[P_FREE_X], state[P_FREE_Y], state[P_FREE_R]
        S[st.SLACK_X], S[st.SLACK_Y] = state[P_SLACK_X], state[P_SLACK_Y]
        S[st.SLACK], S[st.SLACK_RUNNING] = state[P_SLACK], state[P_SLACK_RUNNING]
        if ending == ARRIVED:
            S[st.VX], S[st.VY] = 0.0, 0.0
            return FOLLOW_ARRIVED
        if ending == STUCK:
            fail(FAILED_STUCK, S, N, mut.log_ints, mut.log_floats)
            return FOLLOW_ENDED
        if ending == NEED_DRAWS:
            N[st.NEEDS] = st.NEEDS_DRAWS
            return FOLLOW_ENDED
        if stop >= 0:
            # The camera update stopped at an object that needs the log and the queue.
            if seen(stop, stop_kind, distance, run, mut, u, at):
                return FOLLOW_ENDED
            sense_from(stop + 1, S[st.X], S[st.Y], speed, period, run, mut, u, at)
            if N[st.END] != 0 or N[st.NEEDS] != 0:
                return FOLLOW_ENDED
        elif pymunk:
            # The period needs pymunk (the robot is near something or touching it): the
            # force is the kernel's, the steps pymunk's, in a space built when first needed.
            if pym[SPACE] == 0:
                open_space(pym, objects, C[st.C_MASS], M[st.START_X], M[st.START_Y])
            x, y, vx, vy = step_pymunk(pym, fx, fy, dt, substeps, S, N)
            if moved(x, y, vx, vy, run, mut, pym, u, at):
                return FOLLOW_ENDED
        elif ending != CHECK:
            continue
        why = after_period(route, target, known, run, mut, u, at)
        if why >= 0:
            return why
