#!/usr/bin/env bash
# End-to-end: `kdem sweep` on the tiny hopper runs and analyses each case in its own folder, runs a
# case that repeats another's config once, tabulates the constants (sweep.csv, sweep.json, sweep.md)
# with the Beverloo fit over three orifice widths, reuses complete cases when run again, and a case
# equals an ordinary `kdem run` of its config.toml; another [analysis] range reuses the runs and
# analyses them anew, another base config is refused. A --with moves with the --vary before it; a
# malformed --vary, or a --with without its --vary or with another count of values, is refused with exit 2.
# With --jobs 2 the cases run side by side as child processes: the same results, a failing case
# recorded, SIGTERM stops the children at a checkpoint (exit 130) and the same command resumes them.
# Usage: hopper_sweep.sh KDEM CONFIG WORKDIR
set -euo pipefail
kdem=$1 config=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
py=/usr/bin/python3; [ -x "$py" ] || py=python3

set +e
"$kdem" sweep "$config" --vary hopper.orifice_width=0.6,x --out "$work/bad" 2> "$work/bad.err"
rc=$?
set -e
[ "$rc" = 2 ] || { echo "malformed --vary: exit $rc, expected 2"; exit 1; }
grep -q "hopper.orifice_width=0.6,x" "$work/bad.err" || { echo "the message does not quote the argument"; cat "$work/bad.err"; exit 1; }
# A --with belongs to the --vary before it: one before any --vary, or with another count of values
# than its --vary, is refused before anything runs.
for bad in "--with run.seed=7 --vary hopper.wall_mu=0.5" "--vary hopper.orifice_width=0.7,0.8 --with run.seed=7"; do
  set +e
  # shellcheck disable=SC2086
  "$kdem" sweep "$config" $bad --out "$work/bad" 2> "$work/bad.err"
  rc=$?
  set -e
  [ "$rc" = 2 ] && grep -q -- "--with 'run.seed=7'" "$work/bad.err" || { echo "$bad: exit $rc"; cat "$work/bad.err"; exit 1; }
done
[ ! -e "$work/bad/cases" ] || { echo "a refused sweep made case folders"; exit 1; }

# The --with attaches to the second --vary (one value; with the first's three it would be refused),
# and leaves it the base config, so it shares the base case's folder.
sweep=("$kdem" sweep "$config" --vary hopper.orifice_width=0.6,0.7,0.8 --vary hopper.wall_mu=0.5 --with run.seed=7
       --out "$work/s" --no-report --quiet --threads 2)
"${sweep[@]}"
base_case="$work/s/cases/hopper.orifice_width=0.8"
before=$(stat -c %Y "$base_case/config.resolved.toml")  # written when a study starts
sleep 1
"${sweep[@]}" > "$work/again.log"  # everything complete: nothing runs again
[ "$(stat -c %Y "$base_case/config.resolved.toml")" = "$before" ] || { echo "a complete case was run again"; exit 1; }
"$kdem" run "$work/s/cases/hopper.orifice_width=0.7/config.toml" --out "$work/alone" --quiet --threads 2
# Another base config into the same folders is refused before anything runs.
sed 's/^seed = 7/seed = 8/' "$config" > "$work/other.toml"
set +e
"$kdem" sweep "$work/other.toml" --vary hopper.orifice_width=0.7 --out "$work/s" --quiet 2> "$work/other.err"
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "another configuration" "$work/other.err" || { echo "a changed base config: exit $rc"; cat "$work/other.err"; exit 1; }
# The figures (kdem sweep makes them unless --no-report).
"$py" "$(dirname "$config")/../../scripts/sweep-report" "$work/s/sweep.json" "$work/figures" > /dev/null
for f in beverloo.png sweep_hopper_orifice_width.png sweep_hopper_wall_mu.png; do
  [ -s "$work/figures/$f" ] || { echo "sweep-report did not write $f"; exit 1; }
done

"$py" - "$work" <<'PY'
import csv, json, math, os, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(w, "s", "sweep.csv"))))
assert [(r["parameter"], float(r["value"])) for r in rows] == [
    ("hopper.orifice_width", 0.6), ("hopper.orifice_width", 0.7), ("hopper.orifice_width", 0.8),
    ("hopper.wall_mu", 0.5)], rows
assert all(r["status"] == "complete" for r in rows), [r["status"] for r in rows]
assert [r["with"] for r in rows] == ["", "", "", "run.seed=7"], [r["with"] for r in rows]
# wall_mu = 0.5 is the base config, as orifice_width = 0.8 is: one run, one folder.
assert rows[3]["case_dir"] == rows[2]["case_dir"] and rows[3]["m_dot"] == rows[2]["m_dot"], rows
assert sorted(os.listdir(os.path.join(w, "s", "cases"))) == [
    "hopper.orifice_width=0.6", "hopper.orifice_width=0.7", "hopper.orifice_width=0.8"]
for r in rows:
    assert int(r["replicas"]) == 2 and float(r["m_dot"]) > 0 and float(r["m_dot_se"]) > 0, r
# The flow rate grows with the orifice.
m = [float(r["m_dot"]) for r in rows[:3]]
assert m[0] < m[1] < m[2], m
# A case is an ordinary run of its config.toml.
alone = json.load(open(os.path.join(w, "alone", "summary.json")))
case = json.load(open(os.path.join(rows[1]["case_dir"], "summary.json")))
assert alone["m_dot_dimless"] == case["m_dot_dimless"], (alone["m_dot_dimless"], case["m_dot_dimless"])
s = json.load(open(os.path.join(w, "s", "sweep.json")))
assert s["complete"] is True and len(s["cases"]) == 4, s
assert s["cases"][3]["with"] == {"run.seed": 7} and s["cases"][0]["with"] == {}, s["cases"]
b = s["beverloo_plain"]
assert b["points"] == 3 and b["C"] is not None and b["C"] > 0 and b["k"] is not None, b
# The plain fit's line goes through the three points within their errors: D in d_p, m dimensionless.
for r in rows[:3]:
    D, mm, se = float(r["D"]), float(r["m_dot"]), float(r["m_dot_se"])
    pred = b["C"] * (D - b["k"]) ** 1.5
    assert abs(pred - mm) < 5 * se + 1e-9, (D, mm, se, pred)
md = open(os.path.join(w, "s", "sweep.md")).read()
assert "Beverloo fit" in md and "| hopper.wall_mu | 0.5 | run.seed=7 | complete |" in md, md
print("kdem sweep: cases, shared folder, reuse, tables and the Beverloo fit ok")
PY
# Another [analysis] range only: the runs are reused and analysed anew with it.
sed 's/^bulk_hi = 4.0/bulk_hi = 2.5/' "$config" > "$work/rebulk.toml"
"$kdem" sweep "$work/rebulk.toml" --vary hopper.orifice_width=0.8 --out "$work/s" --no-report --quiet > /dev/null
[ "$(stat -c %Y "$base_case/config.resolved.toml")" = "$before" ] || { echo "a new bulk range ran the case again"; exit 1; }
grep -q '"bulk_hi": 2.5' "$base_case/summary.json" || { echo "the case was not analysed with the new range"; exit 1; }
echo "kdem sweep: another bulk range reuses the runs and analyses them anew: ok"

# Side by side (--jobs 2, one thread each): a run interrupted with SIGTERM exits 130 and leaves the
# cases resumable; the same command finishes them with the sequential sweep's results, and a case
# whose settle cannot finish in time is recorded as failed with its message (exit 1). A case whose
# shaping estimate is too low completes with its replicas' warnings in the tables.
jobs=("$kdem" sweep "$config" --vary hopper.orifice_width=0.6,0.7 --vary protocol.settle_max_time=0.05
      --vary protocol.m_s_dimless=5 --out "$work/j" --no-report --jobs 2 --threads 1)
"${jobs[@]}" 2> "$work/j.err" &
parent=$!
n=0
for _ in $(seq 600); do  # until a case has checkpointed a replica
  n=$( (ls "$work"/j/cases/*/.hopper.checkpoint.h5 "$work"/j/cases/*/.hopper.state.h5 2> /dev/null || true) | wc -l)
  [ "$n" -ge 1 ] && break
  sleep 0.1
done
[ "$n" -ge 1 ] || { echo "--jobs 2: no case checkpointed a replica within 60 s"; cat "$work/j.err"; exit 1; }
kill -TERM "$parent"
set +e
wait "$parent"
rc=$?
set -e
[ "$rc" = 130 ] || { echo "--jobs 2 after SIGTERM: exit $rc, expected 130"; cat "$work/j.err"; exit 1; }
pgrep -f "$work/j/cases" > /dev/null && { echo "a case's process outlived the sweep"; exit 1; }
set +e
"${jobs[@]}" 2> "$work/j2.err"
rc=$?
set -e
[ "$rc" = 1 ] || { echo "--jobs 2 resumed: exit $rc, expected 1 (one case fails)"; cat "$work/j2.err"; exit 1; }
# A case went on from its checkpoint rather than from the start (its run.log says so).
grep -l "resuming: [12] of 2 replicas complete" "$work"/j/cases/*/run.log > /dev/null ||
  { echo "--jobs 2: no case resumed from a finished replica"; tail -n 3 "$work"/j/cases/*/run.log; exit 1; }
"$py" - "$work" <<'PY'
import csv, json, os, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(w, "j", "sweep.csv"))))
assert [r["status"] for r in rows[:2]] == ["complete", "complete"], [r["status"] for r in rows]
for r in rows[:2]:  # bitwise the sequential sweep's, though interrupted and resumed at one thread
    seq = json.load(open(os.path.join(w, "s", "cases", "hopper.orifice_width=" + r["value"], "summary.json")))
    assert int(r["replicas"]) == 2, r
    got = [float(r[k]) for k in ("m_dot", "m_dot_se", "m_s", "tau")]
    want = [seq[k] for k in ("m_dot_dimless", "m_dot_dimless_se", "m_s_fit_dimless", "tau_fit_dimless")]
    assert got == want, (r["value"], got, want)
assert rows[2]["status"].startswith("failed: ") and "settle" in rows[2]["status"], rows[2]
assert [int(r["warnings"]) for r in rows] == [0, 0, 0, 2], [r["warnings"] for r in rows]
s = json.load(open(os.path.join(w, "j", "sweep.json")))
assert all("too low" in x for x in s["cases"][3]["warnings"]) and s["cases"][0]["warnings"] == [], s["cases"][3]
md = open(os.path.join(w, "j", "sweep.md")).read()
assert "Warnings of the runs" in md and "- protocol.m_s_dimless=5:" in md, md
print("kdem sweep --jobs 2: interrupted, resumed, the sequential results, a failed case and warnings recorded: ok")
PY
