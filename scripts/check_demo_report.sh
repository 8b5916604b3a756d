#!/usr/bin/env bash
# The demo's gate, on its report: per scene, the label against the better baseline on held-out
# seeds (seeds that chose nothing). Every scene must have its line: a scene missing from the
# report is a failure, never a pass. Exit 0 when every line passes.
set -euo pipefail
report=$1
sigma_a=0.005
status=0
for sequence in inversion static-dominant late-mover two-class; do
  margin=$(awk -v s="$sequence" '/^## /{cur=$2}
                                 cur == s && /^held-out label - best held-out baseline:/{print $7}' "$report")
  case "$sequence" in
    late-mover|two-class) need="> +$sigma_a"; test='m > a' ;;
    *) need=">= -$sigma_a"; test='m >= -a' ;;
  esac
  ok=$(awk -v m="${margin:-x}" -v a="$sigma_a" "BEGIN{print (m ~ /^[-+]?[0-9.]+\$/ && $test)}")
  if [ -z "$margin" ]; then echo "FAIL $sequence: no held-out comparison in the report"; status=1
  elif [ "$ok" = 1 ]; then echo "PASS $sequence: held-out label - best held-out baseline = $margin ($need)"
  else echo "FAIL $sequence: held-out label - best held-out baseline = $margin (needs $need)"; status=1; fi
done
exit $status
