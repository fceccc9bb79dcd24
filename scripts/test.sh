#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (the README's test command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

# Sanitizers (issue 6): AddressSanitizer + UndefinedBehaviorSanitizer (CMakePresets.json "asan",
# build-asan, no benchmarks) on a reduced but real part of the suite: the model unit tests, file
# parsing, the bisac binary's bad input, interrupts and faults, and the fuzz corpus replay. The
# slow statistical suites (optimizer, runner, calibration, consistency, robustness) run only in the
# normal build above; `ctest --test-dir build-asan` after a full build runs them all.
# Opt-in (BISAC_ASAN_TESTS=1) until its run time and result on the CI machine are measured.
if [ "${BISAC_ASAN_TESTS:-0}" = "1" ]; then
  ASAN_TARGETS=(bisac channel_test channel_error_test measurement_test crb_test robust_snr_test
    random_test scenario_test eval_command_test statistics_test campaign_test interrupt_test
    cli_bad_input_test faults_test scenario_campaign_fuzzer_replay eval_args_fuzzer_replay)
  ASAN_SUBSET='^(Channel|Crb|Measurement|RobustSnr|RandomStream|Scenario|Eval|HistogramTest|QuantileTest|RunningMeanTest|CampaignTest|InterruptTest|CliBadInput|FaultsTest|fuzz_replay)'
  cmake --preset asan >/dev/null
  cmake --build build-asan -j"$(nproc)" --target "${ASAN_TARGETS[@]}"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -R "$ASAN_SUBSET"
fi
