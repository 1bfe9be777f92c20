#!/bin/sh
# Checks that `vkrot rotate` streams: generates a ~2 GiB binary PLY in /tmp (80 M points with
# normals and colours), rotates it file to file under /usr/bin/time -v, prints the wall time and
# peak RSS, and fails if the peak RSS reaches 256 MiB. Not a CI test (it takes a while and needs
# 4 GiB of free space in /tmp).
#
#   scripts/check-bounded-memory.sh [BUILD_DIR] [--backend cpu|vulkan]
set -eu
build=${1:-build}
shift || true
backend=${*:---backend cpu}
dir=$(mktemp -d /tmp/vkrot-memcheck-XXXXXX)
trap 'rm -rf "$dir"' EXIT INT TERM
points=80000000
here=$(dirname "$0")
echo "generating $points points in $dir/in.ply ..."
python3 "$here/make-big-ply.py" "$dir/in.ply" "$points"
ls -l "$dir/in.ply"
/usr/bin/time -v "$build/vkrot" rotate --axis-angle-deg 0,0,1,30 $backend "$dir/in.ply" \
  -o "$dir/out.ply" 2> "$dir/time.txt" || { cat "$dir/time.txt"; exit 1; }
cmp -n 100 "$dir/in.ply" "$dir/out.ply" >/dev/null 2>&1 || true
insize=$(stat -c %s "$dir/in.ply")
outsize=$(stat -c %s "$dir/out.ply")
[ "$insize" = "$outsize" ] || { echo "FAIL: output is $outsize bytes, input $insize"; exit 1; }
wall=$(grep 'Elapsed (wall clock)' "$dir/time.txt" | sed 's/.*: //')
rss=$(grep 'Maximum resident set size' "$dir/time.txt" | sed 's/.*: //')
echo "vkrot rotate $backend: $insize bytes, wall $wall, max RSS $rss KiB ($((rss / 1024)) MiB)"
if [ "$rss" -ge $((256 * 1024)) ]; then
  echo "FAIL: peak RSS is not below 256 MiB"
  exit 1
fi
echo "ok: peak RSS below 256 MiB"
