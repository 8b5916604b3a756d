#!/usr/bin/env bash
# The demo's gate fails on a report that lacks a scene or a margin, and passes on one that has
# every scene with good margins.
set -u
check=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
line() { printf '## %s\n\n| table |\n\nheld-out label - best held-out baseline: %s USM\n\n' "$1" "$2"; }
{ line inversion +0.0000; line static-dominant -0.0010; line late-mover +0.0300; line two-class +0.5000; } > "$dir/good.md"
{ line inversion +0.0000; line late-mover +0.0300; line two-class +0.5000; } > "$dir/missing.md"
{ line inversion +0.0000; line static-dominant +0.0000; line late-mover +0.0001; line two-class +0.5000; } > "$dir/tie.md"
{ line inversion -0.0200; line static-dominant +0.0000; line late-mover +0.0300; line two-class +0.5000; } > "$dir/worse.md"
fail=0
bash "$check" "$dir/good.md" > "$dir/out" || { echo "good report failed:"; cat "$dir/out"; fail=1; }
for bad in missing tie worse; do
  if bash "$check" "$dir/$bad.md" > "$dir/out"; then echo "$bad report passed:"; cat "$dir/out"; fail=1; fi
done
bash "$check" "$dir/missing.md" > "$dir/out"
grep -q "FAIL static-dominant: no held-out comparison" "$dir/out" || { echo "no FAIL line for the missing scene"; fail=1; }
exit $fail
