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
