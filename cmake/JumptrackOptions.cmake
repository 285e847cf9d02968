# Compiler warnings for our own targets (third-party headers come in as SYSTEM).
function(jt_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wconversion -Wno-sign-conversion -Werror)
endfunction()

# JT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer, except that
# the test programs' own files get AddressSanitizer only (jt_test_sanitizers): UBSan's checks were
# about 40 % of compiling an Eigen-heavy test file (test_smoother.cpp: 80 s against 47 s), and
# what the tests call (the libraries, the program, their templates instantiated there) keeps both.
option(JT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(JT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# jt_test_sanitizers(target): a test program's own translation units without UBSan (see above).
function(jt_test_sanitizers target)
  if(JT_SANITIZE)
    target_compile_options(${target} PRIVATE -fno-sanitize=undefined)
  endif()
endfunction()

# JT_BUILD_FUZZ=ON (clang only; scripts/fuzz.sh, docs/fuzzing.md): everything is built with
# -fsanitize=fuzzer-no-link,address,undefined (coverage for libFuzzer) and fuzz/ adds the
# libFuzzer binaries (linked with -fsanitize=fuzzer). A separate build directory (build/fuzz).
option(JT_BUILD_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
if(JT_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "JT_BUILD_FUZZ=ON needs clang (libFuzzer), found ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
