# Benchmarks: bench/bench_*.c print TSV (case n threads wall_s ...).
file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src IN LISTS _bench)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fruitcool_lib)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  fc_warnings(${name})
endforeach()
