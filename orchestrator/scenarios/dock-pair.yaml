# dock-pair — two cubesats 10 m apart along-track in orbit (500 km, CW: an
# along-track offset is an equilibrium) extend one EHS each toward the other,
# capture magnetically, latch, hold, then undock by reversing the
# electromagnet and separate.  Cubesat 1's port 0 (+x face, north outward)
# faces cubesat 2's port 2 (-x face, south outward): opposite polarities
# attract (model/magnet/magnet.h).  Both yaw 90 deg so +x_B of 1 and -x_B of 2
# lie along the line between them.
#
# Geometry: a tip sits x + 0.128 m from its bus centre along the face
# normal (box centre 0.223 m out, tip at x - x_folded/2 beyond it), so the
# tips meet at x = 4.872 m each; the EHS tasks stop at 4.80 m, 14 cm
# apart, and the capture tasks' compliant booms let the magnets close the
# gap (the permanent magnets pull ~1 mN there, ~1 N at 2.5 cm).
#
# physics_hz 100 (not the default 200): against the same run at 1 kHz the
# capture comes at the same tick (163.1 s), the latch's peak tick-mean load is
# 1.0035 vs 1.0032 N and the propellant 0.0091227 vs 0.0091074 kg (0.17 %);
# only the relative speed at capture, the last millimetres under the magnets'
# capped 1 N pull, is coarser (3.9 vs 1.5 cm/s, both inside the 5 cm/s
# tolerance).  It doubles the real-time factor (docs/benchmarks.md).
name: dock-pair
seed: 1
duration_s: 700
physics_hz: 100
control_hz: 10
command_latency_ticks: 1
orbit: {model: cw, altitude_km: 500}
navigation: truth
agents:
  - {id: 1, pose: [0, -5, 0, 0, 0, 1.5707963267948966], ehs_ports: 1}
  - {id: 2, pose: [0, 5, 0, 0, 0, 1.5707963267948966], ehs_ports: 3}
tasks:
  # deploy toward each other (J2 = J3 = 0: along the face normal)
  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 0, j3_deg: 0, extend_m: 4.80, duration_s: 150}}
  - {t: 0, agent: 2, ehs: {port: 2, j2_deg: 0, j3_deg: 0, extend_m: 4.80, duration_s: 150}}
  # capture: compliant booms, permanent magnets; done when latched
  - {t: 160, agent: 1, capture: {port: 0, partner: 2, partner_port: 2, timeout_s: 120}}
  - {t: 160, agent: 2, capture: {port: 2, partner: 1, partner_port: 0, timeout_s: 120}}
  # hold (latched, compliant) until 340 s, then undock: cubesat 1 cancels
  # its permanent magnet; the latch lets go
  - {t: 340, agent: 1, release: {port: 0, timeout_s: 30}}
  # retract and separate
  - {t: 380, agent: 1, ehs: {port: 0, j2_deg: 0, j3_deg: 0, extend_m: 2.0, duration_s: 120}}
  - {t: 380, agent: 2, ehs: {port: 2, j2_deg: 0, j3_deg: 0, extend_m: 2.0, duration_s: 120}}
  - {t: 520, agent: 1, goto: {pose: [0, -8, 0, 0, 0, 1.5707963267948966], duration_s: 150}}
success: {all_tasks_done: true}
