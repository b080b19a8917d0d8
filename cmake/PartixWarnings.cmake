# Flags shared by every partix target, kept in one interface library so that
# the library, the program, tests and benchmarks build the same way.
add_library(partix_flags INTERFACE)
target_compile_options(partix_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(PARTIX_WERROR)
  target_compile_options(partix_flags INTERFACE -Werror)
endif()
if(PARTIX_NATIVE)
  target_compile_options(partix_flags INTERFACE -march=native)
endif()
if(PARTIX_SANITIZE)
  target_compile_options(partix_flags INTERFACE -fsanitize=${PARTIX_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(partix_flags INTERFACE -fsanitize=${PARTIX_SANITIZE})
endif()
