# Warnings and sanitizers for every h2rat target (applied with h2rat_target_defaults).
add_library(h2rat_build_flags INTERFACE)
target_compile_options(h2rat_build_flags INTERFACE -Wall -Wextra)
if(H2RAT_NATIVE)
  target_compile_options(h2rat_build_flags INTERFACE -march=native)
endif()
if(H2RAT_SANITIZE)
  target_compile_options(h2rat_build_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                     -fno-sanitize-recover=undefined)
  target_link_options(h2rat_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(H2RAT_TSAN)
  target_compile_options(h2rat_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(h2rat_build_flags INTERFACE -fsanitize=thread)
endif()

function(h2rat_target_defaults target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:h2rat_build_flags>)
endfunction()
