#!/usr/bin/env bash
# The Leitner reddot3d rows taken at rest and taken while the head moved (docs/benchmarks.md,
# "Rows taken at rest and rows taken while the head moved").
#
#   leitner_rest_split.sh split DATA.csv OOF.csv
#       OOF.csv from `icv-learn-loc compare --cv K --predictions OOF.csv` on DATA.csv: the mean
#       absolute error of every method, x / y / z, over all rows, the rows at rest, the moving rows,
#       and by the vergence encoder's distance from 0.
#   leitner_rest_split.sh lag DATA.csv ALPHA OUT.csv
#       The diagnostic of the lag: every moving row whose previous row has the same target and is
#       less than 8 degrees away gets the joints q - ALPHA * (q - q_previous).
#
# At rest: neck pitch, eye tilt and version each within 0.05 degrees of a multiple of 10 (the grid
# the collection program drove the head through).
set -euo pipefail

usage() {
  echo "usage: $0 split DATA.csv OOF.csv | lag DATA.csv ALPHA OUT.csv" >&2
  exit 2
}
[ $# -ge 3 ] || usage
mode=$1 data=$2
[ -r "$data" ] || { echo "$0: $data: cannot read" >&2; exit 2; }

# The awk functions both modes share: column lookup by name, and the at-rest rule.
common='
function col(name,   i) { for (i = 1; i <= nh; ++i) if (h[i] == name) return i
  print "leitner_rest_split: no column " name > "/dev/stderr"; exit 2 }
function abs(v) { return v < 0 ? -v : v }
function on_grid(v) { return abs(v - 10 * int(v / 10 + (v < 0 ? -0.5 : 0.5))) < 0.05 }
function at_rest(f) { return on_grid(f[col("head0_neck_pitch_deg")]) && on_grid(f[col("head3_eyes_tilt_deg")]) &&
  on_grid(f[col("head4_eyes_version_deg")]) }
'

case $mode in
split)
  oof=$3
  [ -r "$oof" ] || { echo "$0: $oof: cannot read" >&2; exit 2; }
  awk -F, "$common"'
    FNR == 1 && NR == 1 { nh = split($0, h, ","); next }          # DATA header
    FNR == 1 { no = split($0, o, ","); next }                     # OOF header
    NR == FNR { split($0, f, ","); rows++
      rest[rows] = at_rest(f); v = abs(f[col("head5_eyes_vergence_deg")])
      bucket[rows] = v < 0.003 ? "|vergence| < 0.003" : (v <= 0.006 ? "0.003-0.006" : "> 0.006")
      for (a = 0; a < 3; ++a) truth[rows, a] = f[col("katana_" substr("xyz", a + 1, 1) "_mm")]
      next }
    { split($0, p, ","); r = p[1] + 1
      sets[1] = "all"; sets[2] = rest[r] ? "at rest" : "moving"; sets[3] = bucket[r]
      for (c = 4; c <= no; c += 3) {
        m = substr(o[c], 1, index(o[c], ".") - 1); methods[m] = 1
        if (p[c] == "nan" || p[c] == "-nan") continue
        for (s = 1; s <= 3; ++s) { k = m SUBSEP sets[s]; n[k]++; names[sets[s]] = 1
          for (a = 0; a < 3; ++a) sum[k, a] += abs(p[c + a] - truth[r, a]) } } }
    END {
      for (m in methods) for (s in names) { k = m SUBSEP s
        if (n[k]) printf "%-12s %-20s %4d rows  x / y / z %.1f / %.1f / %.1f mm\n", m, s, n[k],
          sum[k, 0] / n[k], sum[k, 1] / n[k], sum[k, 2] / n[k] } }
  ' "$data" "$oof" | sort
  ;;
lag)
  [ $# -eq 4 ] || usage
  alpha=$3 out=$4
  tmp=$(mktemp "$out.XXXXXX")
  trap 'rm -f "$tmp"' EXIT
  awk -F, -v OFS=, -v alpha="$alpha" "$common"'
    NR == 1 { nh = split($0, h, ","); print; next }
    { n = split($0, f, ",")
      if (NR > 2 && !at_rest(f) && f[col("derived_katana_point_id")] == prev[col("derived_katana_point_id")]) {
        step = 0
        split("head0_neck_pitch_deg head3_eyes_tilt_deg head4_eyes_version_deg", moved, " ")
        for (j in moved) { d = abs(f[col(moved[j])] - prev[col(moved[j])]); if (d > step) step = d }
        if (step < 8) {
          split("head0_neck_pitch_deg head3_eyes_tilt_deg head4_eyes_version_deg head5_eyes_vergence_deg " \
                "torso0_yaw_deg torso1_roll_deg torso2_pitch_deg", joints, " ")
          for (j in joints) { c = col(joints[j]); q[c] = f[c] - alpha * (f[c] - prev[c]) }
        } }
      for (i = 1; i <= n; ++i) prev[i] = f[i]
      for (c in q) f[c] = sprintf("%.9g", q[c]); delete q
      line = f[1]; for (i = 2; i <= n; ++i) line = line OFS f[i]; print line }
  ' "$data" >"$tmp"
  mv "$tmp" "$out"
  trap - EXIT
  ;;
*) usage ;;
esac
