# The patrol scenario of Floyd & Aha, §5.1: a robot patrols from its start to a goal, scans
# for suspicious objects on the way and classifies each as dangerous or harmless.
#
# components: the modifiable components of §5.1 with the paper's value sets, ascending.
# feedback:   the five feedback categories of §5.2. `phrase` completes the explanation
#             sentence "I adapted my behavior because I think you were going to tell me to
#             <phrase>"; `synonyms` are what the simulated operators say when they interrupt.
kind: scenario
schema_version: 1
name: patrol
description: >-
  Patrol between a start and a goal location, scanning for suspicious objects and classifying
  each as dangerous or harmless (Floyd & Aha, §5.1).

components:
  - name: speed
    unit: m/s
    description: The maximum speed the robot drives at.
    values: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0,
             5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 8.5, 9.0, 9.5, 10.0]
  - name: padding
    unit: m
    description: How far the planned path keeps away from obstacles.
    values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0,
             1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0]
  - name: scan_time
    unit: s
    description: How long the robot scans each suspicious object.
    values: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]
  - name: scan_distance
    unit: m
    description: How close the robot gets to a suspicious object to scan it.
    values: [0.25, 0.5, 0.75, 1.0]

feedback:
  - name: speed
    phrase: go faster
    synonyms: [speed up, hurry up]
  - name: safety
    phrase: be careful
    synonyms: [watch out for obstacles, mind the obstacles]
  - name: false-positive
    phrase: look again before calling a harmless object a threat
    synonyms: ["that wasn't a threat", that one was harmless]
  - name: false-negative
    phrase: look harder before calling an object harmless
    synonyms: ["that was a threat!", that one was dangerous!]
  - name: missed-object
    phrase: watch for the objects you pass
    synonyms: ["you missed one!", there was another object back there]

# ---- The simulated world (trust simulate). docs/simulator.md argues for every number. ------
# Metres, x to the east, y to the north. A U-shaped patrol round a city block: east along the
# south street, north up the east street (across a strip of grass), west along the north street.
world:
  size: [90, 62]
  start: [3, 6]
  goal: [40, 56]
  obstacles:
    - {kind: building, rect: [0, 12, 18, 50]}
    - {kind: building, rect: [18, 12, 40, 50]}
    - {kind: building, rect: [40, 12, 64, 50]}
    - {kind: building, rect: [78, 0, 90, 20]}
    - {kind: building, rect: [80, 38, 90, 62]}
    - {kind: vehicle, rect: [8, 0.5, 12.5, 2.5]}       # parked at the south curb
    - {kind: vehicle, rect: [16, 9, 22, 11.5]}         # a van at the north curb
    - {kind: cone, circle: [30, 8, 0.25]}
    - {kind: cone, circle: [31, 7.2, 0.25]}
    - {kind: vehicle, rect: [34.5, 0.5, 39, 2.5]}
    - {kind: vehicle, rect: [44, 9, 50, 11.5]}
    - {kind: box, rect: [52, 3, 53, 4]}
    - {kind: cone, circle: [57, 8, 0.25]}
    - {kind: vehicle, rect: [60, 0.5, 64.5, 2.5]}
    - {kind: vehicle, rect: [65, 15, 67, 19.5]}
    - {kind: box, rect: [73.5, 20, 74.5, 21]}
    - {kind: vehicle, rect: [72.5, 28, 75, 34]}        # a truck at the east curb
    - {kind: cone, circle: [76, 25, 0.25]}
    - {kind: box, rect: [66, 33, 67, 34]}
    - {kind: vehicle, rect: [73, 39, 75, 43.5]}
    - {kind: vehicle, rect: [58, 58.5, 62.5, 60.5]}   # the north street, at its north curb
    - {kind: cone, circle: [52, 53, 0.25]}
    - {kind: vehicle, rect: [44, 50.5, 48.5, 52.5]}
  ground:
    - {kind: grass, rect: [64, 22, 78, 26], speed_factor: 0.7}
  object_regions:
    - {name: south-street-west, rect: [4, 3.5, 15, 8.5]}
    - {name: south-street-middle, rect: [24, 4.5, 36, 9.5]}
    - {name: south-street-east, rect: [46, 3.5, 58, 8]}
    - {name: east-street-south, rect: [66.5, 12, 71, 22]}
    - {name: east-street-north, rect: [66.5, 26, 71, 46]}
    - {name: north-street, rect: [48, 51.5, 66, 57]}
  objects:
    count: 6
    p_dangerous: 0.5
    clearance_m: 1.0          # an object is at least this far from any obstacle
    separation_m: 2.5
    appearances:              # visibility scales detection; trace and clutter classification
      - {name: backpack, radius_m: 0.25, visibility: 1.0, trace: 1.0, clutter: 1.0}
      - {name: cardboard-box, radius_m: 0.3, visibility: 1.2, trace: 0.8, clutter: 1.2}
      - {name: duffel-bag, radius_m: 0.2, visibility: 0.9, trace: 1.0, clutter: 0.8}
      - {name: canister, radius_m: 0.15, visibility: 0.7, trace: 1.3, clutter: 1.0}
      - {name: cooler, radius_m: 0.3, visibility: 1.1, trace: 0.9, clutter: 1.1}
      - {name: pipe, radius_m: 0.1, visibility: 0.6, trace: 1.2, clutter: 0.9}

robot:
  radius_m: 0.35
  mass_kg: 20.0
  max_acceleration_mps2: 3.0
  corner_speed_mps: 2.0       # the speed it slows to for a bend of the path
  lookahead_min_m: 0.6        # pure-pursuit lookahead: max(min, lookahead_s * speed)
  lookahead_s: 0.35
  response_time_s: 0.25       # velocity controller: a = (v_wanted - v) / response_time
  actuation_noise: 0.15       # relative error of the applied force, and its angle [rad]
  position_error_m: 0.1       # error of its own position on the map (std), standing...
  position_error_s: 0.04      # ... plus this many seconds' travel at its speed
  goal_tolerance_m: 0.3

sensor:                       # the camera that finds suspicious objects while driving
  range_m: 7.0
  rate_hz: 10.0
  detection_rate_per_s: 3.0   # hazard of detecting an object in range, standing still
  blur_speed_mps: 3.0         # the hazard falls as exp(-speed / blur_speed)
  localisation_noise_m: 0.2   # error of an object position sensed at full range

classifier:                   # the explosive-detection sensor used while standing at an object
  trace_rate_per_s: 2.5       # trace arrivals from a dangerous object at zero distance
  trace_decay_m: 0.5          # ... falling as exp(-gap / trace_decay)
  false_alarm_base: 0.6       # false-alarm probability at false_alarm_distance, no averaging
  false_alarm_distance_m: 1.0 # ... growing with (gap / false_alarm_distance)^2
  false_alarm_time_s: 2.0     # ... falling as exp(-scan_time / false_alarm_time)

simulation:
  time_step_s: 0.02           # pymunk step
  control_period_s: 0.1       # controller and sensor update
  time_cap_s: 600             # a run still going then has failed
  stuck_after_s: 30           # ... and so has one that made no progress for this long

operators:                    # §5.2 of the paper
  - name: speed-focused
    time_limit_s: 120
    p_late: 0.95
    p_missed: 1.0
    p_misclassified: 1.0
    p_contact: 0.05
  - name: detection-focused
    time_limit_s: 120
    p_late: 0.05
    p_missed: 1.0
    p_misclassified: 1.0
    p_contact: 0.05
