#!/usr/bin/env bash
# End-to-end: `kdem run` on a tiny hopper writes hopper.h5 (complete), hopper.xmf and summary.json
# with the documented keys, bitwise the same with 1 and 2 threads; Ctrl-C (SIGINT) ends a run with exit 130,
# an output marked incomplete and a checkpoint; --resume after SIGINT, after SIGKILL between replicas and
# after SIGKILLs at random moments inside replicas gives bitwise the uninterrupted study; with the
# full-list kernel two skins (rebuild intervals) give bitwise the same study.
# Usage: hopper_run.sh KDEM CONFIG WORKDIR
set -euo pipefail
kdem=$1 config=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
py=/usr/bin/python3; [ -x "$py" ] || py=python3

full_start=$(date +%s%N)
"$kdem" run "$config" --out "$work/full" --quiet --threads 2
full_ms=$(( ($(date +%s%N) - full_start) / 1000000 ))
"$kdem" run "$config" --out "$work/one_thread" --quiet --threads 1
for f in hopper.h5 hopper.xmf summary.json config.resolved.toml; do
  [ -s "$work/full/$f" ] || { echo "missing $work/full/$f"; exit 1; }
done
"$py" - "$work/full" <<'PY'
import json, sys, os
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
keys = ["n_particles_collect", "replicas", "m_dot_dimless", "m_dot_dimless_se", "m_dot_per_thickness_dimless",
        "m_s_fit_dimless", "tau_fit_dimless", "wall_seconds", "particle_steps_per_second"]
missing = [k for k in keys if k not in s]
assert not missing, f"summary.json lacks {missing}"
assert s["complete"] is True and s["replicas"] == 2, s
assert s["m_dot_dimless"] > 0 and s["m_dot_dimless_se"] > 0, s
assert abs(s["m_dot_per_thickness_dimless"] - s["m_dot_dimless"] / 3.0) < 1e-6 * s["m_dot_dimless"], s
try:
    import h5py
except ImportError:
    print("h5py not available: HDF5 content not checked"); sys.exit(0)
with h5py.File(os.path.join(d, "hopper.h5"), "r") as f:
    assert f.attrs["complete"] == 1
    assert "git_hash" in f.attrs and "kokkos_version" in f.attrs and "threads" in f.attrs
    assert b"[hopper]" in f["config"][()] or "[hopper]" in str(f["config"][()])
    for k in range(2):
        g = f[f"replicas/replica_{k:03d}"]
        assert g.attrs["complete"] == 1
        mf = g["mass_flow"]
        assert len(mf["t_f_s"]) == len(mf["discharged_g"]) > 10
        names = [n.decode() if isinstance(n, bytes) else n for n in g["phases/name"][()]]
        assert names == ["fill", "settle", "shape", "static_collect", "startup", "reshape", "flow_collect", "close"], names
    snaps = f["snapshots/replica_000"]
    assert len(snaps) == 6, list(snaps)
    for name, s in snaps.items():
        assert s["position"].shape[1] == 3 and s["position"].shape[0] == s["radius"].shape[0]
# Bitwise the same discharge series and final particle states with 1 and 2 threads.
import numpy as np
with h5py.File(os.path.join(d, "hopper.h5"), "r") as a, h5py.File(os.path.join(d, "..", "one_thread", "hopper.h5"), "r") as b:
    for k in range(2):
        p = f"replicas/replica_{k:03d}/mass_flow/discharged_g"
        assert np.array_equal(a[p][()], b[p][()]), f"{p} differs between 1 and 2 threads"
        last = sorted(a[f"snapshots/replica_{k:03d}"])[-1]
        q = f"snapshots/replica_{k:03d}/{last}/position"
        assert np.array_equal(a[q][()], b[q][()]), f"{q} differs between 1 and 2 threads"
xmf = open(os.path.join(d, "hopper.xmf")).read()
assert xmf.count("Polyvertex") == 12 and "hopper.h5:/snapshots/replica_001/" in xmf
print("hopper output ok")
PY

# Rebuild interval: with the full-list kernel (rows summed in partner-id order) nothing depends on
# when the neighbour list is rebuilt, so two skins (rebuilds about 4x apart) give bitwise the same study.
for skin in 0.01 0.04; do
  cp "$config" "$work/skin$skin.toml"
  printf '\n[neighbor]\npair_kernel = "full_list"\nskin = %s\n' "$skin" >> "$work/skin$skin.toml"
  "$kdem" run "$work/skin$skin.toml" --out "$work/skin$skin" --quiet --threads 2
done
"$py" - "$work" <<'PY'
import json, sys, os
w = sys.argv[1]
a = json.load(open(os.path.join(w, "skin0.01", "summary.json")))
b = json.load(open(os.path.join(w, "skin0.04", "summary.json")))
for ra, rb in zip(a["per_replica"], b["per_replica"]):
    assert ra["m_dot_gps"] == rb["m_dot_gps"] and ra["n_particles_collect"] == rb["n_particles_collect"], (ra, rb)
try:
    import h5py, numpy as np
except ImportError:
    sys.exit(0)
with h5py.File(os.path.join(w, "skin0.01", "hopper.h5"), "r") as fa, h5py.File(os.path.join(w, "skin0.04", "hopper.h5"), "r") as fb:
    for k in range(2):
        for d in ["mass_flow/discharged_g", "fields/static/sums", "fields/flowing/sums", "phases/mass_end_g"]:
            p = f"replicas/replica_{k:03d}/{d}"
            assert np.array_equal(fa[p][()], fb[p][()]), f"{p} depends on the skin"
        assert fa[f"replicas/replica_{k:03d}"].attrs["steps"] == fb[f"replicas/replica_{k:03d}"].attrs["steps"]
print("full-list kernel, skin 0.01 and 0.04: bitwise the same study")
PY

# kdem analyze: fields, fits and theory into the file and summary.json, and the report.
"$kdem" analyze "$work/full/hopper.h5"
"$py" - "$work/full" <<'PY'
import json, sys, os
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
for k in ["a", "F", "mu_e", "K", "alpha", "mu_e_static", "K_static", "alpha_static"]:
    assert k in s and k + "_se" in s, f"summary.json lacks {k}"
for k in ["a", "K", "mu_e"]:
    assert s[k] is not None, f"{k} was not fitted: {s[k]}"
assert s["m_dot_dimless"] > 0 and s["complete"] is True
for f in ["report.md", "centreline.png", "angular.png", "stress_ratios.png", "friction_inertial.png",
          "mass_flow.png", "velocity_fit.png"]:
    assert os.path.getsize(os.path.join(d, "report", f)) > 0, f
try:
    import h5py
    with h5py.File(os.path.join(d, "hopper.h5"), "r") as h:
        assert h["analysis"].attrs["complete"] == 1
        assert h["analysis/flowing/phi"].shape == (len(h["analysis/r"]), len(h["analysis/theta_r"]))
except ImportError:
    pass
print("analysis ok")
PY
# Bad input to analyze is exit 2 with a message naming the file.
set +e
"$kdem" analyze "$work/does-not-exist.h5" 2>"$work/analyze_err.txt"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "does-not-exist.h5" "$work/analyze_err.txt" || { echo "analyze on a missing file: rc $rc"; exit 1; }
# A run whose stored [analysis] range the reader now refuses (above the flowing bed, as older kdem
# let through) is refused by analyze, naming the key, and analysed with a --bulk range it accepts.
if "$py" -c "import h5py" 2>/dev/null; then
  mkdir -p "$work/old_range" && cp "$work/full/hopper.h5" "$work/full/summary.json" "$work/old_range/"
  "$py" - "$work/old_range/hopper.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    text = f["config"][()].decode()
    assert "bulk_hi = 4.0" in text, text
    del f["config"]
    f["config"] = text.replace("bulk_hi = 4.0", "bulk_hi = 9.0")
PY
  set +e
  "$kdem" analyze "$work/old_range/hopper.h5" --no-report 2>"$work/old_range_err.txt"; rc=$?
  set -e
  [ "$rc" -eq 2 ] && grep -q "bulk_hi" "$work/old_range_err.txt" || { echo "analyze of a refused range: rc $rc"; cat "$work/old_range_err.txt"; exit 1; }
  "$kdem" analyze "$work/old_range/hopper.h5" --no-report --bulk 0.5 2.5 > /dev/null
  grep -q '"bulk_hi": 2.5' "$work/old_range/summary.json" || { echo "--bulk was not used"; exit 1; }
fi

# Interrupted: SIGINT halfway through (by the uninterrupted run's time, at least 0.3 s: a fixed 1.5 s
# came after the end once the study took 1.1 s); the run must end by itself with 130 and a valid,
# incomplete output.
interrupt_at=$(awk -v ms="$full_ms" 'BEGIN { t = ms / 2000.0; if (t < 0.3) t = 0.3; printf "%.2f", t }')
set +e
timeout --preserve-status -s INT -k 60 "$interrupt_at" "$kdem" run "$config" --out "$work/interrupted" --quiet
rc=$?
set -e
[ "$rc" -eq 130 ] || { echo "interrupted run exited $rc, expected 130"; exit 1; }
"$py" - "$work/interrupted" <<'PY'
import json, sys, os
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
assert s["complete"] is False and s["interrupted"] is True, s
try:
    import h5py
except ImportError:
    sys.exit(0)
with h5py.File(os.path.join(d, "hopper.h5"), "r") as f:
    assert f.attrs["complete"] == 0 and f.attrs["interrupted"] == 1
    # Which replica the signal lands in depends on the machine's speed (a faster build finished
    # replica 0 within 1.5 s): the replicas marked complete come first, and the one in
    # progress is marked incomplete.
    flags = [int(f["replicas"][k].attrs["complete"]) for k in sorted(f["replicas"])]
    assert 0 in flags and flags == sorted(flags, reverse=True), flags
print("interrupted output ok")
PY
# The interrupt left a checkpoint of the replica in progress: --resume finishes the study, bitwise
# the uninterrupted one (compared below with the other resumed runs).
[ -s "$work/interrupted/.hopper.state.h5" ] || { echo "SIGINT left no replica state to resume"; exit 1; }
"$kdem" run "$config" --out "$work/interrupted" --quiet --threads 2 --resume
# Nothing to resume from in an empty directory: a clear bad-input error.
mkdir -p "$work/empty"
set +e
"$kdem" run "$config" --out "$work/empty" --quiet --resume 2>"$work/resume_err.txt"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "no checkpoint" "$work/resume_err.txt" || { echo "resume without checkpoint: rc $rc"; exit 1; }

# SIGKILL once the first replica is checkpointed, then --resume: bitwise the uninterrupted study.
"$kdem" run "$config" --out "$work/killed" --quiet --threads 2 &
pid=$!
for i in $(seq 1 600); do
  [ -e "$work/killed/.hopper.checkpoint.h5" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
"$kdem" run "$config" --out "$work/killed" --quiet --threads 2 --resume

# SIGKILL at random moments inside replicas: each restart resumes from the last state (or starts
# afresh if none was written yet); the study that finally completes is bitwise the uninterrupted
# one. Times scale with this machine's speed: T is the uninterrupted study's wall time, states are
# written every T/25 and each run is killed after 10-30 % of T, so all four kills land in the study.
wall_ms=$("$py" -c "import json,sys; print(int(1000 * json.load(open(sys.argv[1]))['wall_seconds']))" "$work/full/summary.json")
often="$work/often.toml"
cp "$config" "$often"
printf '\n[output]\ncheckpoint_interval = %s\n' "$("$py" -c "print(max(0.02, $wall_ms / 25000.0))")" >> "$often"
RANDOM=${KDEM_KILL_SEED:-2026}
kills=0
for attempt in 1 2 3 4; do
  resume=()
  [ -e "$work/random/.hopper.checkpoint.h5" ] || [ -e "$work/random/.hopper.state.h5" ] && resume=(--resume)
  "$kdem" run "$often" --out "$work/random" --quiet --threads 2 "${resume[@]}" &
  pid=$!
  delay=$(( wall_ms * (100 + RANDOM % 200) / 1000 ))
  sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); echo "SIGKILL after ${delay} ms (run ${attempt}${resume:+, resumed}; T = ${wall_ms} ms)"; fi
  wait "$pid" 2>/dev/null || true
done
[ "$kills" -ge 3 ] || { echo "only $kills of 4 runs were killed before finishing: the test did not interrupt"; exit 1; }
resume=()
[ -e "$work/random/.hopper.checkpoint.h5" ] || [ -e "$work/random/.hopper.state.h5" ] && resume=(--resume)
"$kdem" run "$often" --out "$work/random" --quiet --threads 2 "${resume[@]}"

"$py" - "$work" <<'PY'
import json, sys, os
w = sys.argv[1]
a = json.load(open(os.path.join(w, "full", "summary.json")))
for run in ["killed", "interrupted", "random"]:
    b = json.load(open(os.path.join(w, run, "summary.json")))
    assert b["complete"] is True and b["replicas"] == 2, (run, b)
    for ra, rb in zip(a["per_replica"], b["per_replica"]):
        for k in ["m_dot_gps", "m_dot_gps_se", "m_s_fit_gps", "tau_fit_s", "n_particles_collect", "settle_time_s"]:
            assert ra[k] == rb[k], (run, k, ra[k], rb[k])
    assert a["m_dot_dimless"] == b["m_dot_dimless"] and a["m_dot_dimless_se"] == b["m_dot_dimless_se"], run
    xmf = open(os.path.join(w, run, "hopper.xmf")).read()
    assert xmf.count("Polyvertex") == 12, (run, xmf.count("Polyvertex"))
try:
    import h5py, numpy as np
except ImportError:
    sys.exit(0)
with h5py.File(os.path.join(w, "full", "hopper.h5"), "r") as fa:
    for run in ["killed", "interrupted", "random"]:
        with h5py.File(os.path.join(w, run, "hopper.h5"), "r") as fb:
            assert fb.attrs["complete"] == 1, run
            for k in range(2):
                g = f"replicas/replica_{k:03d}"
                for d in ["mass_flow/t_f_s", "mass_flow/discharged_g", "fields/flowing/sums", "fields/static/sums",
                          "phases/t_end_s", "phases/particles_end", "phases/mass_end_g"]:
                    assert np.array_equal(fa[f"{g}/{d}"][()], fb[f"{g}/{d}"][()]), f"{run}: {g}/{d} differs after resume"
                sa, sb = fa[f"snapshots/replica_{k:03d}"], fb[f"snapshots/replica_{k:03d}"]
                assert sorted(sa) == sorted(sb), (run, sorted(sa), sorted(sb))
                for name in sa:
                    for q in ["position", "velocity", "angular_velocity", "id"]:
                        assert np.array_equal(sa[name][q][()], sb[name][q][()]), f"{run}: snapshot {name}/{q} differs"
print("resume after SIGINT, after SIGKILL between replicas and after random SIGKILLs inside replicas: bitwise ok")
PY
