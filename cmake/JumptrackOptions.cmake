# Compiler warnings for our own targets (third-party headers come in as SYSTEM).
function(jt_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wconversion -Wno-sign-conversion -Werror)
endfunction()

# JT_SANITIZE=ON builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
option(JT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(JT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
