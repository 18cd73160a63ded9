# Strict warnings on project code only; third-party headers are included as SYSTEM.
function(accelbench_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

if(ACCELBENCH_SANITIZE)
  message(STATUS "accelbench: sanitizers ${ACCELBENCH_SANITIZE}")
  add_compile_options(-fsanitize=${ACCELBENCH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # GCC's flow analysis under sanitizer instrumentation reports -Wmaybe-uninitialized inside
  # libstdc++ (std::regex's std::function moves) where nothing is uninitialized; the sanitizers
  # themselves check the real thing at run time.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=${ACCELBENCH_SANITIZE})
endif()

# One library per folder: sources in <dir>/src, public headers in <dir>/include/accelbench/<dir>.
function(accelbench_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  add_library(accelbench_${name} ${_srcs})
  add_library(accelbench::${name} ALIAS accelbench_${name})
  set_target_properties(accelbench_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME accelbench_${name})
  target_include_directories(accelbench_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(accelbench_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(accelbench_${name} PUBLIC cxx_std_20)
  if(ACCELBENCH_SANITIZE)
    # A sanitized library needs its runtime in whatever links it, the installed package's
    # consumers included.
    target_link_options(accelbench_${name} INTERFACE -fsanitize=${ACCELBENCH_SANITIZE})
  endif()
  accelbench_warnings(accelbench_${name})
endfunction()
