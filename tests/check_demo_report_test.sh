#!/usr/bin/env bash
# The demo's gate fails on a report that lacks a scene or a figure, or misses any of its bars, and
# passes on one that has every scene with good figures.
set -u
check=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# A scene's lines: label - best baseline, label - oracle, agreement with the oracle.
scene() {
  printf '## %s\n\n| table |\n\nheld-out label - best held-out baseline: %s USM\n' "$1" "$2"
  printf 'held-out label - oracle: %s USM\nlabel agrees with the oracle on %s %% of frame x class decisions\n\n' "$3" "$4"
}
good() {  # every scene passing, with the given scene's lines replaced
  local s
  for s in inversion static-dominant late-mover late-mover-near two-class; do
    if [ "$s" = "$1" ]; then scene "$s" "$2" "$3" "$4"
    else case $s in late-mover-near|two-class) scene "$s" +0.1000 +0.0100 80.0 ;; *) scene "$s" +0.0000 -0.0010 95.0 ;; esac
    fi
  done
}
good none > "$dir/good.md"
# A mask beats the oracle: agreement is not required.
good inversion +0.1100 +0.0090 60.0 > "$dir/beats-oracle.md"
# inversion: near the oracle, agreement is not asked (the SLAM gains from masking more).
good inversion +0.0100 -0.0020 85.0 > "$dir/inversion-near-oracle.md"
good none | awk '/^## static-dominant/{skip=1} /^## late-mover/{skip=0} !skip' > "$dir/missing.md"
good two-class +0.0150 +0.0000 95.0 > "$dir/small-gain.md"
good inversion -0.0200 -0.0100 95.0 > "$dir/worse.md"
good inversion +0.0500 -0.0400 95.0 > "$dir/far-from-oracle.md"
good late-mover-near +0.1000 -0.0010 85.0 > "$dir/low-agreement.md"
good none | sed '/^label agrees/d' > "$dir/no-agreement.md"
fail=0
for ok in good beats-oracle inversion-near-oracle; do
  bash "$check" "$dir/$ok.md" > "$dir/out" || { echo "$ok report failed:"; cat "$dir/out"; fail=1; }
done
for bad in missing small-gain worse far-from-oracle low-agreement no-agreement; do
  if bash "$check" "$dir/$bad.md" > "$dir/out"; then echo "$bad report passed:"; cat "$dir/out"; fail=1; fi
done
bash "$check" "$dir/missing.md" > "$dir/out"
grep -q "FAIL static-dominant: no held-out comparison" "$dir/out" || { echo "no FAIL line for the missing scene"; fail=1; }
exit $fail
