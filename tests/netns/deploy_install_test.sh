#!/usr/bin/env bash
# The site description installs and its pieces are valid (docs/deployment.md):
#
#   deploy_install_test.sh --source-dir SRC --build-dir BUILD --work-dir DIR --domain D
#                          [--edge-domain E]
#
# For each host of deploy/hosts (onboard-loco1, depot, control): install-host.sh into a scratch
# root; the host's executables, configurations, site QoS file (both discovery servers) and units
# are there and its instances enabled under railtwin.target; systemd-analyze verify finds nothing
# to report on the enabled units (skipped if systemd-analyze is missing); every enabled railtwin
# service instance starts with its installed YAML, .env options and QoS file as its unit starts
# it (domain D instead of the site's, railtwin-edge's edge domain E, default 149, no interface
# whitelist) and exits 0 on SIGTERM: a key its parser rejects would exit 2.
set -uo pipefail

src="" build="" work="" domain="" edge_domain=149
while [[ $# -gt 0 ]]; do
  case "$1" in
    --source-dir) src="$2" ;;
    --build-dir) build="$2" ;;
    --work-dir) work="$2" ;;
    --domain) domain="$2" ;;
    --edge-domain) edge_domain="$2" ;;
    *) echo "deploy_install_test.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
[[ -n "$src" && -n "$build" && -n "$work" && -n "$domain" ]] || { echo "missing arguments" >&2; exit 2; }

dir="$work/deploy-install-$$"
rm -rf "$dir"
mkdir -p "$dir"
pid=""
status=1
cleanup() {
  [[ -n "$pid" ]] && kill -9 "$pid" 2> /dev/null
  if [[ $status -eq 0 ]]; then rm -rf "$dir"; else echo "files kept in $dir"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM
fail() { echo "FAIL: $*"; exit 1; }

# run_instance ROOT SERVICE INSTANCE: as ExecStart of railtwin-SERVICE@INSTANCE, with --domain.
run_instance() {
  local root="$1" service="$2" instance="$3" etc="$1/etc/railtwin"
  local args=() log="$dir/$service-$instance.log"
  local RAILTWIN_ARGS=""
  if [[ -f "$etc/$service/$instance.env" ]]; then
    # shellcheck disable=SC1090
    source "$etc/$service/$instance.env"
  fi
  case "$service" in
    record) args=(--config "$etc/$service/$instance.yaml" --out "$dir/$instance-run.csv") ;;
    monitor) args=("railtwin/$instance" --format csv --config "$etc/$service/$instance.yaml") ;;
    # The edge's own domain as well: the site's edge_domain_id is not the test's to use.
    edge) args=(--config "$etc/$service/$instance.yaml" --edge-domain "$edge_domain") ;;
    *) args=(--config "$etc/$service/$instance.yaml") ;;
  esac
  # shellcheck disable=SC2086
  RAILTWIN_QOS_FILE="$etc/railtwin_qos.xml" "$root/usr/local/bin/railtwin-$service" "${args[@]}" \
    --domain "$domain" $RAILTWIN_ARGS > "$log" 2>&1 &
  pid=$!
  local end=$((SECONDS + 60))
  # Running once it logged its first info line (configuration parsed, DDS participant created).
  until grep -q "info \[" "$log"; do
    kill -0 "$pid" 2> /dev/null || { wait "$pid"; fail "railtwin-$service@$instance exited $? at start: $(cat "$log")"; }
    ((SECONDS < end)) || fail "railtwin-$service@$instance did not start: $(cat "$log")"
    sleep 0.1
  done
  kill -TERM "$pid"
  wait "$pid"
  local rc=$?
  pid=""
  [[ $rc -eq 0 ]] || fail "railtwin-$service@$instance exit code $rc after SIGTERM: $(cat "$log")"
  echo "  railtwin-$service@$instance: started with its installed configuration, exit 0 on SIGTERM"
}

for host in onboard-loco1 depot control; do
  root="$dir/$host"
  echo "== $host"
  bash "$src/deploy/hosts/install-host.sh" "$host" --bin-dir "$build" --root "$root" \
    > "$dir/$host-install.log" 2>&1 || fail "install-host.sh $host: $(cat "$dir/$host-install.log")"
  qos="$root/etc/railtwin/railtwin_qos.xml"
  [[ -f "$root/etc/railtwin/host.env" ]] || fail "$host: host.env not installed"
  [[ "$(grep -c '<RemoteServer prefix="44.53.0[01].5f.45.50.52.4f.53.49.4d.41">' "$qos")" -eq 2 ]] ||
    fail "$host: the QoS file does not name both discovery servers"
  grep -q '<discoveryProtocol>CLIENT</discoveryProtocol>' "$qos" || fail "$host: not a discovery client"
  grep -q 'profile_name="railtwin.sensor.writer"' "$qos" || fail "$host: endpoint profiles missing"
  [[ -L "$root/etc/systemd/system/multi-user.target.wants/railtwin.target" ]] ||
    fail "$host: railtwin.target not enabled"
  units=()
  while read -r line; do
    line="${line%%#*}"
    [[ -n "${line// /}" ]] && units+=("${line// /}")
  done < "$src/deploy/hosts/$host/units"
  for u in "${units[@]}"; do
    [[ -L "$root/etc/systemd/system/railtwin.target.wants/$u" ]] || fail "$host: $u not enabled"
  done

  if command -v systemd-analyze > /dev/null; then
    # The scratch root gets the system's units (targets the railtwin units refer to) and the
    # programs outside /usr/local the units start.
    mkdir -p "$root/usr/lib/systemd" "$root/bin" "$root/usr/bin"
    cp -a /usr/lib/systemd/system "$root/usr/lib/systemd/"
    cp -L /bin/sh "$root/bin/sh"
    fds="$(command -v fast-discovery-server || true)"
    if [[ -n "$fds" ]]; then cp -L "$fds" "$root/usr/bin/fast-discovery-server"; fi
    fdt="$(command -v fastdds || true)"
    if [[ -n "$fdt" ]]; then cp -L "$fdt" "$root/usr/bin/fastdds"; fi
    out="$(systemd-analyze verify --root="$root" --man=no railtwin.target railtwin-shm-clean.service \
      "${units[@]}" 2>&1)"
    rc=$?
    [[ $rc -eq 0 && -z "$out" ]] || fail "$host: systemd-analyze verify (rc $rc): $out"
    echo "  systemd-analyze verify: ${units[*]} railtwin-shm-clean.service railtwin.target clean"
  else
    echo "  systemd-analyze not installed: unit verification skipped"
  fi

  for u in "${units[@]}"; do
    service="${u#railtwin-}"
    instance="${service#*@}"
    instance="${instance%.service}"
    service="${service%%@*}"
    [[ "$service" == discovery ]] && continue
    run_instance "$root" "$service" "$instance"
  done
done
status=0
echo "PASS"
