# railtwin-foxglove --config deploy/config/foxglove.yaml (docs/foxglove.md)
# Command-line options override these keys (railtwin-foxglove --help). Defaults shown.
# Runtime keys (every service).
domain_id: 0
vehicle_id: 0               # 0: every vehicle on the domain; N: only vehicle N
name: foxglove
heartbeat_period_s: 1.0
log_level: info

# Bridge
address: 127.0.0.1          # this host only; an address of the control-centre network to serve it
port: 8765                  # 0: a free port (printed)
topics: [adhesion_estimate, vehicle_state, axle_state, controller_state, heartbeat]
timestamps: sample          # sample: time_s in ns (simulated/replayed time); receive: wall clock
client_queue_messages: 4096 # per client; a slow client loses its oldest (reported) [-]
client_buffer_bytes: 4194304 # in a client's socket before its queue holds [bytes]
inbox_capacity: 16384       # samples per topic between DDS and the bridge [-]
stats_period_s: 10.0        # statistics line period, 0 = none [s]
