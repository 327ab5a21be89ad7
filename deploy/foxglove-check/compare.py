#!/usr/bin/env python3
"""Compares messages decoded by ws-check.mjs or mcap-check.mjs (JSON lines) with their sources:
the run CSV that railtwin-replay published (every AxleState equals its row: time_s, wheel speed,
torque, reference speed; exact, both sides in shortest round-trip form) and, if given, the
estimate CSV a railtwin-record wrote at the same time (every AdhesionEstimate equals its row:
mu_used, mu_max, mu_max_std, creep_opt, condition, confidence; matched by axle and time_s).
Every time stamp (receive timestamp or log_time) must be the message's time_s in ns.
Prints the counts; exit 1 on any difference.
Usage: compare.py RUN.csv DECODED.jsonl [ESTIMATES.csv]"""
import csv
import json
import sys


CONDITIONS = ["unknown", "dry", "wet", "low", "very_low"]  # RailCondition in idl order


def read_csv(path):
    with open(path) as f:
        return [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]


def main(run_path, decoded_path, estimates_path=None):
    rows = read_csv(run_path)
    estimates = {}
    if estimates_path:
        for r in read_csv(estimates_path):
            estimates[(int(r["axle"]), float(r["time_s"]))] = r
    matched = 0
    bad = 0
    states = 0
    other = {}
    for line in open(decoded_path):
        d = json.loads(line)
        stamp = int(d.get("timestamp_ns", d.get("log_time_ns")))
        m = d["message"]
        if d["topic"] != "railtwin/axle_state":
            other[d["topic"]] = other.get(d["topic"], 0) + 1
            if "time_s" in m and stamp != round(m["time_s"] * 1e9):
                bad += 1
            if d["topic"] == "railtwin/adhesion_estimate" and estimates:
                r = estimates.get((m["axle_index"], m["time_s"]))
                if r is None:
                    bad += 1
                    print(f"estimate axle {m['axle_index']} t={m['time_s']}: not in {estimates_path}")
                    continue
                matched += 1
                want = {k: float(r[k]) for k in ("mu_used", "mu_max", "mu_max_std", "creep_opt")}
                want["condition_confidence"] = float(r["confidence"])
                for k, v in want.items():
                    if m[k] != v:
                        bad += 1
                        print(f"estimate axle {m['axle_index']} t={m['time_s']}: {k} {m[k]} != {v}")
                if CONDITIONS[m["condition"]] != r["condition"]:
                    bad += 1
            continue
        states += 1
        row = rows[m["sequence_number"]]
        a = m["axle_index"]
        want = {
            "time_s": float(row["time_s"]),
            "wheel_speed_radps": float(row[f"axle{a}_speed_radps"]),
            "torque_Nm": float(row[f"axle{a}_torque_Nm"]),
        }
        if row.get("vehicle_speed_mps"):
            want["reference_speed_mps"] = float(row["vehicle_speed_mps"])
        for k, v in want.items():
            if m[k] != v:
                bad += 1
                if bad < 10:
                    print(f"row {m['sequence_number']} axle {a}: {k} {m[k]} != {v}")
        if stamp != round(float(row["time_s"]) * 1e9):
            bad += 1
    print(f"axle states: {states} compared; estimates: {matched} compared "
          f"(of {len(estimates)} in the CSV); {bad} differences; messages per other topic: {other}")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        print(__doc__)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
