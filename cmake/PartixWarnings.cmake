# Flags shared by every partix target, kept in one interface library so that
# the library, the program, tests and benchmarks build the same way.
add_library(partix_flags INTERFACE)
target_compile_options(partix_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++'s std::string
# operator+ for a literal plus a temporary (GCC bug 105329, a false
# positive fixed in GCC 13); the rest of -Wall stays on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(partix_flags INTERFACE -Wno-restrict)
endif()
# No implicit FMA contraction. GCC 12 contracts a*b + c by default even with
# -std=c++20 (Clang too, at -ffp-contract=on), and differently in the
# vectorised and scalar versions of a loop: diagnostics sums then differed
# from run to run at 2 threads, as blocks fell on either version. With it
# off, vector and scalar paths agree bit for bit and results stop depending
# on compiler and flags. Explicit fma (engine/core/simd.hpp) still fuses.
target_compile_options(partix_flags INTERFACE -ffp-contract=off)
if(PARTIX_WERROR)
  target_compile_options(partix_flags INTERFACE -Werror)
endif()
if(PARTIX_NATIVE)
  target_compile_options(partix_flags INTERFACE -march=native)
endif()
if(PARTIX_SANITIZE)
  target_compile_options(partix_flags INTERFACE -fsanitize=${PARTIX_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # GCC 12 with -fsanitize=address reports -Wmaybe-uninitialized in
  # std::variant's move of a scene's force descriptions (false positives
  # inside libstdc++; the Release build, which -Werror also covers, is clean).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(partix_flags INTERFACE -Wno-maybe-uninitialized)
  endif()
  target_link_options(partix_flags INTERFACE -fsanitize=${PARTIX_SANITIZE})
endif()
