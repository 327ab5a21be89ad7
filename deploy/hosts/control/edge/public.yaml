# railtwin-edge@public: the site's public topics (adhesion estimates, heartbeats, vehicle states)
# for DDS clients that are not Fast DDS, relayed read-only onto domain 11 with simple discovery
# (docs/deployment.md, "The edge for other DDS implementations"; wire contract: docs/topics.md).
domain_id: 10               # the site (discovery-server client, site QoS file, host.env interface)
transport: udp
name: edge-public
edge_domain_id: 11          # where foreign clients subscribe, e.g. Cyclone DDS with its defaults
edge_transport: udp
# edge_interfaces: [192.168.50.20]   # only the control-centre LAN; default: every interface
heartbeat_period_s: 1
log_level: info
