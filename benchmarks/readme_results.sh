#!/usr/bin/env bash
# Regenerates every benchmark table in the README (results go to ./out/,
# which is not committed; the report tables are copied into docs/results/).
# Each bench resumes if it is killed and started again.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: readme_results.sh [-h]

Regenerates every benchmark table in the README: six `nspmr bench` sweeps (the paper's
scenario 1 and triangles, the trap worlds and the office, every row of three MovingAI dev
maps, generated indoor worlds, the dynamic worlds, nspmr-m against D* Lite with the same
sensor), each into its own database in $OUT (default out/, not committed), then
`nspmr report` of each into docs/results/ (and the MovingAI and trap sweeps' length figures
into docs/movingai-lengths.png and docs/traps-lengths.png). Each sweep resumes where it
stopped if the script is killed and started again. Every length / optimum divides by the
exact optimum (any-angle over the cells on a grid map: docs/optimum.md).

environment:
  OUT                  folder of the databases and reports (default out)
  NSPMR_MOVINGAI_DIR   the MovingAI dev maps (default ../shared/maps/movingai)
  PATH                 the `nspmr` command found on it is the one that runs
  WORKERS              worker processes of each sweep (default: bench's, the cores)

options:
  -h, --help           show this help message and exit
EOF
}

case "$#:${1-}" in
  0:) ;;
  1:-h|1:--help) usage; exit 0 ;;
  *) echo "error: unrecognized arguments: $* (see 'readme_results.sh --help')" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
OUT=${OUT:-out}
M=${NSPMR_MOVINGAI_DIR:-../shared/maps/movingai}
mkdir -p "$OUT" docs/results
W=()
if [ -n "${WORKERS-}" ]; then W=(--workers "$WORKERS"); fi
ALL=nspmr,nspmr-m,bug1,bug2,tangentbug,distbug,visbug,pointbug,fuzzy,dstar-lite

# 1. the paper's scenario 1 and seeded triangles (one run each)
nspmr bench --no-progress "${W[@]}" --db "$OUT/paper.sqlite" --name paper -p "$ALL" \
  --scenario paper-1 --scenario triangles

# 1b. trap worlds and the office: the built-in ones, and 30 seeded ones nobody tuned for
nspmr bench --no-progress "${W[@]}" --db "$OUT/traps.sqlite" --name traps -p "$ALL" \
  --scenario office --scenario u-cup --scenario cup-row --scenario spiral \
  --scenario maze --scenario walled-goal --suite traps:30:1

# 2. every row of the three MovingAI dev maps
nspmr bench --no-progress "${W[@]}" --db "$OUT/movingai.sqlite" --name movingai -p "$ALL" \
  --map $M/empty-16-16.map --scen $M/empty-16-16-even-10.scen \
  --map $M/random-32-32-10.map --scen $M/random-32-32-10-random-1.scen \
  --map $M/room-32-32-4.map --scen $M/room-32-32-4-even-10.scen

# 3. generated indoor worlds (rooms, corridors, doors)
nspmr bench --no-progress "${W[@]}" --db "$OUT/indoor.sqlite" --name indoor -p "$ALL" \
  --suite indoor:20:1

# 4. the dynamic worlds: built-ins and a seeded suite of 60
nspmr bench --no-progress "${W[@]}" --db "$OUT/dynamic.sqlite" --name dynamic \
  -p "$ALL,nspmr:forget_after=5:caution=0.3" \
  --scenario crossing --scenario corridor --scenario paper-1-dynamic \
  --suite dynamic:60:1

# 5. the same sensor: nspmr-m against D* Lite with NSPMR's 8 rays as well as its own 72
nspmr bench --no-progress "${W[@]}" --db "$OUT/same-sensor.sqlite" --name same-sensor \
  -p nspmr-m,dstar-lite,dstar-lite:rays=8 \
  --map $M/room-32-32-4.map --scen $M/room-32-32-4-even-10.scen --suite indoor:20:1

for db in paper traps movingai indoor dynamic same-sensor; do
  nspmr report "$OUT/$db.sqlite" --out "$OUT/$db-report" > /dev/null
  cp "$OUT/$db-report/report.md" "docs/results/$db.md"
  nspmr report "$OUT/$db.sqlite" --pivot > "docs/results/$db-pivot.md"
done
cp "$OUT/movingai-report/lengths.png" docs/movingai-lengths.png
cp "$OUT/traps-report/lengths.png" docs/traps-lengths.png
