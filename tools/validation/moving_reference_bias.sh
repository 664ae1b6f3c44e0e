#!/usr/bin/env bash
# Per-fix direction error of the front end on a noise-free moving reference
# (docs/front-end.md "A small bias at low elevation"): scenarios/moving_reference.yaml with
# no acoustic noise (float32 recording), no RTK or GNSS error, is simulated for one seed and
# processed with the true installation (so the first pass's zero angles do not enter), and
# cos_x / cos_y of every ok fix are compared with truth.csv, binned by |u_z|.
#   bash tools/validation/moving_reference_bias.sh [BUILD_DIR] [OUT_DIR] [SEED] [PINGS]
# Defaults: build, out/moving_reference_bias, seed 1, 2000 pings. About 20 s on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/moving_reference_bias}"
seed="${3:-1}"
pings="${4:-2000}"
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "moving_reference_bias: $usbl not found (build first)" >&2; exit 1; }
mkdir -p "$out"
sed -e "s/^seed: .*/seed: $seed/" \
    -e "s/^  count: 2000/  count: $pings/" \
    -e 's/^  rms_fs: .*/  rms_fs: 0.0\n  amplitude_at_1m_fs: 0.5/' -e '/^  snr_db:/d' -e '/^  reference_range_m:/d' \
    -e 's/sample_format: pcm16/sample_format: float32/' \
    -e 's/horizontal_m: [0-9.]*, horizontal_ppm: [0-9.]*, vertical_m: [0-9.]*, vertical_ppm: [0-9.]*/horizontal_m: 0.0, horizontal_ppm: 0.0, vertical_m: 0.0, vertical_ppm: 0.0/' \
    -e 's/gnss_sigma_m: .*/gnss_sigma_m: 0.0/' \
    "$root/scenarios/moving_reference.yaml" > "$out/scenario.yaml"
"$usbl" simulate --scenario "$out/scenario.yaml" --out "$out/sim" > "$out/simulate.log" 2>&1
# The true installation in place of the simulator's zero angles (beside system.yaml: the track
# file is named relative to it).
python3 - "$out/sim/system.yaml" "$out/sim/truth.json" "$out/sim/system_true.yaml" <<'PY'
import json, re, sys
text = open(sys.argv[1]).read()
inst = json.load(open(sys.argv[2]))["installation"]
for key in ("heading_deg", "pitch_deg", "roll_deg"):
    text = re.sub(r"(\n  %s: )[-0-9.e]+" % key, r"\g<1>%r" % inst[key], text, count=1)
open(sys.argv[3], "w").write(text)
PY
"$usbl" process --config "$out/sim/system_true.yaml" --wav "$out/sim/recording.wav" --nav "$out/sim/nav.csv" \
  --out "$out/fixes.csv" > "$out/process.log" 2>&1
rm -f "$out/sim/recording.wav"
python3 - "$out/fixes.csv" "$out/sim/truth.csv" <<'PY'
import csv, math, sys
truth = {r["ping"]: r for r in csv.DictReader(open(sys.argv[2]))}
bins = [(0.0, 0.4), (0.4, 0.6), (0.6, 1.01)]
acc = {b: [] for b in bins}
for f in csv.DictReader(open(sys.argv[1])):
    if f["status"] != "ok":
        continue
    t = truth[f["ping"]]
    cx, cy = float(t["cos_x"]), float(t["cos_y"])
    uz = math.sqrt(max(0.0, 1.0 - cx * cx - cy * cy))
    for lo, hi in bins:
        if lo <= uz < hi:
            acc[(lo, hi)].append((float(f["cos_x"]) - cx, float(f["cos_y"]) - cy))
for (lo, hi), v in acc.items():
    n = len(v)
    if n < 2:
        continue
    for j, name in enumerate(("cos_x", "cos_y")):
        x = [e[j] for e in v]
        m = sum(x) / n
        sd = math.sqrt(sum((e - m) ** 2 for e in x) / (n - 1))
        print("|u_z| in [%.1f, %.1f): %4d fixes, %s error mean %+.2e (standard error %.1e), sd %.1e" % (
            lo, min(hi, 1.0), n, name, m, sd / math.sqrt(n), sd))
PY
