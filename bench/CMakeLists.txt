find_package(benchmark REQUIRED)

set(PARTIX_BENCHMARKS bench_integrators bench_neighbors bench_store bench_gravity bench_work_precision bench_energy_drift bench_boids bench_coulomb bench_granular bench_outputs bench_fluid bench_crowd)
foreach(name IN LISTS PARTIX_BENCHMARKS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE partix_scene benchmark::benchmark partix_flags)
  # Not under ThreadSanitizer: the Release and ASan suites run them, and
  # under TSan the work-precision sweep alone takes five minutes.
  if(PARTIX_BUILD_TESTS AND NOT PARTIX_SANITIZE STREQUAL "thread")
    # Every benchmark runs once at a tiny size in the test suite, so the
    # programs keep working; the figures come from full runs by hand.
    add_test(NAME smoke.${name} COMMAND ${name} --benchmark_min_time=0.001)
    set_tests_properties(smoke.${name} PROPERTIES ENVIRONMENT PARTIX_BENCH_TINY=1 LABELS bench)
  endif()
endforeach()
# The work-precision study reads the Solar System from its shipped scene.
target_compile_definitions(bench_work_precision PRIVATE PARTIX_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# The distributed engine's cost per step (a plain MPI program: rank 0
# prints one row; bench/mpi_scaling.py runs the sweep). Smoke run on 2 ranks.
if(PARTIX_MPI)
  add_executable(bench_mpi bench_mpi.cpp)
  target_link_libraries(bench_mpi PRIVATE partix_mpi partix_scene partix_flags)
  target_compile_definitions(bench_mpi PRIVATE PARTIX_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  if(PARTIX_BUILD_TESTS)
    foreach(_kind galaxy flock)
      set(_name smoke.bench_mpi)
      if(NOT _kind STREQUAL "galaxy")
        set(_name smoke.bench_mpi_${_kind})
      endif()
      add_test(NAME ${_name}
        COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                $<TARGET_FILE:bench_mpi> ${_kind})
      set_tests_properties(${_name} PROPERTIES LABELS "bench;mpi" PROCESSORS 2
        ENVIRONMENT "PARTIX_BENCH_TINY=1;OMPI_MCA_mpi_yield_when_idle=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
    endforeach()
  endif()
endif()
