# Build identity: a program carries the hash of what was compiled into it
# (docs/checkpoints.md, "Build identity"), computed at BUILD time, so an edit
# rebuilt without reconfiguring, a dirty tree, another compiler or other flags
# give another id. Checkpoints and shard files record the id, and a run
# refuses one written by another build.
#
#   bisac_add_build_id(my_program [FILES file...] [ROOT dir])
#
# adds to `my_program` a generated my_program_build_id.cc whose id hashes
# - my_program's sources (its SOURCES when this is called: call it after
#   add_executable/target_sources) and FILES (e.g. your headers),
# - the compiler, its version and my_program's flags (CMAKE_CXX_FLAGS, the
#   build type's, the target's compile options and definitions, and those its
#   libraries bring),
# - the bisac libraries' own id (BISAC_LIBRARIES_BUILD_ID_FILE: the hash of
#   every bisac source and header, the compiler and flags they were built with).
# A custom command re-hashes (cmake -P, milliseconds) only when one of these
# files changes, and rewrites the .cc only when the id changes.
# bisac::BuildId() (montecarlo/build_info.h) then returns my_program's id;
# a program without bisac_add_build_id reports the libraries' id.
set(BISAC_BUILD_ID_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/bisac_build_id.cmake")

# The compiler and flag text of `target`, written at generate time to `out`.
function(bisac_build_id_flags target out)
  set(flags "target ${target}\n"
            "compiler ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_CXX_COMPILER}\n"
            "cxx_flags ${CMAKE_CXX_FLAGS}\n"
            "config $<CONFIG> ${CMAKE_CXX_FLAGS_RELEASE} | ${CMAKE_CXX_FLAGS_DEBUG} | "
            "${CMAKE_CXX_FLAGS_RELWITHDEBINFO} | ${CMAKE_CXX_FLAGS_MINSIZEREL}\n"
            "options $<TARGET_PROPERTY:${target},COMPILE_OPTIONS>\n"
            "definitions $<TARGET_PROPERTY:${target},COMPILE_DEFINITIONS>\n"
            "features $<TARGET_PROPERTY:${target},COMPILE_FEATURES> "
            "${CMAKE_CXX_STANDARD} $<TARGET_PROPERTY:${target},CXX_STANDARD>\n")
  string(JOIN "" flags ${flags})
  file(GENERATE OUTPUT "${out}" CONTENT "${flags}")
endfunction()

# The custom command that writes `out`, a .cc defining `symbol` (and with
# `id_out` a text file of the id), from the hash of `inputs` (files).
function(bisac_build_id_command out symbol root inputs id_out)
  string(REPLACE ";" "\n" text "${inputs}")
  file(CONFIGURE OUTPUT "${out}.inputs" CONTENT "${text}\n" @ONLY)  # rewritten only when it changes
  add_custom_command(
    OUTPUT "${out}" ${id_out}
    COMMAND ${CMAKE_COMMAND} "-DLIST=${out}.inputs" "-DROOT=${root}" "-DOUT=${out}"
            "-DSYMBOL=${symbol}" "-DID_OUT=${id_out}" -P "${BISAC_BUILD_ID_SCRIPT}"
    DEPENDS ${inputs} "${BISAC_BUILD_ID_SCRIPT}" "${out}.inputs"
    COMMENT "Hashing the build identity of ${out}"
    VERBATIM)
endfunction()

function(bisac_add_build_id target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "ROOT" "FILES")
  if(NOT arg_ROOT)
    set(arg_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  get_target_property(sources ${target} SOURCES)
  get_target_property(source_dir ${target} SOURCE_DIR)
  set(inputs "")
  foreach(s IN LISTS sources arg_FILES)
    if(s MATCHES "\\$<")
      continue()  # generator expressions (object libraries: hash their files with FILES)
    endif()
    cmake_path(ABSOLUTE_PATH s BASE_DIRECTORY "${source_dir}" NORMALIZE OUTPUT_VARIABLE abs)
    list(APPEND inputs "${abs}")
  endforeach()
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/${target}_build_id")
  bisac_build_id_flags(${target} "${dir}/flags.txt")  # single-configuration generators
  list(APPEND inputs "${dir}/flags.txt")
  if(BISAC_LIBRARIES_BUILD_ID_FILE)
    list(APPEND inputs "${BISAC_LIBRARIES_BUILD_ID_FILE}")
  endif()
  bisac_build_id_command("${dir}/${target}_build_id.cc" bisac_executable_build_id "${arg_ROOT}"
                         "${inputs}" "")
  target_sources(${target} PRIVATE "${dir}/${target}_build_id.cc")
  set_source_files_properties("${dir}/${target}_build_id.cc" PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                              SKIP_UNITY_BUILD_INCLUSION ON)
endfunction()
