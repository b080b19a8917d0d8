find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(partix_tests
  test_store.cpp
  test_kernels.cpp
  test_integrators.cpp
  test_physics.cpp
  test_colliders.cpp
  test_determinism.cpp
  test_scene_errors.cpp
  test_cli.cpp
  test_scale.cpp
  test_hello.cpp
  test_gravity.cpp
  test_gravity_let.cpp
  test_initial_conditions.cpp
  test_stability.cpp
  test_adaptive.cpp
  test_implicit.cpp
  test_extreme.cpp
  test_integrator_scene_errors.cpp
  test_boids.cpp
  test_couzin.cpp
  test_block_steps.cpp
  test_neighbors.cpp
  test_neighbors_system.cpp
  test_plugins.cpp
  test_docs.cpp
  test_rollback.cpp
  test_simd.cpp
  test_fills.cpp
  test_lorentz.cpp
  test_coulomb.cpp
  test_granular.cpp
  test_granular_flow.cpp
  test_fluids.cpp
  test_crowd.cpp
  test_reliability.cpp
  test_outputs.cpp
  test_checkpoint.cpp
  test_time_control.cpp
  test_stability_advisor.cpp
  test_tolerances.cpp
  test_accuracy_guard.cpp
  test_splitting.cpp
  test_ias15.cpp
  test_wisdom_holman.cpp
)
target_link_libraries(partix_tests PRIVATE partix_scene GTest::gtest_main partix_flags)
# Every test file parses GoogleTest and the public headers: compiled once.
# Not under ThreadSanitizer: GCC 12 at -O2 -fsanitize=thread then reports
# -Warray-bounds false positives from <string> inlined out of the header.
if(NOT PARTIX_SANITIZE MATCHES "thread")
  target_precompile_headers(partix_tests PRIVATE <gtest/gtest.h> "${PROJECT_SOURCE_DIR}/include/partix/partix_scene.hpp")
endif()
# test_simd compares the back ends of engine/core/simd.hpp through the
# engine's private kernel headers.
target_include_directories(partix_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine)
target_compile_definitions(partix_tests PRIVATE
  PARTIX_EXE="$<TARGET_FILE:partix_cli>"
  PARTIX_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  PARTIX_README="${PROJECT_SOURCE_DIR}/README.md")
add_dependencies(partix_tests partix_cli)
if(PARTIX_SANITIZE)
  # Sanitizers slow the long physics tests tenfold: they run at reduced size.
  target_compile_definitions(partix_tests PRIVATE PARTIX_SANITIZED=1)
endif()
# Discovery when ctest runs, not at build time: the sanitizer build stays a
# plain build step.
if(PARTIX_SANITIZE MATCHES "address")
  # One third-party leak on an error path (see lsan.supp); the programs the
  # tests start inherit the setting.
  gtest_discover_tests(partix_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
else()
  gtest_discover_tests(partix_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endif()

# The downstream find_package(partix) example against a staged install. Not
# in sanitizer builds: the host would need the sanitizer runtime too.
if(NOT PARTIX_SANITIZE)
  add_test(NAME embed.find_package
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/embed_example.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${PROJECT_BINARY_DIR}/embed-staging $<$<BOOL:${PARTIX_PYTHON}>:${Python3_EXECUTABLE}>)
  set_tests_properties(embed.find_package PROPERTIES LABELS embed TIMEOUT 600)
endif()

# The Python module (pytest: views, dict scenes, errors, callbacks, the GIL,
# Ctrl-C, the example) and the Python benchmark at a tiny size.
if(PARTIX_PYTHON)
  add_test(NAME python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME smoke.python_step COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python_step.py)
  add_test(NAME smoke.couzin_sweep COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/couzin_sweep.py)
  set_tests_properties(python.pytest smoke.python_step smoke.couzin_sweep PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PARTIX_SCENES=${PROJECT_SOURCE_DIR}/scenes;MPLBACKEND=Agg;PARTIX_BENCH_TINY=1"
    TIMEOUT 600)
  set_tests_properties(python.pytest PROPERTIES LABELS python)
  set_tests_properties(smoke.python_step smoke.couzin_sweep PROPERTIES LABELS bench)
endif()

# HDF5 snapshots as other tools see them: h5py (layout, dtypes, values, bad
# files) and yt. Debian's own python3 (another one on the PATH may lack
# numpy); -DPython3_EXECUTABLE overrides.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME outputs.h5py_layout
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_hdf5_layout.py $<TARGET_FILE:partix_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/h5py_layout)
add_test(NAME outputs.yt_load
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_hdf5_layout.py $<TARGET_FILE:partix_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/yt_load --yt)
set_tests_properties(outputs.h5py_layout outputs.yt_load PROPERTIES LABELS outputs TIMEOUT 300)
set_tests_properties(outputs.yt_load PROPERTIES SKIP_RETURN_CODE 77)

# The API reference builds without a single Doxygen warning.
if(DOXYGEN_FOUND)
  add_test(NAME docs.doxygen COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target docs)
  set_tests_properties(docs.doxygen PROPERTIES LABELS docs TIMEOUT 300)
endif()

# The distributed engine under mpirun (label mpi): one run of every test on
# each rank count, oversubscribed (2 cores here). Ranks that wait yield the
# core; CMA single copies are off (containers forbid ptrace between ranks).
if(PARTIX_MPI)
  set(PARTIX_MPI_TEST_RANKS "1;2;3;4" CACHE STRING "Rank counts the mpi tests run on")
  add_executable(partix_mpi_tests mpi/main.cpp mpi/test_distributed.cpp)
  target_link_libraries(partix_mpi_tests PRIVATE partix_mpi partix_scene GTest::gtest partix_flags)
  target_compile_definitions(partix_mpi_tests PRIVATE PARTIX_SCENES="${PROJECT_SOURCE_DIR}/scenes")
  foreach(np IN LISTS PARTIX_MPI_TEST_RANKS)
    add_test(NAME mpi.ranks_${np}
      COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe --allow-run-as-root
              ${MPIEXEC_PREFLAGS} $<TARGET_FILE:partix_mpi_tests> ${MPIEXEC_POSTFLAGS})
    set(_procs ${np})
    if(np GREATER 2)
      set(_procs 2)
    endif()
    set_tests_properties(mpi.ranks_${np} PROPERTIES LABELS mpi PROCESSORS ${_procs} TIMEOUT 900
      ENVIRONMENT "OMPI_MCA_mpi_yield_when_idle=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
  endforeach()
  add_test(NAME mpi.cli_run
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cli_run.py ${MPIEXEC_EXECUTABLE}
            $<TARGET_FILE:partix_cli> ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_BINARY_DIR}/mpi_cli_run 2)
  set_tests_properties(mpi.cli_run PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 600)
endif()
