# usbl_add_library(NAME SOURCES ... DEPENDS ...)
# Creates target usbl_NAME with alias usbl::NAME; headers live in
# NAME/include/usbl/NAME/ and are included as <usbl/NAME/header.hpp>.
function(usbl_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  add_library(usbl_${name} STATIC ${ARG_SOURCES})
  add_library(usbl::${name} ALIAS usbl_${name})
  target_include_directories(usbl_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(usbl_${name} PUBLIC ${ARG_DEPENDS} PRIVATE usbl_warnings ${ARG_PRIVATE_DEPENDS})
  set_target_properties(usbl_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# usbl_add_gtest(NAME SOURCES ... DEPENDS ...): one GoogleTest executable per library.
function(usbl_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPENDS} GTest::gtest GTest::gtest_main usbl_warnings)
  target_compile_definitions(${name} PRIVATE USBL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "USBL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
