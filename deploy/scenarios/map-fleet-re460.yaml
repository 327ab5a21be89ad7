# One train of the rail-condition map's fleet (docs/map.md "Fleet from simulated runs"): the
# Re 460 under the adaptive adhesion controller at full demand, from 12 m/s on 1.5 km of straight
# line 4010 with a wet stretch at 300-500 m and a leaf patch (mu0 0.12) at 800-950 m.
# deploy/map-fleet-demo.sh runs it ten times (sensor seeds and trailing loads varied) and fuses
# the ten estimators' outputs with railtwin-map-fleet --runs.
name: map-fleet-re460
vehicle: {name: re460, trailing_mass_kg: 400000.0}
track:
  segments:
    - {type: straight, length_m: 5000.0}
rail_condition:
  base: {name: dry}
  zones:
    - {name: wet, set: wet, from_m: 300.0, to_m: 500.0}
    - {name: leaves, set: dry, params: {mu0: 0.12}, from_m: 800.0, to_m: 950.0}
initial: {speed_mps: 12.0, position_m: 0.0}
duration_s: 60.0
sample_period_s: 0.002
truth_period_s: 0.1
sensors: {radar: true, seed: 1}
controller:
  mode: adaptive
  driven_axles: [1, 2, 3, 4]
  demand: {mode: ramp, ramp_target_N: 400000.0, ramp_rate_Nps: 150000.0}
output:
  run_csv: run.csv
  truth_csv: truth.csv
  source: "simulation: map fleet, straight line 4010, wet 300-500 m, leaves 800-950 m"
