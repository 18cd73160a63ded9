# Every dependency comes from a Debian 12 package and is found by its CMake config.
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(Ceres 2.1 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Threads REQUIRED)

# Bullet: Debian ships a separate config for the double-precision build.
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
if(NOT BULLET_DEFINITIONS MATCHES "BT_USE_DOUBLE_PRECISION")
  message(FATAL_ERROR "accelbench needs Bullet built in double precision (libbullet-dev's BulletConfig-float64.cmake)")
endif()
if(NOT TARGET accelbench_bullet)
  add_library(accelbench_bullet INTERFACE)
  target_include_directories(accelbench_bullet SYSTEM INTERFACE "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}")
  target_compile_definitions(accelbench_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
  foreach(lib BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
    find_library(_ab_${lib} NAMES ${lib} PATHS "${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS}" REQUIRED)
    target_link_libraries(accelbench_bullet INTERFACE "${_ab_${lib}}")
  endforeach()
endif()

