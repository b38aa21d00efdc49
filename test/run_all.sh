#!/usr/bin/env bash
# The whole test suite, as `make test` runs it (expects setup/env.sh sourced):
# ruff, pytest over test/unit and test/sim, the install space (test/install), every
# test/rostest/*.test through rostest.
# Exits non-zero if any step fails; ends with one summary line over all JUnit results.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
results="$ROS_TEST_RESULTS_DIR/coop_landing"
rm -rf "$results"; mkdir -p "$results"
status=0

echo "== ruff"
ruff check "$root/src" "$root/test" "$root/nodes" "$root/scripts/coop-landing" || status=1

echo "== pytest (test/unit, test/sim)"
# Exit code 5 means no test was collected: that is a failure here, never a pass.
tiers=()
for tier in unit sim; do [ -d "$root/test/$tier" ] && tiers+=("$root/test/$tier"); done
python -m pytest -q -p no:cacheprovider -n "${PYTEST_JOBS:-2}" "${tiers[@]}" \
  --junitxml="$results/pytest.xml" \
  || status=1

echo "== install space (test/install: catkin_make install, then launched from install/ alone)"
python -m pytest -q -p no:cacheprovider "$root/test/install" \
  --junitxml="$results/pytest-install.xml" \
  || status=1

for t in "$root"/test/rostest/*.test; do
  [ -e "$t" ] || continue
  name=$(basename "$t" .test)
  echo "== rostest $name"
  rostest coop_landing "$name.test" || status=1
  compgen -G "$results/rostest-*$name.xml" > /dev/null \
    || { echo "rostest $name wrote no results"; status=1; }
done

python "$root/test/summarize_junit.py" "$results" || status=1
exit $status
