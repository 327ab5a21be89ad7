# The twin of one vehicle in lock-step co-simulation on one domain:
#   vehicle   - railtwin-vehicle, lock-step master; publishes AxleStateBatch, VehicleState and the
#               driver's TractionDemand (deploy/config/vehicle.yaml, deploy/scenarios/twin-demo.yaml);
#               the run ends when its scenario ends;
#   traction  - railtwin-traction, lock-step participant, TorqueCommandBatch (deploy/config/traction.yaml);
#   estimator - railtwin-estimator on the axle states (deploy/config/estimator.yaml).
# From the build tree:  railtwin-launch deploy/twin.yaml --timeout 60
name: twin
domain_id: 0
stop_grace_s: 3
services:
  - name: vehicle
    # One AxleStateBatch per step and one TorqueCommandBatch back (traction below), with
    # implicit lock-step steps: the fastest exchange (docs/cosimulation.md). Readers of the
    # per-axle topics (railtwin-monitor railtwin/axle_state) need per_axle here.
    command: [railtwin-vehicle, --domain, "${domain_id}", --axle-state-form, batch]
    config: config/vehicle.yaml
    exit_ends_run: true
    # Vehicle and traction on CPUs of their own: each process's DDS receive thread and main
    # thread then share a core, and handing a sample over needs no cross-core wake-up (6.1-6.4x
    # real time against 5.1-5.7x unpinned on 2 cores, docs/benchmarks.md). The estimator shares
    # the vehicle's CPU and works while the vehicle waits. CPUs this machine lacks are left out
    # (docs/launch.md).
    cpus: [0]
    # Real-time FIFO scheduling for all three: a thread woken by a write (the DDS event and
    # receive threads) then waits until the writer blocks instead of preempting it (median 7.4x
    # against 6.0x, docs/benchmarks.md). Without CAP_SYS_NICE the launcher says so and the
    # services run with the normal policy.
    cpu_scheduling_policy: fifo
    cpu_scheduling_priority: 10

  - name: traction
    command: [railtwin-traction, --domain, "${domain_id}", --mode, lockstep,
              --lockstep-wait-demand, "true", --command-form, batch]
    config: config/traction.yaml
    cpus: [1]
    cpu_scheduling_policy: fifo
    cpu_scheduling_priority: 10

  - name: estimator
    command: [railtwin-estimator, --domain, "${domain_id}"]
    config: config/estimator.yaml
    cpus: [0]
    cpu_scheduling_policy: fifo
    cpu_scheduling_priority: 10
