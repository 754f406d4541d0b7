#!/usr/bin/env bash
# The diagnosis benchmark: `diagnose` on hidden-effect and null cases of
# every comparable quick rig, on lab specimen seeds it was not built on, with
# its error rates (false positives on nulls with their 95 % upper bound,
# detection, ranking, interval coverage and the floor above each effect's
# stated detection limit, "cannot tell" below it) and a table of every case.
# Outside the default test suite: about three hours on two cores from an
# empty cache (options: see the header of examples/diagnosis_matrix.rs).
#
#   bench/diagnosis_matrix.sh                     # every rig, 20 nulls each
#   bench/diagnosis_matrix.sh --rigs push_test    # one rig
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --example diagnosis_matrix -- "$@"
