# Co-simulation demo for deploy/twin.yaml: the Re 460 with 600 t in tow starts at 5 m/s at full
# tractive-effort demand while the rail condition changes in time, dry -> wet -> the seed's
# SBB Re 460 wet-rail fit -> dry again, 8 s each, on straight track into a 600 m curve. The
# adhesion controller has to find each new optimum; the estimator has to follow it; the vehicle
# publishes each axle's true available adhesion in VehicleState for the comparison.
# The torque profile is not applied to the model by railtwin-vehicle: with publish_demand it
# becomes the driver's TractionDemand (sum of eta T / r0) for railtwin-traction, which
# commands the axle torques.
name: twin-demo
vehicle: {name: re460, trailing_mass_kg: 600000.0}
track:
  segments:
    - {type: straight, length_m: 150.0}
    - {type: transition, length_m: 40.0}
    - {type: curve, length_m: 2000.0, radius_m: 600.0, cant_m: 0.08}
rail_condition:
  base: {name: dry}
  zones:
    - {name: wet, set: wet, from_s: 8.0, to_s: 16.0}
    - {name: sbb460-wet, set: sbb460-wet-40kmh, from_s: 16.0, to_s: 24.0}
initial: {speed_mps: 5.0, position_m: 0.0}
duration_s: 32.0
sample_period_s: 0.001
sensors: {radar: true, seed: 1}
torque:
  - axles: [1, 2, 3, 4]
    points_s_Nm: [[0.0, 0.0], [2.0, 60000.0], [32.0, 60000.0]]
