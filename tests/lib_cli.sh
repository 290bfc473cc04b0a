# Shared helpers for tests/cli_*.sh (sourced). SKEIN is the test-preset driver.
: "${SKEIN:?SKEIN must point at the skein driver (tests/run_all.sh sets it)}"
fail() { echo "FAIL: $*" >&2; exit 1; }
