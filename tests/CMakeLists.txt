find_package(GTest REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
include(GoogleTest)

# Every tests/*_test.cpp is part of the suite.
file(GLOB BLUNT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# Developers may build a subset while working: -DBLUNT_TEST_ONLY="hex8;solver" (file stems).
set(BLUNT_TEST_ONLY "" CACHE STRING "Build only these test files (stems without _test.cpp)")
if(BLUNT_TEST_ONLY)
  set(_keep "")
  foreach(stem IN LISTS BLUNT_TEST_ONLY)
    list(APPEND _keep ${CMAKE_CURRENT_SOURCE_DIR}/${stem}_test.cpp)
  endforeach()
  set(BLUNT_TEST_SOURCES ${_keep})
endif()
add_executable(blunt_tests ${BLUNT_TEST_SOURCES})
target_link_libraries(blunt_tests PRIVATE blunt::io blunt::scenes blunt::engine xsimd Eigen3::Eigen
  GTest::gtest_main)
target_compile_options(blunt_tests PRIVATE ${BLUNT_SIMD_WARNING_FIXES})
target_compile_definitions(blunt_tests PRIVATE
  BLUNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BLUNT_EXE="$<TARGET_FILE:blunt>")
add_dependencies(blunt_tests blunt)
gtest_discover_tests(blunt_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# GPU-ready check: every kernel compiles as device code with nvcc (skipped when nvcc is absent).
add_test(NAME device_compile_kernels
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/device/compile_check.sh)
set_tests_properties(device_compile_kernels PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
