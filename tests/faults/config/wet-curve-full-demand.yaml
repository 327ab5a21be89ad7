# Fault-test scenario: the Re 460 with 400 t into a 400 m curve on wet rail at full demand from
# 15 m/s, long enough for any test run (the test stops the launch). The adaptive controller
# holds every axle near its optimum with its test torque, which excites the estimator at the
# peak. The rail is the seed's SBB Re 460 wet fit: on the `wet` set, with the estimator's
# estimate in the traction loop, the estimator loses its confidence within seconds after a
# restart of the plant in about two runs of five (its residual grows from 0.004 to 0.035 while
# data keep entering the fit; σ then honest and wide, health not ok for the rest of the run),
# an open defect of the estimator (docs/estimator.md, "What is missing or weak") that this test
# of the recovery from kills is not the place to hide or to hit at random.
name: faults-wet-curve
vehicle: {name: re460, trailing_mass_kg: 400000.0}
track:
  segments:
    - {type: straight, length_m: 100.0}
    - {type: transition, length_m: 80.0}
    - {type: curve, length_m: 20000.0, radius_m: 400.0, cant_m: 0.10}
rail_condition:
  base: {name: sbb460-wet-40kmh}
initial: {speed_mps: 15.0, position_m: 0.0}
duration_s: 300.0
sample_period_s: 0.001
sensors: {radar: true, seed: 1}
torque:
  - axles: [1, 2, 3, 4]
    points_s_Nm: [[0.0, 0.0], [2.0, 60000.0], [300.0, 60000.0]]
