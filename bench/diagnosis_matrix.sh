#!/usr/bin/env bash
# The diagnosis benchmark: `diagnose` on hidden-effect and null cases of
# every comparable quick rig, on lab specimen seeds it was not built on, with
# its error rates (false positives on nulls with their 95 % upper bound,
# detection, ranking, interval coverage and the floor above each effect's
# stated detection limit, "cannot tell" below it) and a table of every case.
# Outside the default test suite: about 70 min on two cores from an empty
# cache (stop 20: direct shear 265 s with its model side cached, push test
# 442 s, cyclic box 821 s, direct shear at three stresses 1980 s; options:
# see the header of examples/diagnosis_matrix.rs).
#
#   bench/diagnosis_matrix.sh                     # every rig, 20 nulls each
#   bench/diagnosis_matrix.sh --rigs push_test    # one rig
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --example diagnosis_matrix -- "$@"
