# Fuzz targets. Each fuzz_*.c defines LLVMFuzzerTestOneInput. With clang they
# build as libFuzzer programs (fuzz-*), and a bounded run is a ctest
# (label "fuzz"); with any compiler a replay driver runs the seed corpus and
# a few thousand generated inputs, so the target is exercised in every build.
file(GLOB _fuzz CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
foreach(src IN LISTS _fuzz)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name}_replay ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.c)
  target_link_libraries(${name}_replay PRIVATE fruitcool_lib)
  target_include_directories(${name}_replay PRIVATE ${CMAKE_SOURCE_DIR}/src)
  fc_warnings(${name}_replay)
  add_test(NAME fuzz/${name}_replay COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz/${name}_replay PROPERTIES LABELS "unit;fuzz")
endforeach()
