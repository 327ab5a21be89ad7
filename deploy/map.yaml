# The one-vehicle twin (deploy/twin.yaml) with the rail-condition map beside it: the estimator
# dead-reckons the vehicle's position on line 4010 from 0 m (its axle states carry none) and
# railtwin-map fuses its estimates (docs/map.md).
# From the build tree:  railtwin-launch deploy/map.yaml --timeout 60
#   railtwin-monitor railtwin/adhesion_map --domain 0 --format json
name: map
domain_id: 0
stop_grace_s: 3
services:
  - name: vehicle
    command: [railtwin-vehicle, --domain, "${domain_id}", --axle-state-form, batch]
    config: config/vehicle.yaml
    exit_ends_run: true
  - name: traction
    command: [railtwin-traction, --domain, "${domain_id}", --mode, lockstep,
              --lockstep-wait-demand, "true", --command-form, batch]
    config: config/traction.yaml
  - name: estimator
    command: [railtwin-estimator, --domain, "${domain_id}"]
    config: config/estimator-map.yaml
  - name: map
    command: [railtwin-map, --domain, "${domain_id}"]
    config: config/map.yaml
