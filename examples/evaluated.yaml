kind: evaluated-pairs
schema_version: 1
pairs:
  - {behavior: {speed: 9.0, padding: 0.1, scan_time: 0.5, scan_distance: 1.0}, time_s: 41.2, commands: 5}
