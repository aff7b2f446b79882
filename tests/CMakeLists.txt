# Unit tests: one cmocka executable per module, tests/unit/<module>/test_*.c.
# Validation: the built-in cases of `fruitcool validate`, quick ones here,
# slow ones labelled "slow" (run with ctest -L slow).

set(FC_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${FC_TEST_TMP})

if(NOT CMOCKA_FOUND)
  message(WARNING "cmocka not found: unit tests are not built")
else()
  file(GLOB _modules LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
  foreach(dir IN LISTS _modules)
    if(NOT IS_DIRECTORY ${dir})
      continue()
    endif()
    get_filename_component(mod ${dir} NAME)
    file(GLOB _tests CONFIGURE_DEPENDS ${dir}/test_*.c)
    foreach(src IN LISTS _tests)
      get_filename_component(name ${src} NAME_WE)
      set(tgt unit_${mod}_${name})
      add_executable(${tgt} ${src})
      target_link_libraries(${tgt} PRIVATE fruitcool_lib PkgConfig::CMOCKA)
      target_include_directories(${tgt} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
      target_compile_definitions(${tgt} PRIVATE FC_TEST_TMP="${FC_TEST_TMP}"
        FC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FC_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
      fc_warnings(${tgt})
      add_test(NAME unit/${mod}/${name} COMMAND ${tgt})
      set_tests_properties(unit/${mod}/${name} PROPERTIES LABELS "unit;${mod}"
        ENVIRONMENT "OMP_NUM_THREADS=2;OPENBLAS_NUM_THREADS=1;ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
    endforeach()
  endforeach()
  # The grid and flow tests start MPI, whose MPI_Init leaks by design
  # (Open MPI): leak detection is off for them, the rest of ASan stays on.
  foreach(mod grid flow ib turb)
    file(GLOB _mpi_tests ${CMAKE_CURRENT_SOURCE_DIR}/unit/${mod}/test_*.c)
    foreach(src IN LISTS _mpi_tests)
      get_filename_component(name ${src} NAME_WE)
      set_tests_properties(unit/${mod}/${name} PROPERTIES
        ENVIRONMENT "OMP_NUM_THREADS=2;OPENBLAS_NUM_THREADS=1;ASAN_OPTIONS=detect_leaks=0")
    endforeach()
  endforeach()
endif()

# Built-in verification and validation cases, listed in src/validate/cases.def
# as FC_CASE(name, speed, function, "description").
file(STRINGS ${CMAKE_SOURCE_DIR}/src/validate/cases.def _cases REGEX "^FC_CASE\\(")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/validate/cases.def)
foreach(line IN LISTS _cases)
  string(REGEX MATCH "^FC_CASE\\(([a-z0-9_-]+), *([a-z]+)," _m "${line}")
  set(name ${CMAKE_MATCH_1})
  set(speed ${CMAKE_MATCH_2})
  add_test(NAME validate/${name} COMMAND fruitcool validate ${name})
  set(labels "validate")
  set(timeout 1800)
  if(NOT speed STREQUAL "quick")
    list(APPEND labels slow)
    # the longest (sphere-conjugate-full, sphere-grids) take 15-25
    # minutes alone on two cores, longer beside another case
    set(timeout 3600)
  endif()
  set_tests_properties(validate/${name} PROPERTIES LABELS "${labels}"
    ENVIRONMENT "OMP_NUM_THREADS=2;OPENBLAS_NUM_THREADS=1" TIMEOUT ${timeout})
endforeach()

# Regression runs of the CLI (shell scripts under tests/regression).
file(GLOB _reg CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regression/*.sh)
foreach(script IN LISTS _reg)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME regression/${name}
    COMMAND sh ${script} $<TARGET_FILE:fruitcool> ${FC_TEST_TMP}/regression-${name} ${CMAKE_SOURCE_DIR})
  set(labels regression)
  file(STRINGS ${script} _slow REGEX "^# *label: *slow")
  if(_slow)
    list(APPEND labels slow)
  endif()
  set_tests_properties(regression/${name} PROPERTIES LABELS "${labels}"
    ENVIRONMENT "OMP_NUM_THREADS=2;OPENBLAS_NUM_THREADS=1" TIMEOUT 1800)
endforeach()

add_subdirectory(fuzz)
