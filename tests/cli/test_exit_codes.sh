#!/usr/bin/env bash
# The program's exit codes and messages (spec/outputs.md): 0 ok, 1 mission failed, 2 bad input.
set -u
Q=${QUADNAV:?} ; C=${SRC:?}/courses
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pat=$2; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: exit $rc, expected $code: $*"; cat "$tmp/err"; fail=1; return; fi
  if [ -n "$pat" ] && ! grep -q -- "$pat" "$tmp/out" "$tmp/err"; then
    echo "FAIL: no '$pat' in the output of: $*"; cat "$tmp/out" "$tmp/err"; fail=1; fi
}
for c in "$C"/*.json; do expect 0 "valid" -- "$Q" check "$c"; done
expect 0 "cannot be flown over" -- "$Q" check "$C/default.json"
printf '{"format": "quadnav-course/1",\n "box": {\n}' > "$tmp/syntax.json"
expect 2 "line 3, column 2" -- "$Q" check "$tmp/syntax.json"
sed 's/"tolerance"/"tolerence"/' "$C/default.json" > "$tmp/typo.json"
expect 2 "target.tolerence: unknown key" -- "$Q" check "$tmp/typo.json"
expect 2 "cannot open file" -- "$Q" check "$tmp/missing.json"
expect 2 "" -- "$Q" check
expect 2 "" -- "$Q" plan "$C/default.json" --resolution -1
expect 2 "" -- "$Q" nosuchcommand
# A bad course writes nothing.
expect 2 "unknown key" -- "$Q" plan "$tmp/typo.json" --out "$tmp/bad.csv"
[ -e "$tmp/bad.csv" ] && { echo "FAIL: output written for a bad course"; fail=1; }
# Plan: CSV header and start/target rows.
expect 0 "path" -- "$Q" plan "$C/default.json" --out "$tmp/p/path.csv"
head -1 "$tmp/p/path.csv" | grep -qx 'x,y,z' || { echo "FAIL: path.csv header"; fail=1; }
sed -n 2p "$tmp/p/path.csv" | grep -qx '0.5,3,-1' || { echo "FAIL: path.csv starts elsewhere"; fail=1; }
tail -1 "$tmp/p/path.csv" | grep -qx '9.5,3,-1.5' || { echo "FAIL: path.csv ends elsewhere"; fail=1; }
expect 0 "" -- "$Q" plan "$C/default.json" --samples 50 --out "$tmp/p/s.csv"
[ "$(wc -l < "$tmp/p/s.csv")" -eq 52 ] || { echo "FAIL: --samples 50 gives 51 waypoints"; fail=1; }
# No path: exit 1 with a message.
python3 - "$C/default.json" "$tmp/blocked.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["obstacles"].append({"type": "elliptic_cylinder", "center": [6.5, 3.0], "semi_axes": [0.3, 9.0], "top_z": -5.0})
json.dump(c, open(sys.argv[2], "w"))
PY
expect 1 "no collision-free path" -- "$Q" plan "$tmp/blocked.json" --out "$tmp/blocked.csv"
[ -e "$tmp/blocked.csv" ] && { echo "FAIL: output written with no path"; fail=1; }
# Solve: outputs of spec/outputs.md, bad solver options are bad input.
expect 0 "collision free" -- "$Q" solve "$C/rotated.json" --out "$tmp/s"
head -1 "$tmp/s/solution.csv" | grep -qx 't,px,py,pz,phi,theta,psi,vx,vy,vz,p,q,r,u1,u2,u3,u4' || { echo "FAIL: solution.csv header"; fail=1; }
[ "$(wc -l < "$tmp/s/solution.csv")" -eq 102 ] || { echo "FAIL: solution.csv rows"; fail=1; }
python3 - "$tmp/s/summary.json" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
for k, t in [("status", str), ("success", bool), ("iterations", int), ("solve_time_s", float),
             ("objective", float), ("max_constraint_violation", float)]:
    assert isinstance(s[k], t), (k, s.get(k))
assert s["success"] is True
PY
expect 2 "no_such_option" -- "$Q" solve "$C/default.json" --solver ipopt --ipopt no_such_option=1 --out "$tmp/bad"
expect 2 "expected key=value" -- "$Q" solve "$C/default.json" --solver ipopt --ipopt tol --out "$tmp/bad"
expect 2 "--solver: sqpx not in" -- "$Q" solve "$C/default.json" --solver sqpx
expect 2 "unknown option 'toll'" -- "$Q" solve "$C/default.json" --riccati toll=1 --out "$tmp/bad"
expect 2 "--ipopt applies to --solver ipopt" -- "$Q" solve "$C/default.json" --ipopt tol=1e-4
expect 2 "--hessian gauss-newton applies to the riccati, sqp and rti solvers" -- "$Q" fly "$C/default.json" --solver ipopt --hessian gauss-newton --out "$tmp/bad"
expect 2 "--sqp applies to --solver sqp or rti, not riccati" -- "$Q" solve "$C/default.json" --sqp qp_tol=1e-6 --out "$tmp/bad"
expect 2 "--sqp rti_feedback=both: must be sensitivity or qp" -- "$Q" fly "$C/default.json" --solver rti --sqp rti_feedback=both --out "$tmp/bad"
expect 2 "--sqp rti_theta=new: must be prior or updated" -- "$Q" fly "$C/default.json" --solver rti --sqp rti_theta=new --out "$tmp/bad"
expect 2 "--riccati applies to --solver riccati" -- "$Q" solve "$C/default.json" --solver sqp --riccati tol=1e-4 --out "$tmp/bad"
expect 2 "--delay 0: expected none, measured" -- "$Q" fly "$C/default.json" --delay 0 --out "$tmp/bad"
expect 2 "--delay soon: expected none, measured" -- "$Q" verify --runs 1 --delay soon --out "$tmp/bad.jsonl"
expect 2 "--presolve: must be a number >= 0" -- "$Q" fly "$C/default.json" --presolve -1 --out "$tmp/bad"
[ -e "$tmp/bad" ] || [ -e "$tmp/bad.jsonl" ] && { echo "FAIL: output written for a bad solver option"; fail=1; }
[ -e "$tmp/bad" ] && { echo "FAIL: output written for bad options"; fail=1; }
expect 1 "did not converge" -- "$Q" solve "$C/default.json" --max-iter 2
expect 1 "no collision-free path" -- "$Q" solve "$tmp/blocked.json"
# Fly: the closed loop's files (spec/outputs.md) and exit codes.
expect 0 "SUCCESS" -- "$Q" fly "$C/rotated.json" --perturb 0.2 --seed 3 --out "$tmp/f"
for f in plant.csv steps.csv summary.json path.csv plan0.csv; do [ -s "$tmp/f/$f" ] || { echo "FAIL: fly wrote no $f"; fail=1; }; done
head -1 "$tmp/f/plant.csv" | grep -qx 't,px,py,pz,phi,theta,psi,vx,vy,vz,p,q,r,u1,u2,u3,u4' || { echo "FAIL: plant.csv header"; fail=1; }
[ "$(wc -l < "$tmp/f/plant.csv")" -eq 1002 ] || { echo "FAIL: plant.csv has a row per sub-step and t = 0"; fail=1; }
head -1 "$tmp/f/steps.csv" | grep -q '^t,y_px,.*,y_r,est_px,.*,est_r,th_mass,th_arm,th_Ixx,th_Iyy,th_Izz,th_yaw_coeff,th_thrust_gain,th_drag,th_gravity,u1,u2,u3,u4,status,iterations,solve_time_s,fallback' || { echo "FAIL: steps.csv header"; fail=1; }
# The other solvers: SQP to convergence, and RTI with its phases in steps.csv.
expect 0 "solve    success" -- "$Q" solve "$C/rotated.json" --solver sqp --out "$tmp/sqp"
expect 0 "(after the EKF update: rti_theta=updated)" -- "$Q" fly "$C/default.json" --solver rti --perturb 0.2 --seed 2 --no-report --out "$tmp/rti"
grep -q "steps after the first solved by the interior point 0$" "$tmp/out" || { echo "FAIL: fly does not count RTI's steps by the interior point"; fail=1; }
head -1 "$tmp/rti/steps.csv" | grep -q ',deadline_miss,prepare_s,feedback_s,qp_iterations,nis,measurement_rejected,dropped,outlier,input_source,reseeded,th_rotor1,th_rotor2,th_rotor3,th_rotor4,th_wind_n,th_wind_e,th_wind_d,sd_rotor1,sd_rotor2,sd_rotor3,sd_rotor4,sd_wind_n,sd_wind_e,sd_wind_d,fault_detected,cold_restart$' || { echo "FAIL: steps.csv has no RTI phase and condition columns"; fail=1; }
# A step whose warm start was given up (the default course's seed 5, step 1: x̂ departs from the
# plan after the EKF's first update) is printed, counted and marked in steps.csv.
expect 0 "cold restarts 1$" -- "$Q" fly "$C/default.json" --perturb 0.2 --seed 5 --no-report --out "$tmp/cold"
python3 - "$tmp/cold" <<'PY' || fail=1
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/steps.csv")))
marked = [k for k, r in enumerate(rows) if r["cold_restart"] == "1"]
count = json.load(open(sys.argv[1] + "/summary.json"))["compute"]["cold_restarts"]
assert marked == [1] and count == 1, f"FAIL: cold restarts at {marked}, counted {count}"
PY
# The operating conditions estimated (model.md version 2): a weak rotor is flown and named.
expect 2 "--estimate" -- "$Q" fly "$C/default.json" --estimate gusts --out "$tmp/bad_estimate"
[ ! -e "$tmp/bad_estimate" ] || { echo "FAIL: a bad --estimate created its output directory"; fail=1; }
expect 0 "rotor2                0.8" -- "$Q" fly "$C/default.json" --perturb 0.1 --seed 1 --rotor-fault 2:0.8@3.0 --estimate rotors --no-report --out "$tmp/rotor"
grep -q '"estimate": "rotors"' "$tmp/rotor/summary.json" || { echo "FAIL: summary.json does not name --estimate"; fail=1; }
grep -q ',rti_step,' "$tmp/rti/steps.csv" || { echo "FAIL: no RTI step in steps.csv"; fail=1; }
grep -q '"rti_theta": "updated"' "$tmp/rti/summary.json" || { echo "FAIL: summary.json does not name RTI's θ̂"; fail=1; }
grep -q '"rti_theta": null' "$tmp/f/summary.json" || { echo "FAIL: rti_theta is not null for riccati"; fail=1; }
# The Riccati solver's threads: by default the cores the process may run on (at most 2), 1 when
# pinned to one core, as --riccati threads=T says; the same flight, bit for bit, either way.
cores=$(nproc); want=$(( cores >= 2 ? 2 : 1 ))
"$Q" fly "$C/rotated.json" --perturb 0.2 --seed 3 --no-report --out "$tmp/t1" --riccati threads=1 > /dev/null 2>&1
threads() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["compute"]["riccati_threads"])' "$1"; }
[ "$(threads "$tmp/f/summary.json")" = "$want" ] || { echo "FAIL: the default threads are not $want on $cores cores"; fail=1; }
[ "$(threads "$tmp/t1/summary.json")" = 1 ] || { echo "FAIL: threads=1 not recorded"; fail=1; }
cmp -s "$tmp/f/plant.csv" "$tmp/t1/plant.csv" || { echo "FAIL: one thread and the default flew different flights"; fail=1; }
if command -v taskset > /dev/null; then
  taskset -c 0 "$Q" fly "$C/default.json" --no-report --out "$tmp/pinned" > "$tmp/pinned.txt" 2>&1
  [ "$(threads "$tmp/pinned/summary.json")" = 1 ] || { echo "FAIL: pinned to one core, not one thread"; fail=1; }
  grep -q "exact Hessian, 1 thread," "$tmp/pinned.txt" || { echo "FAIL: fly does not print its threads"; fail=1; }
fi
# The thrust disturbance the EKF assumes: --input-noise's unless --ekf-input-noise, in summary.json.
assumed() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["estimator"]["input_noise"])' "$1"; }
expect 0 "the EKF assumes 0.01 N" -- "$Q" fly "$C/default.json" --perturb 0.2 --seed 1 --input-noise 0.01 --no-report --out "$tmp/in1"
expect 1 "the EKF assumes 0 N" -- "$Q" fly "$C/default.json" --perturb 0.2 --seed 1 --input-noise 0.01 --ekf-input-noise 0 --no-report --out "$tmp/in0"
[ "$(assumed "$tmp/in1/summary.json")" = 0.01 ] || { echo "FAIL: estimator.input_noise is not --input-noise's"; fail=1; }
[ "$(assumed "$tmp/in0/summary.json")" = 0.0 ] || { echo "FAIL: --ekf-input-noise 0 not recorded"; fail=1; }
[ "$(assumed "$tmp/f/summary.json")" = 0.0 ] || { echo "FAIL: the EKF assumes input noise by default"; fail=1; }
python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["riccati_threads"] is None' "$tmp/sqp/summary.json" || { echo "FAIL: solve's riccati_threads is not null for sqp"; fail=1; }
# A batch's runs: one thread each, even with one job, unless --riccati threads=T.
"$Q" verify --runs 2 --obstacles 1 --jobs 1 --out "$tmp/jobs.jsonl" > /dev/null 2>&1 || { echo "FAIL: verify --jobs 1"; fail=1; }
"$Q" verify --runs 1 --obstacles 1 --riccati threads=2 --out "$tmp/jobs2.jsonl" > /dev/null 2>&1 || { echo "FAIL: verify threads=2"; fail=1; }
python3 - "$tmp/jobs.jsonl" "$tmp/jobs2.jsonl" <<'PY' || fail=1
import json, sys
for f, want in ((sys.argv[1], 1), (sys.argv[2], 2)):
    for l in open(f):
        t = json.loads(l)["compute"]["riccati_threads"]
        assert t == want, f"FAIL: a verify run took {t} threads, not {want}"
PY
# A verify run's replay command flies it again, bit for bit, with the controller's options.
"$Q" verify --runs 1 --obstacles 2 --solver rti --sqp rti_theta=prior --effort-weight 500 --tilt-max 0.9 --presolve 80 --input-noise 0.004 --ekf-input-noise 0.005 --terminal-scale 0.5 --out "$tmp/replay.jsonl" > /dev/null 2>&1 || { echo "FAIL: verify for the replay"; fail=1; }
python3 - "$tmp/replay.jsonl" "$Q" "$tmp/replay" <<'PY' || fail=1
import json, os, subprocess, sys
line = json.loads(open(sys.argv[1]).readline())
cmd = line["replay"]
for flag in ("--sqp rti_theta=prior", "--effort-weight 500", "--tilt-max 0.9", "--presolve 80",
             "--input-noise 0.004", "--ekf-input-noise 0.005", "--terminal-scale 0.5"):
    assert flag in cmd, "FAIL: the replay command lacks " + flag + ": " + cmd
os.makedirs(sys.argv[3], exist_ok=True)
cmd = cmd.replace("quadnav ", sys.argv[2] + " ") + " --no-report --out out"
subprocess.run(cmd, shell=True, cwd=sys.argv[3], capture_output=True)
s = json.load(open(os.path.join(sys.argv[3], "out", "summary.json")))
assert (s["success"], s["min_clearance_m"]) == (line["success"], line["min_clearance_m"]), \
    "FAIL: the replay flew another flight"
assert line["batch"]["presolve"] == 80 and s["control"]["presolve"] == 80, "FAIL: presolve not named"
assert (line["input_noise"], line["batch"]["ekf_input_noise"]) == (0.004, 0.005), "FAIL: verify's input noise not named"
assert (s["input_noise"], s["estimator"]["input_noise"]) == (0.004, 0.005), "FAIL: the replay's input noise"
assert s["control"]["terminal_scale"] == 0.5, "FAIL: the replay's terminal window"
assert s["compute"]["presolve_iterations"] > 0 and s["compute"]["presolve_status"], \
    "FAIL: no presolve in the replayed flight's summary"
PY
python3 - "$tmp/f/summary.json" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
assert s["success"] is True and s["failures"] == [] and isinstance(s["reached_at_s"], float)
for k in ["min_clearance_m", "effort", "max_total_thrust"]: assert isinstance(s[k], float), k
for k in ["total_s", "step_median_s", "step_p99_s", "step_max_s"]: assert isinstance(s["compute"][k], float), k
assert isinstance(s["compute"]["fallbacks"], int) and s["seed"] == 3
assert set(s["params_true"]) == set(s["params_estimated"]) and len(s["params_true"]) == 16  # model.md v2
assert s["violation_input"] is None and s["control"]["estimate"] == "none"
PY
# A start spinning at pitch 89.9 deg tumbles out of the model in its first sub-step: a failed
# flight with its files (one plant sample, finite), no report, exit 1; a pitch of 90 is bad input.
python3 - "$C/default.json" "$tmp/tumble.json" "$tmp/pitch90.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["start"]["attitude_deg"], c["start"]["rates"] = [0, 89.9, 0], [0, 30, 0]
json.dump(c, open(sys.argv[2], "w"))
c["start"]["attitude_deg"], c["start"]["rates"] = [0, 90, 0], [0, 0, 0]
json.dump(c, open(sys.argv[3], "w"))
PY
expect 1 "the vehicle tumbled at t = 0.01 s" -- "$Q" fly "$tmp/tumble.json" --out "$tmp/tumble"
expect 2 "start.attitude_deg\[1\]: pitch 90 deg is not strictly between" -- "$Q" check "$tmp/pitch90.json"
python3 - "$tmp/tumble" <<'PY' || fail=1
import json, math, sys, os
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
assert s["success"] is False and s["safe"] is False and abs(s["tumbled_at_s"] - 0.01) < 1e-12
rows = open(d + "/plant.csv").read().split("\n")[1:-1]
assert len(rows) == 1 and all(math.isfinite(float(v)) for v in rows[0].split(",")), rows
assert len(open(d + "/steps.csv").read().split("\n")) == 2  # the header alone
assert not os.path.exists(d + "/report.html")
PY
# Same seed, same flight, bit for bit.
"$Q" fly "$C/rotated.json" --perturb 0.2 --seed 3 --no-report --out "$tmp/f2" >/dev/null 2>&1
cmp -s "$tmp/f/plant.csv" "$tmp/f2/plant.csv" || { echo "FAIL: same seed, different plant.csv"; fail=1; }
# Reports: written by fly unless --no-report, rebuilt from the logs alone by `quadnav report`.
for f in report.html overview.svg; do [ -s "$tmp/f/$f" ] || { echo "FAIL: fly wrote no $f"; fail=1; }; done
[ -e "$tmp/f2/report.html" ] && { echo "FAIL: --no-report wrote report.html"; fail=1; }
expect 0 "report.html" -- "$Q" report "$tmp/f2"
cmp -s "$tmp/f/overview.svg" "$tmp/f2/overview.svg" || { echo "FAIL: report DIR differs from fly's"; fail=1; }
[ -s "$tmp/f2/report.html" ] || { echo "FAIL: report DIR wrote no report.html"; fail=1; }
expect 2 "cannot open file" -- "$Q" report "$tmp/nothing-here"
mkdir -p "$tmp/broken" && cp "$tmp/f"/*.csv "$tmp/f"/*.json "$tmp/broken/" && echo '{' > "$tmp/broken/summary.json"
expect 2 "summary.json: not JSON" -- "$Q" report "$tmp/broken"
[ -e "$tmp/broken/report.html" ] && { echo "FAIL: report written from broken logs"; fail=1; }
expect 2 "" -- "$Q" fly "$C/default.json" --perturb 2
expect 2 "--noise loud" -- "$Q" fly "$C/default.json" --noise loud --out "$tmp/bad2"
[ -e "$tmp/bad2" ] && { echo "FAIL: output written for a bad option"; fail=1; }
expect 2 "unknown key" -- "$Q" fly "$tmp/typo.json" --out "$tmp/bad3"
[ -e "$tmp/bad3" ] && { echo "FAIL: output written for a bad course"; fail=1; }
expect 1 "no collision-free path" -- "$Q" fly "$tmp/blocked.json" --out "$tmp/blocked"
# Generate and verify: shards are disjoint and their union is the unsharded run.
expect 0 "feasible" -- "$Q" generate --seed 4 --obstacles 3 --out "$tmp/g.json"
expect 0 "valid" -- "$Q" check "$tmp/g.json"
expect 2 "--obstacles" -- "$Q" generate --obstacles 5-2
expect 0 "success" -- "$Q" verify --runs 4 --obstacles 0-2 --seed 9 --jobs 2 --out "$tmp/all.jsonl"
expect 0 "" -- "$Q" verify --runs 4 --obstacles 0-2 --seed 9 --jobs 2 --shard 0/2 --out "$tmp/s0.jsonl"
expect 0 "" -- "$Q" verify --runs 4 --obstacles 0-2 --seed 9 --jobs 2 --shard 1/2 --out "$tmp/s1.jsonl"
expect 0 "4 runs" -- "$Q" verify --merge "$tmp/s0.jsonl" "$tmp/s1.jsonl" --out "$tmp/merged.jsonl"
python3 - "$tmp" <<'PY' || fail=1
import json, sys
d = sys.argv[1]
load = lambda f: [json.loads(l) for l in open(f"{d}/{f}")]
a, s0, s1, m = load("all.jsonl"), load("s0.jsonl"), load("s1.jsonl"), load("merged.jsonl")
r0, r1 = {l["run"] for l in s0}, {l["run"] for l in s1}
assert r0 and r1 and not (r0 & r1), "shards overlap"
assert r0 | r1 == {l["run"] for l in a} == {0, 1, 2, 3}, "union differs"
key = lambda l: (l["run"], l["course_seed"], l["flight_seed"], l["success"], l.get("min_clearance_m"))
assert sorted(map(key, a)) == sorted(map(key, m)), "merged results differ from the unsharded run"
PY
expect 2 "--shard" -- "$Q" verify --runs 4 --shard 2/2 --out "$tmp/x.jsonl"
echo '{"run": 3, "failures": [1]}' > "$tmp/badres.jsonl"
expect 2 "badres.jsonl:1: not a result line (\"failures\" must hold strings)" -- "$Q" verify --merge "$tmp/badres.jsonl" --report "$tmp/bad.html"
[ -e "$tmp/bad.html" ] && { echo "FAIL: report written from a bad results file"; fail=1; }
expect 0 "appears again" -- "$Q" verify --merge "$tmp/s0.jsonl" "$tmp/s0.jsonl"
# Batches of other settings keep their runs when merged (one report across faults).
"$Q" verify --runs 2 --obstacles 1-2 --seed 7 --wind 1 --estimate wind --out "$tmp/w.jsonl" >/dev/null 2>&1
n0=$(wc -l < "$tmp/s0.jsonl")
expect 0 "verify   $((n0 + 2)) runs" -- "$Q" verify --merge "$tmp/s0.jsonl" "$tmp/w.jsonl"
# A merge of files without result lines is bad input (nothing written); one empty file among
# others is a warning; a merge exits as the batch would have (1: a feasible run failed).
: > "$tmp/empty.jsonl"
expect 2 "no result lines in $tmp/empty.jsonl" -- "$Q" verify --merge "$tmp/empty.jsonl" --out "$tmp/none.jsonl"
[ -e "$tmp/none.jsonl" ] && { echo "FAIL: a merge of nothing wrote a file"; fail=1; }
expect 0 "warning: $tmp/empty.jsonl: no result lines" -- "$Q" verify --merge "$tmp/empty.jsonl" "$tmp/s0.jsonl"
python3 - "$tmp/s0.jsonl" "$tmp/failed.jsonl" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
lines[0]["success"] = False
lines[0]["failures"] = ["target window missed at t = 8.00 s"]
assert all(isinstance(l["compute"]["cold_restarts"], int) for l in lines), "FAIL: no cold_restarts"
lines[0]["compute"]["cold_restarts"] = 2
lines[1]["compute"]["cold_restarts"] = 1
open(sys.argv[2], "w").write("".join(json.dumps(l) + "\n" for l in lines))
PY
expect 1 "success  $((n0 - 1)) / $n0 feasible" -- "$Q" verify --merge "$tmp/failed.jsonl"
expect 1 "fallbacks 0; cold restarts 3;" -- "$Q" verify --merge "$tmp/failed.jsonl"
# Limits (configurable): course size, obstacle count, grid cells, wall-clock time per command and
# per verify run; a time limit ends the command with exit 1, a message and no output file.
expect 2 "4 obstacles exceed the limit of 3" -- "$Q" check "$C/default.json" --max-obstacles 3
expect 2 "4 obstacles exceed the limit of 3" -- "$Q" --max-obstacles 3 check "$C/default.json"
expect 2 "bytes exceeds the limit of 100 bytes" -- "$Q" plan "$C/default.json" --max-course-bytes 100
expect 2 "exceeds the limit of 1000" -- "$Q" plan "$C/default.json" --max-grid-cells 1000 --out "$tmp/g.csv"
[ -e "$tmp/g.csv" ] && { echo "FAIL: output written past the grid limit"; fail=1; }
expect 2 "is a directory" -- "$Q" check "$C"
expect 1 "exceeded its time limit of 0.05 s" -- "$Q" fly "$C/default.json" --time-limit 0.05 --out "$tmp/tl"
[ -e "$tmp/tl/summary.json" ] && { echo "FAIL: a timed-out fly wrote summary.json"; fail=1; }
expect 1 "timeout" -- "$Q" verify --runs 2 --obstacles 1 --jobs 2 --run-time-limit 0.05 --out "$tmp/to.jsonl"
grep -q '"timeout: the run exceeded its limit of 0.05 s' "$tmp/to.jsonl" || { echo "FAIL: verify timeout not in results"; fail=1; }
# An infeasible course (target time far too short) ends with exit 1 and says what failed.
python3 - "$C/default.json" "$tmp/rush.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["timing"]["target_time"] = 0.6
c["timing"]["hold_time"] = 0.2
json.dump(c, open(sys.argv[2], "w"))
PY
expect 1 "FAILED" -- "$Q" fly "$tmp/rush.json" --no-report --out "$tmp/rush"
for sub in check plan solve fly generate verify report; do expect 0 "Usage" -- "$Q" $sub --help; done
# Rough edges a new user hit: words for bad values and subcommands, checks before the flight,
# no stale report beside new logs, warnings from check and generate.
expect 2 "unknown subcommand 'chek'" -- "$Q" chek "$C/default.json"
expect 2 "--max-iter: must be a number > 0, got 0" -- "$Q" solve "$C/default.json" --max-iter 0
expect 2 "--input-noise: must be a number >= 0, got -1" -- "$Q" fly "$C/default.json" --input-noise -1
expect 2 "--ekf-input-noise: must be a number >= 0, got -1" -- "$Q" fly "$C/default.json" --ekf-input-noise -1
expect 2 "--terminal-first-node: must be a number > 0, got 0" -- "$Q" verify --runs 1 --terminal-first-node 0
# NaN passes CLI11's ranges (every comparison with it is false): each numeric option rejects it,
# and a negative number where 0 means "none" or "all".
expect 2 "--perturb: must be a number in \[0, 1\], got nan" -- "$Q" fly "$C/default.json" --perturb nan --out "$tmp/bad"
expect 2 "--perturb: must be a number in \[0, 1\], got nan" -- "$Q" verify --runs 1 --perturb nan --out "$tmp/bad.jsonl"
expect 2 "--wind: must be a number in \[0, 20\], got nan" -- "$Q" fly "$C/default.json" --wind nan --out "$tmp/bad"
expect 2 "--outliers: must be a number in \[0, 1\], got nan" -- "$Q" fly "$C/default.json" --outliers nan --out "$tmp/bad"
expect 2 "--dropout: must be a number in \[0, 1\], got nan" -- "$Q" verify --runs 1 --dropout nan --out "$tmp/bad.jsonl"
expect 2 "--deadline: must be a number >= 0, got nan" -- "$Q" plan "$C/default.json" --deadline nan --out "$tmp/bad.csv"
expect 2 "--terminal-scale: must be a number in \[0.01, 1\], got 1.5" -- "$Q" fly "$C/default.json" --terminal-scale 1.5 --out "$tmp/bad"
expect 2 "--jobs: must be a number >= 0, got -2" -- "$Q" verify --runs 1 --jobs -2 --out "$tmp/bad.jsonl"
expect 2 "--time-limit: must be a number >= 0, got -5" -- "$Q" check "$C/default.json" --time-limit -5
expect 2 "--max-obstacles: must be a number >= 0, got -1" -- "$Q" check "$C/default.json" --max-obstacles -1
expect 2 "invalid value 'nan' for IPOPT option 'tol'" -- "$Q" solve "$C/default.json" --solver ipopt --ipopt tol=nan --out "$tmp/bad"
for f in "$tmp/bad" "$tmp/bad.jsonl" "$tmp/bad.csv"; do
  [ -e "$f" ] && { echo "FAIL: $f written for a rejected option"; fail=1; }
done
expect 2 "cannot write into this directory" -- "$Q" fly "$C/default.json" --out /proc/self
expect 0 "" -- "$Q" fly "$C/default.json" --out "$tmp/again"
[ -e "$tmp/again/report.html" ] || echo "note: no report assets, stale-report check skipped"
expect 0 "" -- "$Q" fly "$C/rotated.json" --no-report --out "$tmp/again"
[ -e "$tmp/again/report.html" ] && { echo "FAIL: a stale report.html stayed beside new logs"; fail=1; }
expect 0 "shorter than the fastest possible travel" -- "$Q" check "$tmp/rush.json"
# A grid too coarse for a thin wall (6 cm across, on a cell boundary): plan refuses the path
# through it (exit 1, nothing written); fly warns and flies from it (and fails: its plans cut
# the wall's tip between two nodes, README "Choices and limitations").
python3 - "$C/default.json" "$tmp/thin.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["obstacles"] = [{"type": "elliptic_cylinder", "center": [5.0, 3.0], "semi_axes": [0.03, 2.0], "top_z": -10.0}]
json.dump(c, open(sys.argv[2], "w"))
PY
expect 1 "crosses obstacles\[0\] at (" -- "$Q" plan "$tmp/thin.json" --resolution 0.5 --out "$tmp/thin.csv"
[ -e "$tmp/thin.csv" ] && { echo "FAIL: plan wrote a path through an obstacle"; fail=1; }
expect 0 "wrote" -- "$Q" plan "$tmp/thin.json" --out "$tmp/thin.csv"
# check says so before anything flies: the wall is thinner than the nodes' spacing.
expect 0 "can cut past the inflation (rho = 0.1 m) of obstacles \[0\]" -- "$Q" check "$tmp/thin.json"
expect 1 "warning: the A\* path at resolution 0.5 m crosses obstacles\[0\]" -- "$Q" fly "$tmp/thin.json" --resolution 0.5 --perturb 0.2 --no-report --out "$tmp/thin"
expect 0 "only 21 of the 40 obstacles" -- "$Q" generate --seed 3 --obstacles 40 --out "$tmp/g40.json"
# A receding horizon that ends before the terminal window opens (step 75 here) reaches the
# target too: its terminal cost pulls it along the A* guess.
expect 0 "" -- "$Q" fly "$C/default.json" --perturb 0.2 --seed 1 --horizon receding --horizon-length 30 --no-report --out "$tmp/rh30"
[ $fail -eq 0 ] && echo "cli exit codes: all passed"
exit $fail
