# Learned by `trust adapt --learn --operator speed-focused,detection-focused --cases 25 --seed 2015 --adapt-with search`
# (28 sessions, 1328 commands).
kind: adaptation-case-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
cases:
- past:
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 2.5, scan_distance: 0.5}, time_s: 225.3, commands: 9}
  final: {speed: 3.0, padding: 0.9, scan_time: 5.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 2.0, scan_time: 2.5, scan_distance: 1.0}, time_s: 132.971, commands: 7}
  - {behavior: {speed: 5.5, padding: 0.7, scan_time: 4.5, scan_distance: 0.75}, time_s: 477.791, commands: 11}
  final: {speed: 3.0, padding: 1.7, scan_time: 3.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.8, scan_time: 0.5, scan_distance: 0.75}, time_s: 146.864, commands: 7}
  - {behavior: {speed: 5.0, padding: 1.7, scan_time: 4.0, scan_distance: 1.0}, time_s: 140.231, commands: 5}
  final: {speed: 3.5, padding: 0.6, scan_time: 4.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.5}, time_s: 182.444, commands: 7}
  - {behavior: {speed: 4.0, padding: 0.7, scan_time: 4.0, scan_distance: 1.0}, time_s: 313.415, commands: 7}
  final: {speed: 3.5, padding: 0.9, scan_time: 5.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.2, scan_time: 5.0, scan_distance: 0.5}, time_s: 723.702, commands: 17}
  - {behavior: {speed: 7.0, padding: 1.6, scan_time: 5.0, scan_distance: 0.25}, time_s: 357.885, commands: 9}
  - {behavior: {speed: 7.5, padding: 1.0, scan_time: 3.0, scan_distance: 0.5}, time_s: 294.707, commands: 11}
  - {behavior: {speed: 4.5, padding: 0.1, scan_time: 3.5, scan_distance: 0.25}, time_s: 1276.922, commands: 27}
  - {behavior: {speed: 10.0, padding: 0.6, scan_time: 2.5, scan_distance: 0.75}, time_s: 117.604, commands: 7}
  - {behavior: {speed: 1.5, padding: 1.1, scan_time: 1.5, scan_distance: 0.5}, time_s: 932.339, commands: 17}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 1.5, scan_distance: 0.75}, time_s: 83.986, commands: 5}
  - {behavior: {speed: 2.5, padding: 0.5, scan_time: 0.5, scan_distance: 0.75}, time_s: 104.472, commands: 5}
  final: {speed: 1.5, padding: 1.1, scan_time: 3.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 36.04, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.2, scan_time: 3.5, scan_distance: 0.25}, time_s: 85.737, commands: 5}
  - {behavior: {speed: 8.5, padding: 1.7, scan_time: 1.5, scan_distance: 0.5}, time_s: 184.3, commands: 7}
  - {behavior: {speed: 0.5, padding: 1.1, scan_time: 1.0, scan_distance: 0.5}, time_s: 474.23, commands: 5}
  - {behavior: {speed: 5.0, padding: 1.5, scan_time: 1.0, scan_distance: 1.0}, time_s: 54.108, commands: 5}
  - {behavior: {speed: 6.5, padding: 1.2, scan_time: 4.5, scan_distance: 0.25}, time_s: 467.738, commands: 11}
  - {behavior: {speed: 4.0, padding: 1.9, scan_time: 4.5, scan_distance: 1.0}, time_s: 251.091, commands: 5}
  - {behavior: {speed: 3.0, padding: 0.6, scan_time: 1.5, scan_distance: 1.0}, time_s: 156.461, commands: 5}
  final: {speed: 4.0, padding: 1.2, scan_time: 3.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 10.0, padding: 1.5, scan_time: 3.0, scan_distance: 1.0}, time_s: 117.548, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.2, scan_time: 3.5, scan_distance: 0.5}, time_s: 271.025, commands: 9}
  - {behavior: {speed: 6.5, padding: 1.6, scan_time: 5.0, scan_distance: 0.5}, time_s: 553.298, commands: 13}
  final: {speed: 3.5, padding: 0.1, scan_time: 4.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 365.8, commands: 11}
  - {behavior: {speed: 10.0, padding: 1.4, scan_time: 2.5, scan_distance: 0.75}, time_s: 94.926, commands: 5}
  - {behavior: {speed: 5.5, padding: 1.5, scan_time: 0.5, scan_distance: 0.25}, time_s: 160.292, commands: 7}
  - {behavior: {speed: 4.0, padding: 1.2, scan_time: 3.5, scan_distance: 1.0}, time_s: 266.585, commands: 9}
  - {behavior: {speed: 5.0, padding: 1.7, scan_time: 4.0, scan_distance: 1.0}, time_s: 142.276, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.1, scan_time: 4.5, scan_distance: 0.5}, time_s: 135.514, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.5, scan_time: 5.0, scan_distance: 1.0}, time_s: 993.943, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.1, scan_time: 0.5, scan_distance: 1.0}, time_s: 61.188, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 0.5, scan_distance: 0.75}, time_s: 21.2, commands: 5}
  final: {speed: 2.0, padding: 0.3, scan_time: 4.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 0.9, scan_time: 1.5, scan_distance: 1.0}, time_s: 65.882, commands: 5}
  - {behavior: {speed: 6.5, padding: 1.1, scan_time: 1.5, scan_distance: 0.5}, time_s: 184.456, commands: 7}
  - {behavior: {speed: 8.5, padding: 0.8, scan_time: 1.5, scan_distance: 0.5}, time_s: 140.683, commands: 7}
  - {behavior: {speed: 5.5, padding: 2.0, scan_time: 0.5, scan_distance: 0.75}, time_s: 42.38, commands: 5}
  final: {speed: 1.0, padding: 2.0, scan_time: 4.5, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 4.5, padding: 0.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 95.455, commands: 5}
  - {behavior: {speed: 8.0, padding: 0.9, scan_time: 4.5, scan_distance: 0.75}, time_s: 313.87, commands: 9}
  - {behavior: {speed: 8.0, padding: 1.0, scan_time: 5.0, scan_distance: 0.25}, time_s: 257.067, commands: 7}
  - {behavior: {speed: 6.0, padding: 0.4, scan_time: 3.0, scan_distance: 1.0}, time_s: 102.074, commands: 5}
  - {behavior: {speed: 3.5, padding: 1.1, scan_time: 1.5, scan_distance: 1.0}, time_s: 125.588, commands: 5}
  final: {speed: 5.0, padding: 1.4, scan_time: 2.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 3.5, scan_distance: 0.25}, time_s: 573.193, commands: 15}
  - {behavior: {speed: 5.5, padding: 0.4, scan_time: 3.5, scan_distance: 0.5}, time_s: 1127.376, commands: 25}
  - {behavior: {speed: 9.0, padding: 0.6, scan_time: 3.5, scan_distance: 0.5}, time_s: 91.4, commands: 5}
  final: {speed: 2.5, padding: 0.5, scan_time: 3.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 7.5, padding: 1.3, scan_time: 3.0, scan_distance: 0.25}, time_s: 117.769, commands: 5}
  - {behavior: {speed: 1.5, padding: 1.7, scan_time: 2.5, scan_distance: 1.0}, time_s: 607.57, commands: 11}
  - {behavior: {speed: 2.5, padding: 1.4, scan_time: 0.5, scan_distance: 0.5}, time_s: 133.68, commands: 5}
  final: {speed: 3.5, padding: 1.1, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 2.0, padding: 0.1, scan_time: 2.5, scan_distance: 0.5}, time_s: 1620.0, commands: 25}
  final: {speed: 2.5, padding: 1.0, scan_time: 3.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.5, padding: 1.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 56.43, commands: 5}
  final: {speed: 1.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 7.5, padding: 0.6, scan_time: 0.5, scan_distance: 1.0}, time_s: 34.957, commands: 5}
  - {behavior: {speed: 1.0, padding: 0.3, scan_time: 5.0, scan_distance: 0.25}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 1.0, padding: 1.7, scan_time: 1.5, scan_distance: 1.0}, time_s: 260.097, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.4, scan_time: 2.0, scan_distance: 1.0}, time_s: 115.42, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.8, scan_time: 5.0, scan_distance: 1.0}, time_s: 1456.151, commands: 21}
  - {behavior: {speed: 1.0, padding: 0.7, scan_time: 2.0, scan_distance: 0.75}, time_s: 342.087, commands: 5}
  - {behavior: {speed: 7.5, padding: 2.0, scan_time: 5.0, scan_distance: 0.25}, time_s: 187.909, commands: 5}
  - {behavior: {speed: 1.5, padding: 0.3, scan_time: 5.0, scan_distance: 1.0}, time_s: 301.552, commands: 5}
  final: {speed: 3.0, padding: 0.6, scan_time: 3.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 1.7, scan_time: 2.0, scan_distance: 1.0}, time_s: 118.983, commands: 5}
  final: {speed: 1.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.2, scan_time: 0.5, scan_distance: 0.5}, time_s: 26.203, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.75}, time_s: 73.0, commands: 5}
  - {behavior: {speed: 1.0, padding: 1.2, scan_time: 5.0, scan_distance: 0.75}, time_s: 513.886, commands: 5}
  final: {speed: 1.5, padding: 1.9, scan_time: 2.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.0, padding: 2.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 78.7, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.9, scan_time: 1.0, scan_distance: 0.75}, time_s: 67.018, commands: 5}
  - {behavior: {speed: 4.5, padding: 1.3, scan_time: 3.5, scan_distance: 0.75}, time_s: 1012.579, commands: 23}
  - {behavior: {speed: 5.5, padding: 1.6, scan_time: 1.0, scan_distance: 0.75}, time_s: 90.931, commands: 5}
  - {behavior: {speed: 3.0, padding: 1.2, scan_time: 3.0, scan_distance: 1.0}, time_s: 483.651, commands: 11}
  - {behavior: {speed: 9.0, padding: 1.6, scan_time: 0.5, scan_distance: 0.5}, time_s: 102.26, commands: 7}
  - {behavior: {speed: 8.5, padding: 0.8, scan_time: 4.0, scan_distance: 0.25}, time_s: 401.335, commands: 11}
  - {behavior: {speed: 3.5, padding: 0.6, scan_time: 4.0, scan_distance: 1.0}, time_s: 906.811, commands: 19}
  final: {speed: 0.5, padding: 0.7, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 1.5, padding: 0.2, scan_time: 4.5, scan_distance: 0.5}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.6, scan_time: 1.5, scan_distance: 1.0}, time_s: 82.789, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.8, scan_time: 4.5, scan_distance: 0.75}, time_s: 244.162, commands: 9}
  - {behavior: {speed: 1.0, padding: 1.4, scan_time: 3.0, scan_distance: 0.75}, time_s: 401.456, commands: 5}
  - {behavior: {speed: 9.5, padding: 2.0, scan_time: 4.0, scan_distance: 0.25}, time_s: 210.9, commands: 9}
  final: {speed: 4.5, padding: 1.9, scan_time: 4.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.0, padding: 1.2, scan_time: 2.5, scan_distance: 0.75}, time_s: 164.17, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.4, scan_time: 0.5, scan_distance: 0.75}, time_s: 57.559, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 1.0, scan_distance: 0.25}, time_s: 85.881, commands: 5}
  final: {speed: 3.0, padding: 0.4, scan_time: 2.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.8, scan_time: 1.0, scan_distance: 0.75}, time_s: 72.146, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.6, scan_time: 2.0, scan_distance: 0.5}, time_s: 415.474, commands: 13}
  final: {speed: 2.5, padding: 0.3, scan_time: 3.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 0.1, scan_time: 0.5, scan_distance: 0.25}, time_s: 467.011, commands: 9}
  - {behavior: {speed: 3.5, padding: 1.8, scan_time: 0.5, scan_distance: 0.5}, time_s: 90.761, commands: 5}
  - {behavior: {speed: 8.5, padding: 0.8, scan_time: 3.0, scan_distance: 0.25}, time_s: 79.847, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.2, scan_time: 2.5, scan_distance: 0.75}, time_s: 564.326, commands: 11}
  final: {speed: 2.0, padding: 1.3, scan_time: 3.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 3.5, padding: 1.0, scan_time: 1.0, scan_distance: 0.5}, time_s: 245.134, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}, time_s: 104.052, commands: 5}
  - {behavior: {speed: 3.5, padding: 1.8, scan_time: 1.0, scan_distance: 0.75}, time_s: 125.337, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.2, scan_time: 0.5, scan_distance: 0.75}, time_s: 404.194, commands: 5}
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 1.5, scan_distance: 0.75}, time_s: 57.2, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.2, scan_time: 2.5, scan_distance: 0.25}, time_s: 242.901, commands: 7}
  - {behavior: {speed: 3.5, padding: 0.4, scan_time: 3.5, scan_distance: 0.75}, time_s: 840.931, commands: 17}
  - {behavior: {speed: 6.0, padding: 1.8, scan_time: 2.5, scan_distance: 1.0}, time_s: 120.513, commands: 5}
  - {behavior: {speed: 7.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.5}, time_s: 66.503, commands: 5}
  - {behavior: {speed: 1.5, padding: 0.7, scan_time: 2.0, scan_distance: 0.75}, time_s: 602.554, commands: 11}
  - {behavior: {speed: 9.0, padding: 0.6, scan_time: 1.0, scan_distance: 0.5}, time_s: 50.909, commands: 5}
  - {behavior: {speed: 4.0, padding: 1.7, scan_time: 1.5, scan_distance: 1.0}, time_s: 129.559, commands: 5}
  - {behavior: {speed: 5.0, padding: 1.4, scan_time: 3.5, scan_distance: 1.0}, time_s: 126.813, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.7, scan_time: 3.5, scan_distance: 1.0}, time_s: 44.158, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.0, scan_time: 1.5, scan_distance: 0.75}, time_s: 54.976, commands: 5}
  - {behavior: {speed: 5.5, padding: 1.5, scan_time: 4.0, scan_distance: 1.0}, time_s: 456.652, commands: 11}
  final: {speed: 2.5, padding: 1.9, scan_time: 1.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 5.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.5}, time_s: 1395.358, commands: 27}
  - {behavior: {speed: 5.0, padding: 1.1, scan_time: 0.5, scan_distance: 0.25}, time_s: 113.994, commands: 5}
  - {behavior: {speed: 3.5, padding: 1.3, scan_time: 2.0, scan_distance: 0.5}, time_s: 3767.439, commands: 81}
  - {behavior: {speed: 10.0, padding: 0.7, scan_time: 1.5, scan_distance: 1.0}, time_s: 80.3, commands: 5}
  - {behavior: {speed: 3.5, padding: 0.7, scan_time: 3.0, scan_distance: 1.0}, time_s: 173.467, commands: 7}
  final: {speed: 4.0, padding: 0.6, scan_time: 4.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.7, scan_time: 0.5, scan_distance: 1.0}, time_s: 29.7, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.4, scan_time: 2.0, scan_distance: 1.0}, time_s: 83.62, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.9, scan_time: 2.0, scan_distance: 0.25}, time_s: 380.321, commands: 9}
  - {behavior: {speed: 6.5, padding: 0.2, scan_time: 0.5, scan_distance: 0.25}, time_s: 73.029, commands: 5}
  - {behavior: {speed: 3.0, padding: 2.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 109.314, commands: 5}
  final: {speed: 3.5, padding: 1.3, scan_time: 2.5, scan_distance: 0.25}
  operator: detection-focused
