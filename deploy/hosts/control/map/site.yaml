# railtwin-map on the control host of the multi-host site (docs/deployment.md, docs/map.md):
# fuses the estimates of every vehicle on the site's domain (the depot's railtwin-estimator@depot
# and onboard estimators) into the map of the site's lines; driver displays and traction
# controllers on the vehicles subscribe railtwin/low_adhesion_ahead through the discovery
# servers. All keys: deploy/config/map.yaml.
domain_id: 10
transport: udp
vehicle_id: 0
name: map
heartbeat_period_s: 1.0
log_level: info
lines:
  - {line_id: 4010, length_m: 20000}
publish_period_s: 1.0
full_publish_period_s: 30
