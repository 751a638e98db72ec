# Learned by `trust adapt --learn --operator speed-focused,detection-focused --cases 25 --seed 2015 --adapt-with search`
# (29 sessions, 1720 commands).
kind: adaptation-case-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
cases:
- past:
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 2.5, scan_distance: 0.5}, time_s: 32.738, commands: 5}
  - {behavior: {speed: 6.0, padding: 0.4, scan_time: 4.0, scan_distance: 0.25}, time_s: 126.857, commands: 5}
  final: {speed: 2.0, padding: 1.2, scan_time: 3.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 2.0, scan_time: 2.5, scan_distance: 1.0}, time_s: 187.466, commands: 7}
  - {behavior: {speed: 5.5, padding: 0.7, scan_time: 4.5, scan_distance: 0.75}, time_s: 321.516, commands: 7}
  - {behavior: {speed: 6.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.75}, time_s: 60.183, commands: 5}
  final: {speed: 3.5, padding: 1.1, scan_time: 4.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.8, scan_time: 0.5, scan_distance: 0.75}, time_s: 61.993, commands: 5}
  - {behavior: {speed: 4.5, padding: 1.9, scan_time: 2.5, scan_distance: 1.0}, time_s: 712.104, commands: 17}
  final: {speed: 3.5, padding: 1.4, scan_time: 2.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.5}, time_s: 143.224, commands: 7}
  - {behavior: {speed: 4.0, padding: 0.7, scan_time: 4.0, scan_distance: 1.0}, time_s: 374.711, commands: 9}
  - {behavior: {speed: 9.5, padding: 0.8, scan_time: 4.0, scan_distance: 0.75}, time_s: 467.603, commands: 11}
  - {behavior: {speed: 1.5, padding: 0.6, scan_time: 1.5, scan_distance: 0.5}, time_s: 310.963, commands: 7}
  - {behavior: {speed: 6.0, padding: 1.4, scan_time: 5.0, scan_distance: 0.75}, time_s: 556.292, commands: 13}
  - {behavior: {speed: 9.5, padding: 1.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 57.905, commands: 5}
  - {behavior: {speed: 6.0, padding: 1.1, scan_time: 2.5, scan_distance: 0.25}, time_s: 171.181, commands: 7}
  - {behavior: {speed: 4.0, padding: 2.0, scan_time: 0.5, scan_distance: 1.0}, time_s: 52.403, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.1, scan_time: 4.5, scan_distance: 0.25}, time_s: 578.131, commands: 13}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 0.5, scan_distance: 0.75}, time_s: 37.5, commands: 5}
  - {behavior: {speed: 7.0, padding: 2.0, scan_time: 5.0, scan_distance: 0.75}, time_s: 177.477, commands: 7}
  - {behavior: {speed: 5.5, padding: 0.3, scan_time: 1.5, scan_distance: 0.5}, time_s: 169.183, commands: 5}
  final: {speed: 2.0, padding: 1.2, scan_time: 3.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.2, scan_time: 5.0, scan_distance: 0.5}, time_s: 142.531, commands: 5}
  final: {speed: 2.5, padding: 0.4, scan_time: 4.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 48.406, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.2, scan_time: 3.5, scan_distance: 0.25}, time_s: 75.564, commands: 5}
  - {behavior: {speed: 8.5, padding: 1.7, scan_time: 1.5, scan_distance: 0.5}, time_s: 87.5, commands: 5}
  - {behavior: {speed: 1.5, padding: 0.5, scan_time: 0.5, scan_distance: 0.75}, time_s: 130.81, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.1, scan_time: 2.5, scan_distance: 0.75}, time_s: 70.115, commands: 5}
  - {behavior: {speed: 3.5, padding: 0.7, scan_time: 3.5, scan_distance: 0.75}, time_s: 897.412, commands: 19}
  final: {speed: 2.0, padding: 1.1, scan_time: 1.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 10.0, padding: 1.5, scan_time: 3.0, scan_distance: 1.0}, time_s: 141.1, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.2, scan_time: 3.5, scan_distance: 0.5}, time_s: 44.947, commands: 5}
  - {behavior: {speed: 5.0, padding: 1.1, scan_time: 3.0, scan_distance: 1.0}, time_s: 380.31, commands: 11}
  final: {speed: 2.0, padding: 0.2, scan_time: 3.5, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 165.0, commands: 7}
  - {behavior: {speed: 7.0, padding: 1.7, scan_time: 5.0, scan_distance: 0.75}, time_s: 372.26, commands: 9}
  - {behavior: {speed: 0.5, padding: 0.2, scan_time: 4.0, scan_distance: 0.25}, time_s: 464.514, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.0, scan_time: 2.0, scan_distance: 0.75}, time_s: 56.475, commands: 5}
  final: {speed: 2.5, padding: 0.7, scan_time: 3.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 0.9, scan_time: 1.5, scan_distance: 1.0}, time_s: 38.776, commands: 5}
  - {behavior: {speed: 6.5, padding: 1.1, scan_time: 1.5, scan_distance: 0.5}, time_s: 152.8, commands: 7}
  - {behavior: {speed: 8.5, padding: 0.8, scan_time: 1.5, scan_distance: 0.5}, time_s: 60.1, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.3, scan_time: 3.0, scan_distance: 1.0}, time_s: 2003.311, commands: 13}
  - {behavior: {speed: 5.0, padding: 1.0, scan_time: 5.0, scan_distance: 0.5}, time_s: 288.153, commands: 7}
  - {behavior: {speed: 5.0, padding: 1.2, scan_time: 2.5, scan_distance: 0.5}, time_s: 324.532, commands: 9}
  - {behavior: {speed: 6.5, padding: 0.1, scan_time: 5.0, scan_distance: 1.0}, time_s: 166.657, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.7, scan_time: 0.5, scan_distance: 0.25}, time_s: 60.773, commands: 5}
  - {behavior: {speed: 8.5, padding: 1.9, scan_time: 2.0, scan_distance: 0.5}, time_s: 129.5, commands: 5}
  - {behavior: {speed: 1.0, padding: 2.0, scan_time: 0.5, scan_distance: 0.25}, time_s: 527.638, commands: 7}
  final: {speed: 2.0, padding: 0.2, scan_time: 5.0, scan_distance: 1.0}
  operator: detection-focused
- past:
  - {behavior: {speed: 4.5, padding: 0.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 52.781, commands: 5}
  - {behavior: {speed: 8.0, padding: 0.9, scan_time: 4.5, scan_distance: 0.75}, time_s: 168.069, commands: 5}
  - {behavior: {speed: 5.5, padding: 1.4, scan_time: 4.0, scan_distance: 0.75}, time_s: 702.449, commands: 15}
  - {behavior: {speed: 1.5, padding: 0.6, scan_time: 2.5, scan_distance: 1.0}, time_s: 246.486, commands: 7}
  - {behavior: {speed: 9.5, padding: 0.5, scan_time: 3.0, scan_distance: 1.0}, time_s: 72.953, commands: 5}
  - {behavior: {speed: 7.5, padding: 0.5, scan_time: 1.0, scan_distance: 0.75}, time_s: 110.539, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 3.0, scan_distance: 1.0}, time_s: 104.4, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.1, scan_time: 2.0, scan_distance: 1.0}, time_s: 40.5, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.0, scan_time: 2.5, scan_distance: 0.75}, time_s: 89.181, commands: 5}
  - {behavior: {speed: 0.5, padding: 1.3, scan_time: 1.5, scan_distance: 0.75}, time_s: 721.564, commands: 7}
  - {behavior: {speed: 2.5, padding: 1.9, scan_time: 1.0, scan_distance: 0.25}, time_s: 6137.072, commands: 117}
  - {behavior: {speed: 5.0, padding: 1.4, scan_time: 2.0, scan_distance: 0.75}, time_s: 173.817, commands: 5}
  - {behavior: {speed: 9.5, padding: 0.5, scan_time: 2.5, scan_distance: 0.5}, time_s: 53.7, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.8, scan_time: 0.5, scan_distance: 0.5}, time_s: 18.11, commands: 5}
  - {behavior: {speed: 7.0, padding: 1.9, scan_time: 5.0, scan_distance: 0.5}, time_s: 163.934, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.0, scan_time: 3.5, scan_distance: 0.25}, time_s: 90.78, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 4.0, scan_distance: 1.0}, time_s: 111.649, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.8, scan_time: 4.5, scan_distance: 1.0}, time_s: 766.061, commands: 13}
  - {behavior: {speed: 0.5, padding: 1.9, scan_time: 3.0, scan_distance: 1.0}, time_s: 1497.659, commands: 9}
  - {behavior: {speed: 4.5, padding: 2.0, scan_time: 4.0, scan_distance: 1.0}, time_s: 381.841, commands: 7}
  - {behavior: {speed: 3.0, padding: 0.6, scan_time: 2.5, scan_distance: 0.5}, time_s: 237.827, commands: 5}
  final: {speed: 2.0, padding: 0.3, scan_time: 2.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 3.5, scan_distance: 0.25}, time_s: 48.608, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.5, scan_time: 2.5, scan_distance: 0.25}, time_s: 126.172, commands: 7}
  final: {speed: 3.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 7.5, padding: 1.3, scan_time: 3.0, scan_distance: 0.25}, time_s: 50.159, commands: 5}
  - {behavior: {speed: 1.5, padding: 1.7, scan_time: 2.5, scan_distance: 1.0}, time_s: 250.272, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 0.5, scan_distance: 0.5}, time_s: 65.6, commands: 5}
  final: {speed: 4.5, padding: 2.0, scan_time: 3.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.5, padding: 1.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 36.09, commands: 5}
  - {behavior: {speed: 1.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.75}, time_s: 972.348, commands: 11}
  - {behavior: {speed: 7.0, padding: 1.0, scan_time: 1.0, scan_distance: 0.25}, time_s: 158.725, commands: 7}
  - {behavior: {speed: 5.5, padding: 0.7, scan_time: 2.5, scan_distance: 0.75}, time_s: 115.39, commands: 5}
  final: {speed: 3.5, padding: 1.0, scan_time: 4.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 7.5, padding: 0.6, scan_time: 0.5, scan_distance: 1.0}, time_s: 51.484, commands: 5}
  - {behavior: {speed: 1.0, padding: 0.3, scan_time: 5.0, scan_distance: 0.25}, time_s: 1178.216, commands: 9}
  - {behavior: {speed: 7.5, padding: 1.2, scan_time: 3.0, scan_distance: 0.75}, time_s: 245.074, commands: 9}
  - {behavior: {speed: 4.5, padding: 0.4, scan_time: 1.5, scan_distance: 0.75}, time_s: 94.44, commands: 5}
  - {behavior: {speed: 0.5, padding: 1.0, scan_time: 1.5, scan_distance: 0.25}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.2, scan_time: 1.0, scan_distance: 1.0}, time_s: 18.1, commands: 5}
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 0.5, scan_distance: 1.0}, time_s: 24.9, commands: 5}
  final: {speed: 2.0, padding: 1.6, scan_time: 1.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 1.7, scan_time: 2.0, scan_distance: 1.0}, time_s: 308.747, commands: 9}
  - {behavior: {speed: 8.0, padding: 0.2, scan_time: 4.0, scan_distance: 0.5}, time_s: 389.544, commands: 9}
  - {behavior: {speed: 9.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.25}, time_s: 113.156, commands: 5}
  - {behavior: {speed: 5.0, padding: 0.3, scan_time: 1.0, scan_distance: 0.5}, time_s: 77.491, commands: 5}
  - {behavior: {speed: 5.0, padding: 1.0, scan_time: 3.5, scan_distance: 0.5}, time_s: 299.11, commands: 7}
  - {behavior: {speed: 8.5, padding: 1.9, scan_time: 1.5, scan_distance: 1.0}, time_s: 56.23, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 182.35, commands: 7}
  - {behavior: {speed: 2.0, padding: 1.4, scan_time: 0.5, scan_distance: 0.5}, time_s: 141.815, commands: 5}
  final: {speed: 1.5, padding: 0.9, scan_time: 3.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.2, scan_time: 0.5, scan_distance: 0.5}, time_s: 49.3, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.75}, time_s: 113.294, commands: 7}
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 37.8, commands: 5}
  - {behavior: {speed: 4.0, padding: 0.1, scan_time: 1.0, scan_distance: 1.0}, time_s: 74.436, commands: 5}
  - {behavior: {speed: 2.5, padding: 0.5, scan_time: 1.0, scan_distance: 0.5}, time_s: 404.025, commands: 11}
  - {behavior: {speed: 2.0, padding: 0.6, scan_time: 0.5, scan_distance: 0.25}, time_s: 381.861, commands: 9}
  - {behavior: {speed: 1.5, padding: 1.0, scan_time: 2.5, scan_distance: 0.75}, time_s: 1150.059, commands: 15}
  - {behavior: {speed: 6.5, padding: 1.2, scan_time: 4.0, scan_distance: 0.25}, time_s: 966.684, commands: 21}
  final: {speed: 3.0, padding: 1.4, scan_time: 3.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.0, padding: 2.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 81.67, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.9, scan_time: 1.0, scan_distance: 0.75}, time_s: 90.297, commands: 5}
  - {behavior: {speed: 4.5, padding: 1.3, scan_time: 3.5, scan_distance: 0.75}, time_s: 544.296, commands: 15}
  final: {speed: 2.5, padding: 1.2, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 1.5, padding: 0.2, scan_time: 4.5, scan_distance: 0.5}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.6, scan_time: 1.5, scan_distance: 1.0}, time_s: 77.272, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.8, scan_time: 4.5, scan_distance: 0.75}, time_s: 197.551, commands: 7}
  - {behavior: {speed: 3.0, padding: 0.9, scan_time: 0.5, scan_distance: 0.75}, time_s: 42.167, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.1, scan_time: 5.0, scan_distance: 1.0}, time_s: 145.184, commands: 5}
  final: {speed: 4.0, padding: 0.3, scan_time: 4.0, scan_distance: 0.75}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.0, padding: 1.2, scan_time: 2.5, scan_distance: 0.75}, time_s: 1285.895, commands: 25}
  - {behavior: {speed: 5.5, padding: 0.8, scan_time: 3.0, scan_distance: 1.0}, time_s: 196.701, commands: 7}
  - {behavior: {speed: 2.0, padding: 0.4, scan_time: 3.0, scan_distance: 1.0}, time_s: 194.909, commands: 5}
  - {behavior: {speed: 7.5, padding: 0.2, scan_time: 2.5, scan_distance: 0.5}, time_s: 102.235, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.8, scan_time: 4.5, scan_distance: 0.25}, time_s: 270.977, commands: 7}
  - {behavior: {speed: 10.0, padding: 0.7, scan_time: 2.0, scan_distance: 0.75}, time_s: 114.757, commands: 7}
  - {behavior: {speed: 4.5, padding: 1.5, scan_time: 1.5, scan_distance: 1.0}, time_s: 130.316, commands: 7}
  - {behavior: {speed: 5.0, padding: 1.2, scan_time: 5.0, scan_distance: 1.0}, time_s: 1063.067, commands: 23}
  - {behavior: {speed: 0.5, padding: 1.7, scan_time: 3.0, scan_distance: 1.0}, time_s: 396.647, commands: 5}
  final: {speed: 0.5, padding: 0.3, scan_time: 4.0, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.8, scan_time: 1.0, scan_distance: 0.75}, time_s: 76.282, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.6, scan_time: 2.0, scan_distance: 0.5}, time_s: 303.319, commands: 9}
  - {behavior: {speed: 8.0, padding: 0.2, scan_time: 3.5, scan_distance: 0.25}, time_s: 180.577, commands: 7}
  - {behavior: {speed: 6.5, padding: 1.1, scan_time: 2.5, scan_distance: 0.25}, time_s: 173.962, commands: 7}
  - {behavior: {speed: 7.5, padding: 1.6, scan_time: 4.5, scan_distance: 0.5}, time_s: 148.598, commands: 7}
  - {behavior: {speed: 2.5, padding: 0.7, scan_time: 2.0, scan_distance: 0.75}, time_s: 204.192, commands: 7}
  - {behavior: {speed: 8.0, padding: 0.6, scan_time: 2.5, scan_distance: 0.5}, time_s: 116.723, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.4, scan_time: 1.5, scan_distance: 0.75}, time_s: 96.8, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.9, scan_time: 2.5, scan_distance: 0.75}, time_s: 374.906, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.8, scan_time: 3.0, scan_distance: 0.75}, time_s: 439.552, commands: 5}
  - {behavior: {speed: 8.0, padding: 0.7, scan_time: 2.5, scan_distance: 0.75}, time_s: 93.651, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.7, scan_time: 3.0, scan_distance: 0.25}, time_s: 149.2, commands: 7}
  - {behavior: {speed: 2.0, padding: 1.3, scan_time: 1.0, scan_distance: 0.25}, time_s: 937.166, commands: 17}
  - {behavior: {speed: 0.5, padding: 0.3, scan_time: 2.5, scan_distance: 0.25}, time_s: 600.0, commands: 5}
  final: {speed: 3.0, padding: 0.9, scan_time: 4.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 0.1, scan_time: 0.5, scan_distance: 0.25}, time_s: 104.092, commands: 5}
  - {behavior: {speed: 8.5, padding: 1.4, scan_time: 3.5, scan_distance: 0.75}, time_s: 91.9, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.3, scan_time: 3.5, scan_distance: 0.25}, time_s: 92.092, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.7, scan_time: 2.5, scan_distance: 0.25}, time_s: 534.543, commands: 15}
  final: {speed: 2.0, padding: 1.3, scan_time: 3.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 3.5, padding: 1.0, scan_time: 1.0, scan_distance: 0.5}, time_s: 212.676, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}, time_s: 122.902, commands: 5}
  - {behavior: {speed: 3.5, padding: 1.8, scan_time: 1.0, scan_distance: 0.75}, time_s: 159.239, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.2, scan_time: 0.5, scan_distance: 0.75}, time_s: 195.802, commands: 5}
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 1.5, scan_distance: 0.75}, time_s: 90.582, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.2, scan_time: 2.5, scan_distance: 0.25}, time_s: 377.702, commands: 11}
  - {behavior: {speed: 5.5, padding: 1.7, scan_time: 1.0, scan_distance: 0.25}, time_s: 100.58, commands: 5}
  - {behavior: {speed: 7.0, padding: 1.3, scan_time: 2.5, scan_distance: 0.5}, time_s: 346.199, commands: 9}
  - {behavior: {speed: 1.5, padding: 1.1, scan_time: 4.0, scan_distance: 0.75}, time_s: 1379.707, commands: 13}
  final: {speed: 2.0, padding: 1.1, scan_time: 3.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 5.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.5}, time_s: 1605.471, commands: 27}
  final: {speed: 3.0, padding: 1.9, scan_time: 5.0, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.7, scan_time: 0.5, scan_distance: 1.0}, time_s: 50.122, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.4, scan_time: 2.0, scan_distance: 1.0}, time_s: 52.6, commands: 5}
  final: {speed: 4.5, padding: 0.9, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 49.189, commands: 5}
  final: {speed: 3.5, padding: 1.3, scan_time: 4.0, scan_distance: 0.5}
  operator: speed-focused
