# Collects the PARTIX_PLUGIN(name) registrations of a library's sources into
# one generated function, so that adding a plug-in is adding its file: no
# list to keep in step. The scan runs at build time (a custom command that
# depends on the sources) and rewrites its output only when the set of
# plug-ins changed.
#
#   partix_collect_plugins(TARGET FUNCTION OUTPUT SOURCES...)
function(partix_collect_plugins target function output)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DFUNCTION=${function} -DOUTPUT=${output} "-DSOURCES=${ARGN}"
            -P ${PROJECT_SOURCE_DIR}/cmake/partix_scan_plugins.cmake
    DEPENDS ${ARGN} ${PROJECT_SOURCE_DIR}/cmake/partix_scan_plugins.cmake
    COMMENT "Collecting partix plug-ins for ${target}"
    VERBATIM)
  target_sources(${target} PRIVATE ${output})
endfunction()
