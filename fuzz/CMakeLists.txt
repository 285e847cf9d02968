# Fuzz targets of every parser (docs/fuzzing.md). Each target is one LLVMFuzzerTestOneInput:
#   - in every build, <target>_replay: the target with replay_main.cpp's main(), run by ctest on
#     the target's seed corpus (corpus/<name>/) and its regressions (regressions/<name>/);
#   - with -DJT_BUILD_FUZZ=ON and clang (scripts/fuzz.sh, build/fuzz), <target>: the libFuzzer
#     binary (-fsanitize=fuzzer,address,undefined; cmake/JumptrackOptions.cmake instruments the
#     libraries with fuzzer-no-link). `cmake --build build/fuzz --target jt_fuzz_all`.
# Inputs in known/<name>/ reproduce findings that are not fixed yet: their ctest
# fuzz_<name>_known is DISABLED (fuzz/known/README.md, docs/fuzzing.md#findings).

set(JT_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(JT_FUZZ_TARGETS "")

# jt_fuzz_target(NAME SOURCE LIBS... [DEFS ...])
function(jt_fuzz_target name source)
  cmake_parse_arguments(F "" "" "LIBS;DEFS" ${ARGN})
  foreach(kind replay fuzz)
    if(kind STREQUAL "replay")
      set(exe fuzz_${name}_replay)
      add_executable(${exe} ${source} replay_main.cpp)
    else()
      if(NOT JT_BUILD_FUZZ)
        continue()
      endif()
      set(exe fuzz_${name})
      add_executable(${exe} ${source})
      target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    endif()
    target_include_directories(${exe} PRIVATE ${JT_FUZZ_DIR})
    target_link_libraries(${exe} PRIVATE ${F_LIBS})
    target_compile_definitions(${exe} PRIVATE ${F_DEFS})
    jt_set_warnings(${exe})
  endforeach()
  if(JT_BUILD_TESTS)
    # regressions/<name> may not exist yet (and may appear without a re-configure): --optional.
    add_test(NAME fuzz_${name}_replay COMMAND fuzz_${name}_replay ${JT_FUZZ_DIR}/corpus/${name}
                                              --optional ${JT_FUZZ_DIR}/regressions/${name})
    set_tests_properties(fuzz_${name}_replay PROPERTIES LABELS "unit;fuzz")
    # known/<name>: findings not fixed yet, listed by ctest as "Disabled" (fuzz/known/README.md);
    # `ctest -R fuzz_<name>_known` runs nothing until the property is removed.
    if(EXISTS ${JT_FUZZ_DIR}/known/${name})
      add_test(NAME fuzz_${name}_known COMMAND fuzz_${name}_replay ${JT_FUZZ_DIR}/known/${name})
      set_tests_properties(fuzz_${name}_known PROPERTIES LABELS "fuzz" DISABLED TRUE)
    endif()
  endif()
  set(JT_FUZZ_TARGETS ${JT_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

foreach(format csv pyshoe xio broad imutk)
  set(file "trial.csv")
  if(format STREQUAL "broad")
    set(file "trial_part1of1.csv")  # the name a BROAD part must have
  endif()
  string(SUBSTRING ${format} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${format} 1 -1 rest)
  jt_fuzz_target(import_${format} fuzz_import.cpp LIBS jt_datasets
                 DEFS JT_FUZZ_FORMAT=k${first}${rest} JT_FUZZ_FILE_NAME="${file}")
endforeach()
jt_fuzz_target(config fuzz_config.cpp LIBS jt_app)
jt_fuzz_target(set fuzz_set.cpp LIBS jt_app)
jt_fuzz_target(calibration fuzz_calibration.cpp LIBS jt_app)
jt_fuzz_target(reader fuzz_reader.cpp LIBS jt_recording)

if(JT_BUILD_FUZZ)
  add_custom_target(jt_fuzz_all DEPENDS ${JT_FUZZ_TARGETS})
endif()
