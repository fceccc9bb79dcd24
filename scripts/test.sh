#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (the README's test command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --tests  # also the test-only packages (Jupyter, chromium)
# Everything ctest runs, not bench/ (its scripts build it); Ninja for new build folders
# (scripts/build.sh; issue 11, item 5: build cost).
BISAC_BUILD_TARGET=bisac_test_programs bash scripts/build.sh
if [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja >/dev/null 2>&1; then
  export CMAKE_GENERATOR=Ninja
fi
ctest --test-dir build --output-on-failure -j"$(nproc)"

# Sanitizers (issue 6): AddressSanitizer + UndefinedBehaviorSanitizer (CMakePresets.json "asan",
# build-asan, no benchmarks) on a reduced but real part of the suite: the model unit tests, file
# parsing, shard encoding/decoding and merge (truncated and foreign files), the bisac binary's bad
# input, interrupts and full disks, and the fuzz corpus replay. The slow statistical suites
# (optimizer, runner, calibration, consistency, robustness) run only in the normal build above;
# `cmake --preset asan && cmake --build build-asan && ctest --preset asan` runs them all (docs/reliability.md). BISAC_ASAN_TESTS=0 skips this part.
if [ "${BISAC_ASAN_TESTS:-1}" != "0" ]; then
  ASAN_TARGETS=(bisac channel_test channel_error_test measurement_test crb_test robust_snr_test
    random_test scenario_test eval_command_test statistics_test campaign_test shard_test
    interrupt_test cli_bad_input_test faults_test scenario_campaign_fuzzer_replay
    eval_args_fuzzer_replay sanitizer_canary)
  ASAN_SUBSET='^(Channel|Crb|Measurement|RobustSnr|RandomStream|Scenario|Eval|HistogramTest|QuantileTest|RunningMeanTest|CampaignTest|ShardTest|MergeRejectsTest|InterruptTest|CliBadInput|FaultsTest|fuzz_replay|SanitizerCanary)'
  cmake --preset asan >/dev/null
  cmake --build build-asan -j"$(nproc)" --target "${ASAN_TARGETS[@]}"
  ctest --preset asan -j"$(nproc)" -R "$ASAN_SUBSET"
fi
