# Learned by `trust adapt --learn --operator speed-focused,detection-focused --cases 25 --seed 2015 --adapt-with search`
# (29 sessions, 1364 commands).
kind: adaptation-case-base
schema_version: 1
scenario: patrol
components: [speed, padding, scan_time, scan_distance]
cases:
- past:
  - {behavior: {speed: 10.0, padding: 0.8, scan_time: 2.5, scan_distance: 0.5}, time_s: 100.8, commands: 5}
  - {behavior: {speed: 6.0, padding: 0.4, scan_time: 4.0, scan_distance: 0.25}, time_s: 288.027, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.9, scan_time: 1.0, scan_distance: 0.5}, time_s: 106.758, commands: 5}
  - {behavior: {speed: 9.5, padding: 0.7, scan_time: 2.5, scan_distance: 0.25}, time_s: 88.831, commands: 5}
  - {behavior: {speed: 3.0, padding: 2.0, scan_time: 0.5, scan_distance: 0.25}, time_s: 115.443, commands: 5}
  - {behavior: {speed: 1.0, padding: 1.0, scan_time: 2.5, scan_distance: 0.25}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 6.0, padding: 1.9, scan_time: 4.0, scan_distance: 0.25}, time_s: 259.215, commands: 7}
  final: {speed: 4.0, padding: 1.3, scan_time: 3.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 2.0, scan_time: 2.5, scan_distance: 1.0}, time_s: 121.73, commands: 7}
  - {behavior: {speed: 5.5, padding: 0.7, scan_time: 4.5, scan_distance: 0.75}, time_s: 326.262, commands: 7}
  - {behavior: {speed: 6.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.75}, time_s: 79.658, commands: 5}
  final: {speed: 3.5, padding: 1.1, scan_time: 4.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.8, scan_time: 0.5, scan_distance: 0.75}, time_s: 75.737, commands: 5}
  - {behavior: {speed: 4.5, padding: 1.9, scan_time: 2.5, scan_distance: 1.0}, time_s: 113.745, commands: 7}
  final: {speed: 3.5, padding: 0.6, scan_time: 4.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.2, scan_time: 1.0, scan_distance: 0.5}, time_s: 71.409, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.7, scan_time: 2.0, scan_distance: 0.5}, time_s: 1168.555, commands: 29}
  - {behavior: {speed: 3.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 72.776, commands: 5}
  - {behavior: {speed: 6.0, padding: 1.4, scan_time: 5.0, scan_distance: 0.75}, time_s: 667.905, commands: 13}
  - {behavior: {speed: 9.5, padding: 1.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 83.563, commands: 5}
  - {behavior: {speed: 6.0, padding: 1.1, scan_time: 2.5, scan_distance: 0.25}, time_s: 310.559, commands: 9}
  - {behavior: {speed: 0.5, padding: 2.0, scan_time: 5.0, scan_distance: 1.0}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 8.5, padding: 0.5, scan_time: 2.5, scan_distance: 1.0}, time_s: 65.094, commands: 5}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 0.5, scan_distance: 0.75}, time_s: 54.3, commands: 5}
  - {behavior: {speed: 7.0, padding: 2.0, scan_time: 5.0, scan_distance: 0.75}, time_s: 339.87, commands: 9}
  - {behavior: {speed: 3.0, padding: 0.9, scan_time: 0.5, scan_distance: 0.5}, time_s: 132.278, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.7, scan_time: 2.0, scan_distance: 0.5}, time_s: 515.78, commands: 13}
  - {behavior: {speed: 8.0, padding: 2.0, scan_time: 0.5, scan_distance: 0.25}, time_s: 33.508, commands: 5}
  - {behavior: {speed: 6.0, padding: 0.8, scan_time: 1.5, scan_distance: 0.5}, time_s: 107.114, commands: 5}
  final: {speed: 1.5, padding: 1.7, scan_time: 3.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 6.0, padding: 1.2, scan_time: 5.0, scan_distance: 0.5}, time_s: 370.383, commands: 9}
  final: {speed: 1.5, padding: 2.0, scan_time: 3.5, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 36.04, commands: 5}
  - {behavior: {speed: 7.0, padding: 0.2, scan_time: 3.5, scan_distance: 0.25}, time_s: 489.433, commands: 13}
  final: {speed: 1.5, padding: 2.0, scan_time: 3.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 10.0, padding: 1.5, scan_time: 3.0, scan_distance: 1.0}, time_s: 117.948, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.2, scan_time: 3.5, scan_distance: 0.5}, time_s: 188.43, commands: 7}
  - {behavior: {speed: 5.5, padding: 2.0, scan_time: 3.5, scan_distance: 1.0}, time_s: 183.98, commands: 7}
  final: {speed: 4.0, padding: 0.5, scan_time: 1.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 344.4, commands: 11}
  - {behavior: {speed: 10.0, padding: 1.4, scan_time: 2.5, scan_distance: 0.75}, time_s: 94.926, commands: 5}
  - {behavior: {speed: 5.5, padding: 1.5, scan_time: 0.5, scan_distance: 0.25}, time_s: 184.292, commands: 7}
  - {behavior: {speed: 4.0, padding: 1.2, scan_time: 3.5, scan_distance: 1.0}, time_s: 266.585, commands: 9}
  - {behavior: {speed: 5.0, padding: 1.7, scan_time: 4.0, scan_distance: 1.0}, time_s: 428.999, commands: 11}
  - {behavior: {speed: 4.5, padding: 1.4, scan_time: 2.5, scan_distance: 0.75}, time_s: 217.054, commands: 7}
  - {behavior: {speed: 7.5, padding: 1.5, scan_time: 3.5, scan_distance: 0.25}, time_s: 151.899, commands: 5}
  - {behavior: {speed: 7.5, padding: 0.9, scan_time: 4.5, scan_distance: 0.25}, time_s: 130.702, commands: 5}
  - {behavior: {speed: 0.5, padding: 0.2, scan_time: 3.5, scan_distance: 1.0}, time_s: 500.562, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.1, scan_time: 0.5, scan_distance: 0.75}, time_s: 14.4, commands: 5}
  - {behavior: {speed: 3.5, padding: 0.6, scan_time: 2.0, scan_distance: 1.0}, time_s: 75.705, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.1, scan_time: 1.5, scan_distance: 0.5}, time_s: 573.497, commands: 11}
  - {behavior: {speed: 1.0, padding: 0.4, scan_time: 3.0, scan_distance: 1.0}, time_s: 291.062, commands: 5}
  - {behavior: {speed: 10.0, padding: 0.4, scan_time: 3.5, scan_distance: 0.25}, time_s: 144.835, commands: 7}
  - {behavior: {speed: 1.5, padding: 1.2, scan_time: 4.5, scan_distance: 0.5}, time_s: 804.409, commands: 7}
  - {behavior: {speed: 10.0, padding: 0.1, scan_time: 2.5, scan_distance: 0.25}, time_s: 142.379, commands: 7}
  - {behavior: {speed: 9.5, padding: 1.1, scan_time: 0.5, scan_distance: 1.0}, time_s: 34.652, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.9, scan_time: 3.5, scan_distance: 0.75}, time_s: 141.046, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.4, scan_time: 4.0, scan_distance: 0.5}, time_s: 422.462, commands: 9}
  - {behavior: {speed: 0.5, padding: 0.5, scan_time: 2.0, scan_distance: 0.5}, time_s: 492.414, commands: 5}
  - {behavior: {speed: 2.0, padding: 1.5, scan_time: 1.0, scan_distance: 0.5}, time_s: 138.56, commands: 5}
  final: {speed: 2.0, padding: 2.0, scan_time: 4.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.5, padding: 0.9, scan_time: 1.5, scan_distance: 1.0}, time_s: 65.382, commands: 5}
  - {behavior: {speed: 6.5, padding: 1.1, scan_time: 1.5, scan_distance: 0.5}, time_s: 102.847, commands: 5}
  - {behavior: {speed: 8.0, padding: 0.2, scan_time: 4.5, scan_distance: 0.5}, time_s: 171.074, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.4, scan_time: 0.5, scan_distance: 0.25}, time_s: 284.303, commands: 9}
  final: {speed: 1.0, padding: 2.0, scan_time: 4.5, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 4.5, padding: 0.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 92.508, commands: 5}
  - {behavior: {speed: 8.0, padding: 0.9, scan_time: 4.5, scan_distance: 0.75}, time_s: 252.627, commands: 7}
  - {behavior: {speed: 8.0, padding: 1.4, scan_time: 4.0, scan_distance: 0.5}, time_s: 51.996, commands: 5}
  - {behavior: {speed: 1.0, padding: 0.3, scan_time: 2.0, scan_distance: 1.0}, time_s: 451.822, commands: 7}
  - {behavior: {speed: 1.0, padding: 1.3, scan_time: 2.0, scan_distance: 0.75}, time_s: 253.325, commands: 5}
  - {behavior: {speed: 5.5, padding: 1.1, scan_time: 2.5, scan_distance: 0.75}, time_s: 267.325, commands: 9}
  final: {speed: 2.5, padding: 1.2, scan_time: 4.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 3.5, scan_distance: 0.25}, time_s: 330.089, commands: 9}
  - {behavior: {speed: 8.5, padding: 2.0, scan_time: 2.5, scan_distance: 0.5}, time_s: 201.579, commands: 7}
  - {behavior: {speed: 7.0, padding: 0.1, scan_time: 1.0, scan_distance: 0.25}, time_s: 143.576, commands: 7}
  - {behavior: {speed: 6.5, padding: 0.6, scan_time: 1.5, scan_distance: 0.75}, time_s: 85.678, commands: 5}
  - {behavior: {speed: 4.0, padding: 1.7, scan_time: 2.0, scan_distance: 0.5}, time_s: 2007.198, commands: 43}
  - {behavior: {speed: 10.0, padding: 0.6, scan_time: 1.0, scan_distance: 0.75}, time_s: 78.7, commands: 5}
  - {behavior: {speed: 7.5, padding: 0.4, scan_time: 4.5, scan_distance: 0.75}, time_s: 89.032, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.5, scan_time: 5.0, scan_distance: 0.75}, time_s: 140.3, commands: 7}
  final: {speed: 4.0, padding: 1.5, scan_time: 5.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 7.5, padding: 1.3, scan_time: 3.0, scan_distance: 0.25}, time_s: 93.569, commands: 5}
  - {behavior: {speed: 1.5, padding: 1.7, scan_time: 2.5, scan_distance: 1.0}, time_s: 607.57, commands: 11}
  - {behavior: {speed: 2.5, padding: 1.4, scan_time: 0.5, scan_distance: 0.5}, time_s: 152.577, commands: 5}
  final: {speed: 3.5, padding: 1.1, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.5, padding: 1.4, scan_time: 1.0, scan_distance: 1.0}, time_s: 81.106, commands: 5}
  final: {speed: 1.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 7.5, padding: 0.6, scan_time: 0.5, scan_distance: 1.0}, time_s: 30.357, commands: 5}
  - {behavior: {speed: 1.0, padding: 0.3, scan_time: 5.0, scan_distance: 0.25}, time_s: 600.0, commands: 5}
  - {behavior: {speed: 1.0, padding: 1.7, scan_time: 1.5, scan_distance: 1.0}, time_s: 260.097, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.4, scan_time: 2.0, scan_distance: 1.0}, time_s: 96.52, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.8, scan_time: 5.0, scan_distance: 1.0}, time_s: 1456.151, commands: 21}
  - {behavior: {speed: 1.0, padding: 0.7, scan_time: 2.0, scan_distance: 0.75}, time_s: 342.087, commands: 5}
  - {behavior: {speed: 7.5, padding: 2.0, scan_time: 5.0, scan_distance: 0.25}, time_s: 255.658, commands: 7}
  - {behavior: {speed: 10.0, padding: 1.6, scan_time: 2.0, scan_distance: 0.25}, time_s: 78.6, commands: 5}
  - {behavior: {speed: 6.5, padding: 0.2, scan_time: 4.0, scan_distance: 1.0}, time_s: 203.997, commands: 7}
  - {behavior: {speed: 4.0, padding: 0.1, scan_time: 2.5, scan_distance: 1.0}, time_s: 85.679, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.4, scan_time: 0.5, scan_distance: 1.0}, time_s: 38.109, commands: 5}
  final: {speed: 3.5, padding: 1.0, scan_time: 5.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 1.7, scan_time: 2.0, scan_distance: 1.0}, time_s: 99.209, commands: 5}
  final: {speed: 1.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.0, padding: 0.2, scan_time: 0.5, scan_distance: 0.5}, time_s: 26.203, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.5, scan_time: 2.5, scan_distance: 0.75}, time_s: 152.517, commands: 7}
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 1.5, scan_distance: 0.25}, time_s: 148.4, commands: 7}
  - {behavior: {speed: 2.0, padding: 1.9, scan_time: 1.0, scan_distance: 0.5}, time_s: 308.155, commands: 9}
  - {behavior: {speed: 8.5, padding: 1.5, scan_time: 3.5, scan_distance: 0.75}, time_s: 102.968, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.6, scan_time: 0.5, scan_distance: 0.25}, time_s: 155.054, commands: 5}
  - {behavior: {speed: 7.5, padding: 1.8, scan_time: 3.5, scan_distance: 0.25}, time_s: 453.7, commands: 15}
  - {behavior: {speed: 6.5, padding: 1.2, scan_time: 4.0, scan_distance: 0.25}, time_s: 276.714, commands: 7}
  - {behavior: {speed: 8.0, padding: 1.4, scan_time: 1.0, scan_distance: 0.5}, time_s: 24.7, commands: 5}
  final: {speed: 3.0, padding: 1.4, scan_time: 3.0, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 8.0, padding: 2.0, scan_time: 1.5, scan_distance: 1.0}, time_s: 78.3, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.9, scan_time: 1.0, scan_distance: 0.75}, time_s: 47.218, commands: 5}
  - {behavior: {speed: 4.5, padding: 1.3, scan_time: 3.5, scan_distance: 0.75}, time_s: 332.503, commands: 7}
  final: {speed: 2.0, padding: 0.5, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 1.5, padding: 0.2, scan_time: 4.5, scan_distance: 0.5}, time_s: 517.674, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.6, scan_time: 1.5, scan_distance: 1.0}, time_s: 91.484, commands: 5}
  - {behavior: {speed: 9.5, padding: 1.8, scan_time: 4.5, scan_distance: 0.75}, time_s: 280.162, commands: 9}
  - {behavior: {speed: 1.0, padding: 1.4, scan_time: 3.0, scan_distance: 0.75}, time_s: 401.456, commands: 5}
  - {behavior: {speed: 9.5, padding: 2.0, scan_time: 4.0, scan_distance: 0.25}, time_s: 84.4, commands: 5}
  - {behavior: {speed: 8.0, padding: 1.1, scan_time: 4.5, scan_distance: 1.0}, time_s: 104.7, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.3, scan_time: 3.5, scan_distance: 0.75}, time_s: 257.755, commands: 9}
  - {behavior: {speed: 9.0, padding: 1.0, scan_time: 2.5, scan_distance: 1.0}, time_s: 122.877, commands: 5}
  - {behavior: {speed: 4.0, padding: 2.0, scan_time: 5.0, scan_distance: 1.0}, time_s: 896.025, commands: 17}
  final: {speed: 2.0, padding: 0.5, scan_time: 5.0, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.0, padding: 1.2, scan_time: 2.5, scan_distance: 0.75}, time_s: 164.17, commands: 5}
  - {behavior: {speed: 2.0, padding: 0.4, scan_time: 0.5, scan_distance: 0.75}, time_s: 57.559, commands: 5}
  - {behavior: {speed: 9.0, padding: 0.8, scan_time: 1.0, scan_distance: 0.25}, time_s: 61.881, commands: 5}
  - {behavior: {speed: 3.0, padding: 0.4, scan_time: 2.0, scan_distance: 0.5}, time_s: 1191.268, commands: 25}
  - {behavior: {speed: 2.5, padding: 1.1, scan_time: 2.5, scan_distance: 0.5}, time_s: 1014.383, commands: 21}
  - {behavior: {speed: 9.5, padding: 0.5, scan_time: 2.5, scan_distance: 1.0}, time_s: 32.726, commands: 5}
  - {behavior: {speed: 1.0, padding: 1.7, scan_time: 1.0, scan_distance: 1.0}, time_s: 63.46, commands: 5}
  final: {speed: 0.5, padding: 1.6, scan_time: 3.0, scan_distance: 0.5}
  operator: detection-focused
- past:
  - {behavior: {speed: 8.5, padding: 1.8, scan_time: 1.0, scan_distance: 0.75}, time_s: 55.746, commands: 5}
  - {behavior: {speed: 5.5, padding: 0.6, scan_time: 2.0, scan_distance: 0.5}, time_s: 587.645, commands: 17}
  - {behavior: {speed: 7.5, padding: 1.3, scan_time: 3.5, scan_distance: 1.0}, time_s: 208.216, commands: 7}
  - {behavior: {speed: 0.5, padding: 0.7, scan_time: 1.0, scan_distance: 0.75}, time_s: 363.522, commands: 5}
  final: {speed: 3.5, padding: 1.6, scan_time: 3.5, scan_distance: 0.5}
  operator: speed-focused
- past:
  - {behavior: {speed: 2.5, padding: 0.1, scan_time: 0.5, scan_distance: 0.25}, time_s: 559.78, commands: 11}
  - {behavior: {speed: 0.5, padding: 0.7, scan_time: 1.5, scan_distance: 0.75}, time_s: 548.627, commands: 5}
  - {behavior: {speed: 6.0, padding: 0.2, scan_time: 4.0, scan_distance: 0.25}, time_s: 212.839, commands: 7}
  - {behavior: {speed: 9.5, padding: 1.4, scan_time: 3.0, scan_distance: 1.0}, time_s: 53.3, commands: 5}
  - {behavior: {speed: 8.5, padding: 2.0, scan_time: 1.0, scan_distance: 0.75}, time_s: 58.469, commands: 5}
  final: {speed: 3.5, padding: 1.3, scan_time: 5.0, scan_distance: 0.75}
  operator: detection-focused
- past:
  - {behavior: {speed: 3.5, padding: 1.0, scan_time: 1.0, scan_distance: 0.5}, time_s: 272.248, commands: 9}
  - {behavior: {speed: 3.5, padding: 0.6, scan_time: 1.5, scan_distance: 0.5}, time_s: 191.842, commands: 5}
  - {behavior: {speed: 1.5, padding: 1.2, scan_time: 4.0, scan_distance: 0.25}, time_s: 600.017, commands: 5}
  - {behavior: {speed: 0.5, padding: 1.2, scan_time: 4.0, scan_distance: 0.75}, time_s: 600.018, commands: 5}
  - {behavior: {speed: 2.5, padding: 1.5, scan_time: 3.0, scan_distance: 1.0}, time_s: 169.424, commands: 5}
  - {behavior: {speed: 4.5, padding: 0.2, scan_time: 2.5, scan_distance: 0.5}, time_s: 160.027, commands: 5}
  - {behavior: {speed: 3.5, padding: 0.4, scan_time: 3.5, scan_distance: 0.75}, time_s: 1032.52, commands: 21}
  final: {speed: 5.0, padding: 1.1, scan_time: 4.5, scan_distance: 0.25}
  operator: speed-focused
- past:
  - {behavior: {speed: 5.0, padding: 0.1, scan_time: 5.0, scan_distance: 0.5}, time_s: 1231.93, commands: 25}
  - {behavior: {speed: 9.5, padding: 1.5, scan_time: 2.5, scan_distance: 0.75}, time_s: 107.482, commands: 7}
  - {behavior: {speed: 3.5, padding: 1.3, scan_time: 2.0, scan_distance: 0.5}, time_s: 716.177, commands: 17}
  final: {speed: 4.5, padding: 0.7, scan_time: 5.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 9.5, padding: 1.7, scan_time: 0.5, scan_distance: 1.0}, time_s: 21.7, commands: 5}
  - {behavior: {speed: 9.0, padding: 1.4, scan_time: 2.0, scan_distance: 1.0}, time_s: 72.52, commands: 5}
  final: {speed: 4.5, padding: 0.9, scan_time: 2.0, scan_distance: 0.25}
  operator: detection-focused
- past:
  - {behavior: {speed: 6.0, padding: 0.8, scan_time: 1.0, scan_distance: 1.0}, time_s: 66.33, commands: 5}
  final: {speed: 3.5, padding: 1.3, scan_time: 4.0, scan_distance: 0.5}
  operator: speed-focused
