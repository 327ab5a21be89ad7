# The seed's Fig. 11 distributed: railtwin-vehicle (lock-step master, only the first bogie's
# axles commanded, driver's demand from deploy/scenarios/fig11-distributed.yaml) and
# railtwin-traction (lock-step participant, adaptive adhesion control of the 2 driven axles) as
# separate processes. From the build tree:  railtwin-launch deploy/fig11.yaml --timeout 300
# deploy/fig11-demo.sh runs it with monitors and draws the panels.
name: fig11
domain_id: 0
stop_grace_s: 3
services:
  # The axle states as one batch per step and each service on a CPU of its own, as in
  # deploy/twin.yaml; the commands stay per axle (the demo's monitor records
  # railtwin/torque_command). Not the real-time policy of twin.yaml by default: with both CPUs
  # taken by FIFO services (9.0x real time) monitors with the normal policy fell behind and
  # lost torque commands (172 851 of 190 002 recorded) once traction's history of 16 per axle
  # had moved on. deploy/fig11-demo.sh runs services and monitors FIFO where it may (5.6-8.3x).
  - name: vehicle
    command: [railtwin-vehicle, --domain, "${domain_id}", --scenario,
              "${launch_dir}/scenarios/fig11-distributed.yaml", --commanded-axles, "1", "2",
              --axle-state-form, batch]
    config: config/vehicle.yaml
    exit_ends_run: true
    cpus: [0]

  - name: traction
    command: [railtwin-traction, --domain, "${domain_id}", --mode, lockstep,
              --lockstep-wait-demand, "true", --axles, "2"]
    config: config/traction.yaml
    cpus: [1]
