# dock-pair-estimated — dock-pair.yaml with `navigation: estimated`: the
# agents fly on their own sensors (model/sensors/sensors.h: relative GNSS
# 0.5 m / 0.05 m/s at 1 Hz, gyro, star tracker, LED vision 1 cm (r / 5 m)^2,
# latch switches, joint encoders) and on each other's AgentStatus broadcast,
# not on truth (agents/nav/nav.h).  Two cubesats 10 m apart along-track in
# orbit (500 km, CW: an along-track offset is an equilibrium) extend one EHS
# each toward the other, capture magnetically, latch, hold, then undock by
# reversing the electromagnet and separate.  Cubesat 1's port 0 (+x face,
# north outward) faces cubesat 2's port 2 (-x face, south outward): opposite
# polarities attract (model/magnet/magnet.h).  Both yaw 90 deg so +x_B of 1
# and -x_B of 2 lie along the line between them.
#
# Geometry as in dock-pair.yaml: a tip sits x + 0.128 m from its bus centre
# along the face normal, so the tips meet at x = 4.872 m each; the EHS tasks
# stop at 4.80 m, 14 cm apart, and the capture tasks' compliant booms let
# the magnets close the gap.
#
# What estimated navigation changes, and why this file differs from
# dock-pair.yaml where it does:
# * Each cubesat's absolute position is known to GNSS accuracy only (~0.13
#   m rms, the two receivers averaged), but the two agree on their
#   separation to the vision relative filters' accuracy (a few mm at 10 m,
#   ~1 mm latched), and docking needs only the latter.  The pose each
#   controller holds wanders with the GNSS-level estimate by ~0.1-0.2 m
#   (both cubesats together), so the bus thrusters work continually (~10-20
#   mN instead of ~0), and the separation of the buses is held to ~1-3 cm
#   instead of ~0.1 mm.
# * capture at t = 150 s (dock-pair.yaml: 160 s), the moment the deployment
#   ends: with the tips 14 cm +- a few cm apart and the buses drifting by a
#   cm or two, the permanent magnets could otherwise pull the tips together
#   while the booms are still position-held (seen at 155 s with seed 1);
#   compliance from the end of the deployment keeps the capture a capture
#   task's (captured ~152-154 s over seeds 1-5).
# * the final goto's tolerances are 0.3 m and 0.05 rad (defaults 0.05 m,
#   0.01 rad): a goto is done on the estimate, whose absolute error is
#   GNSS-level, and the thrust that chases it, applied at the folded centre
#   of mass while the booms are out (the centre of mass moves up to ~0.1 m),
#   turns the bus by ~0.01-0.04 rad (truth.csv pitch) against the attitude
#   loop.  The docking itself needs no looser tolerance.
#
# physics_hz 100, as dock-pair.yaml (its comment: against 1 kHz the capture
# comes at the same tick and the loads agree to 0.2 %; only the relative
# speed at capture, the last millimetres under the magnets' capped pull, is
# coarser, inside the 5 cm/s tolerance).
name: dock-pair-estimated
seed: 1
duration_s: 700
physics_hz: 100
control_hz: 10
command_latency_ticks: 1
orbit: {model: cw, altitude_km: 500}
navigation: estimated
agents:
  - {id: 1, pose: [0, -5, 0, 0, 0, 1.5707963267948966], ehs_ports: 1}
  - {id: 2, pose: [0, 5, 0, 0, 0, 1.5707963267948966], ehs_ports: 3}
tasks:
  # deploy toward each other (J2 = J3 = 0: along the face normal)
  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 0, j3_deg: 0, extend_m: 4.80, duration_s: 150}}
  - {t: 0, agent: 2, ehs: {port: 2, j2_deg: 0, j3_deg: 0, extend_m: 4.80, duration_s: 150}}
  # capture: compliant booms, permanent magnets; done when latched
  - {t: 150, agent: 1, capture: {port: 0, partner: 2, partner_port: 2, timeout_s: 120}}
  - {t: 150, agent: 2, capture: {port: 2, partner: 1, partner_port: 0, timeout_s: 120}}
  # hold (latched, compliant) until 340 s, then undock: cubesat 1 cancels
  # its permanent magnet; the latch lets go
  - {t: 340, agent: 1, release: {port: 0, timeout_s: 30}}
  # retract and separate
  - {t: 380, agent: 1, ehs: {port: 0, j2_deg: 0, j3_deg: 0, extend_m: 2.0, duration_s: 120}}
  - {t: 380, agent: 2, ehs: {port: 2, j2_deg: 0, j3_deg: 0, extend_m: 2.0, duration_s: 120}}
  - {t: 520, agent: 1, goto: {pose: [0, -8, 0, 0, 0, 1.5707963267948966], duration_s: 150, tolerance_m: 0.3, tolerance_rad: 0.05}}
success: {all_tasks_done: true}
