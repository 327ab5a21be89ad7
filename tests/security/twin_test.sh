#!/usr/bin/env bash
# The secured deployment end to end (ctest security_twin_lockstep, label security): the
# lock-step twin of deploy/security/twin-secure.yaml (vehicle, traction control and estimator,
# each with its own identity and permissions, UDP) runs to the end and reaches the same final
# state as the same launch without security; no security error is logged.
#   twin_test.sh TOOL LAUNCHER SOURCE_DIR DOMAIN          (exit 77 without openssl)
set -euo pipefail
tool=$1
launch=$2
src=$3
domain=$4
command -v openssl >/dev/null || { echo "SKIP: openssl not installed"; exit 77; }

work=$(mktemp -d /tmp/railtwin-security-twin.XXXXXX)
trap 'rm -rf "$work"' EXIT
bash "$tool" -q --services vehicle,traction,estimator "$work/sec"

# run NAME QOS_FILE_PATTERN: the twin over UDP for 5 s of simulated time; the vehicle's summary. The run ends with the
# vehicle's scenario; the estimator (not part of the lock-step loop) is not required.
run() {
  local name=$1 qos=$2 rc=0
  "$launch" "$src/deploy/security/twin-secure.yaml" --domain "$domain" --timeout 600 \
    --set "environment.RAILTWIN_QOS_FILE=$qos" \
    --set 'services.vehicle.command=[railtwin-vehicle, --domain, "${domain_id}", --transport, udp, --duration, "5"]' \
    --set 'services.traction.command=[railtwin-traction, --domain, "${domain_id}", --transport, udp, --mode, lockstep, --lockstep-wait-demand, "true"]' \
    --set 'services.estimator.command=[railtwin-estimator, --domain, "${domain_id}", --transport, udp]' \
    --set services.estimator.required=false >"$work/$name.log" 2>&1 || rc=$?
  if [[ $rc -ne 0 ]]; then
    echo "FAIL: $name run exited with $rc" >&2
    tail -n 30 "$work/$name.log" >&2
    exit 1
  fi
  grep -o 'summary: steps [0-9]*.*' "$work/$name.log" | sed -e 's/wall time [^,]*, real-time factor [^,]*, //' -e 's/; lock-step wall time: .*//'
}
plain=$(run plain "$src/deploy/qos/railtwin_qos.xml")
secured=$(run secured "$work/sec/\${name}.xml")
echo "plain:   $plain"
echo "secured: $secured"
grep -h 'summary:' "$work/plain.log" "$work/secured.log" | sed 's/.*\(wall time [^,]*, real-time factor [^,]*\).*/\1/'
if grep -q 'SECURITY' "$work/secured.log"; then
  echo "FAIL: security errors in the secured run:" >&2
  grep 'SECURITY' "$work/secured.log" | head -n 5 >&2
  exit 1
fi
# 5 s of simulated time in steps of 1 ms (deploy/config/vehicle.yaml).
[[ $plain == *"steps 5000,"* ]] || { echo "FAIL: the plain run did not finish: $plain" >&2; exit 1; }
[[ $secured == "$plain" ]] || { echo "FAIL: secured and plain runs differ" >&2; exit 1; }
echo "ok: the secured lock-step twin reaches the plain run's final state"
