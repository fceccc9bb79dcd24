# Step 4 of install_test.cmake (included by it; uses its run_checked, prefix,
# launcher, WORK_DIR, SOURCE_DIR, CXX_COMPILER): examples/planner built against
# the moved prefix is a `bisac` that knows toward_target and scores the
# built-in schemes exactly as the installed `bisac` does.

# The rows of CSV file `file` whose first field is `scheme` (every row when
# scheme is ""), after the header, each without the column `drop` (the wall
# time, which no two runs share); into out_var, one row a line.
function(csv_rows_without file scheme drop out_var)
  file(STRINGS "${file}" lines)
  list(GET lines 0 header)
  string(REPLACE "," ";" columns "${header}")
  list(FIND columns "${drop}" index)
  if(index LESS 0)
    message(FATAL_ERROR "install_test: ${file} has no column ${drop}: ${header}")
  endif()
  set(rows "")
  foreach(line IN LISTS lines)
    if(line STREQUAL header OR scheme STREQUAL "" OR line MATCHES "^${scheme},")
      string(REPLACE "," ";" fields "${line}")
      list(REMOVE_AT fields ${index})
      list(JOIN fields "," line)
      string(APPEND rows "${line}\n")
    endif()
  endforeach()
  set(${out_var} "${rows}" PARENT_SCOPE)
endfunction()

# The rows of `file` whose first field is `scheme`, as they are.
function(csv_rows file scheme out_var)
  file(STRINGS "${file}" lines REGEX "^${scheme},")
  list(LENGTH lines n)
  if(n EQUAL 0)
    message(FATAL_ERROR "install_test: ${file} has no ${scheme} rows")
  endif()
  list(JOIN lines "\n" rows)
  set(${out_var} "${rows}" PARENT_SCOPE)
endfunction()

function(expect_same what a b)
  if(NOT a STREQUAL b)
    file(WRITE "${WORK_DIR}/${what}.example" "${a}")
    file(WRITE "${WORK_DIR}/${what}.bisac" "${b}")
    message(FATAL_ERROR "install_test: ${what} of examples/planner differs from the installed "
                        "bisac's: ${WORK_DIR}/${what}.example, ${WORK_DIR}/${what}.bisac")
  endif()
endfunction()

run_checked("configuring examples/planner" ${CMAKE_COMMAND}
            -S "${SOURCE_DIR}/examples/planner" -B "${WORK_DIR}/planner"
            -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" ${launcher}
            "-DCMAKE_PREFIX_PATH=${prefix}")
run_checked("building examples/planner" ${CMAKE_COMMAND} --build "${WORK_DIR}/planner")
set(example "${WORK_DIR}/planner/bisac_toward_target")
set(bisac "${prefix}/bin/bisac")
set(out "${WORK_DIR}/runs")
file(MAKE_DIRECTORY "${out}")

# An episode of the user's planner.
run_checked("bisac_toward_target episode --scheme toward_target" "${example}" episode
            --scheme toward_target --seed 3 --trace "${out}/toward_target.csv")
file(STRINGS "${out}/toward_target.csv" trace)
list(LENGTH trace rows)
if(NOT rows EQUAL 31)  # the header and slots 1..30 of the default scenario
  message(FATAL_ERROR "install_test: the toward_target trace has ${rows} lines, not 31")
endif()

# The same built-in episode from both programs.
foreach(program example bisac)
  run_checked("${program} episode --scheme maneuverable" "${${program}}" episode
              --scheme maneuverable --seed 3 --trial 1 --trace "${out}/maneuverable.${program}.csv")
  csv_rows_without("${out}/maneuverable.${program}.csv" "" solve_us trace_${program})
endforeach()
expect_same("maneuverable_episode" "${trace_example}" "${trace_bisac}")

# A campaign with the user's planner beside maneuverable, and the installed
# bisac's campaign of maneuverable alone (the same seed, so the same draws).
string(CONCAT campaign "name = \"user_planner\"\ntrials = 4\nseed = 7\npsi = 3e-7\noutput = \"unused\"\n"
                     "[scenario]\nnum_slots = 10\n[sweep]\nsnr_threshold_db = [\"off\", 25]\n")
file(WRITE "${out}/example.toml" "schemes = [\"toward_target\", \"maneuverable\"]\n${campaign}")
file(WRITE "${out}/bisac.toml" "schemes = [\"maneuverable\"]\n${campaign}")
foreach(program example bisac)
  run_checked("${program} run" "${${program}}" run "${out}/${program}.toml" --out "${out}/${program}"
              --threads 2 --quiet)
  csv_rows("${out}/${program}/summary.csv" maneuverable summary_${program})
  csv_rows_without("${out}/${program}/trajectories.csv" maneuverable solve_us trajectories_${program})
endforeach()
csv_rows("${out}/example/summary.csv" toward_target toward_target_summary)  # scored too
expect_same("maneuverable_summary" "${summary_example}" "${summary_bisac}")
expect_same("maneuverable_trajectories" "${trajectories_example}" "${trajectories_bisac}")
string(REGEX MATCHALL "\n" newlines "${trajectories_example}")
list(LENGTH newlines trajectory_rows)
message(STATUS "install_test: examples/planner ran toward_target; its maneuverable episode, "
               "summary rows and ${trajectory_rows} trajectory lines equal the installed bisac's")
