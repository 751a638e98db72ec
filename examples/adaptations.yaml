# Adaptations to explain in one go: `trust explain --pairs examples/adaptations.yaml -f …`.
# Each pair is B_curr (`from`) and the B_adapt case-based adaptation chose (`to`), written as
# a mapping or inline.
kind: behavior-pairs
schema_version: 1
scenario: patrol
pairs:
  - from: {speed: 1.0, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}
    to:   {speed: 5.0, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}
  - from: speed=9.5,padding=0.2,scan_time=1.0,scan_distance=1.0
    to:   speed=4.0,padding=0.8,scan_time=3.0,scan_distance=0.5
  - from: speed=3.0,padding=1.0,scan_time=0.5,scan_distance=0.75
    to:   speed=3.0,padding=1.0,scan_time=4.0,scan_distance=0.75
  - from: speed=2.0,padding=0.3,scan_time=3.0,scan_distance=1.0
    to:   speed=2.0,padding=0.3,scan_time=3.0,scan_distance=0.25
  - from: speed=4.0,padding=0.1,scan_time=2.0,scan_distance=0.5
    to:   speed=4.0,padding=1.5,scan_time=2.0,scan_distance=0.5
  - from: speed=2.5,padding=1.8,scan_time=5.0,scan_distance=0.25
    to:   speed=2.5,padding=0.6,scan_time=2.5,scan_distance=0.75
