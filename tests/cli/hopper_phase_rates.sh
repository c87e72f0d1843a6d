#!/usr/bin/env bash
# scripts/hopper-phase-rates on progress lines whose wall times are known: replica 1 settles with
# 1000 steps done after 1 s (1000 steps/s since the start) and 3000 after 2 s (1500 steps/s), so
# its settle phase ran 2000 steps in 1 s; at N = 100 that is 2e5 particle-steps/s. Its static phase
# has a single line (too short to time); replica 2's flow (dt 1e-6) 4000 steps in 2 s.
# A log without progress lines, a missing log and a bad --dt are refused with a reason.
# Usage: hopper_phase_rates.sh SCRIPT
set -euo pipefail
script=$1
py=/usr/bin/python3; [ -x "$py" ] || py=python3
log=$(printf '%s' \
  $'\r[replica 1/2] settle         t = 0.0010 s  N = 100  1000 steps/s  ETA 9s   ' \
  $'\r[replica 1/2] settle         t = 0.0030 s  N = 100  1500 steps/s  ETA 8s   ' \
  $'\r[replica 1/2] static_collect t = 0.0040 s  N = 90  1500 steps/s  ETA 7s   ' \
  $'\nwarning: something\n' \
  $'\r[replica 2/2] flow_collect   t = 0.0020 s  N = 80  2000 steps/s  ETA 2s   ' \
  $'\r[replica 2/2] flow_collect   t = 0.0060 s  N = 60  2000 steps/s  ETA 1s   ')
out=$(printf '%s' "$log" | "$py" "$script" -)
echo "$out"
grep -Eq '^replica 1 settle +: +2000 steps/s +2\.000e\+05 particle-steps/s +over +1\.0 s wall \(N 100 -> 100\)$' <<< "$out"
grep -Eq '^replica 1 static_collect: too short to time \(1 progress line\)$' <<< "$out"
grep -Eq '^replica 2 flow_collect +: +2000 steps/s +1\.400e\+05 particle-steps/s +over +2\.0 s wall \(N 80 -> 60\)$' <<< "$out"
[ "$(wc -l <<< "$out")" -eq 3 ]
if msg=$(printf 'no progress here\n' | "$py" "$script" - 2>&1); then echo "accepted a log without progress lines"; exit 1; fi
grep -q "no hopper progress lines" <<< "$msg"
if msg=$(printf '%s' "$log" | "$py" "$script" - --dt 0 2>&1); then echo "accepted --dt 0"; exit 1; fi
grep -q -- "--dt: 0.0 is not a positive time step" <<< "$msg"
if msg=$("$py" "$script" /nonexistent/run.log 2>&1); then echo "accepted a missing log"; exit 1; fi
grep -q "/nonexistent/run.log: cannot read it" <<< "$msg"
echo "hopper-phase-rates: as expected"
