name: x
seed: 42
duration_s: 0.1
navigation: estimated
success: {}
orbit: {model: none, altitude_km: 321.123456789}
agents:
  - {id: 1, pose: [0.30000000000000004, 1e-300, -1.7976931348623157e308, 2.2250738585072014e-308, -0.0, 0.1]}
  - {id: 2147483647, pose: [1, 2, 3, 4, 5, 6], velocity: [1e-17, 2, 3]}
tasks:
  - {t: 1e5, agent: 1, goto: {pose: [1, 2, 3, 4, 5, 6], duration_s: 1e-9}}
  - {t: 1e5, agent: 1, goto: {pose: [1, 2, 3, 4, 5, 6], duration_s: 3, tolerance_m: 0.123456789012345678, profile: triangular}}
