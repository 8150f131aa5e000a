add_library(tandem_engine STATIC
  src/atomic_file.cpp
  src/trace_recorder.cpp
  src/bullet_shapes.cpp
  src/contact_query.cpp
  src/scene_recording.cpp
  src/divergence_check.cpp
  src/ft_sensor.cpp
  src/ft_noise.cpp
  src/geometry_scene.cpp
  src/joint_velocity_limit.cpp
  src/link_weld_constraint.cpp
  src/multibody.cpp
  src/multibody_builder.cpp
  src/soft_body.cpp
  src/triangle_mesh.cpp
  src/urdf_model.cpp
  src/world.cpp
)
add_library(tandem::engine ALIAS tandem_engine)
target_include_directories(tandem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_engine PUBLIC tandem::core Eigen3::Eigen)
tandem_target_defaults(tandem_engine)

# Bullet in double precision. Debian's BulletConfig-float64.cmake gives paths relative to its
# root and no targets: wrap them in an imported target (its headers then count as system
# headers) with BT_USE_DOUBLE_PRECISION for everything that includes Bullet.
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)
add_library(tandem_bullet INTERFACE IMPORTED GLOBAL)
set_target_properties(tandem_bullet PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}"
  INTERFACE_COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION
  INTERFACE_LINK_LIBRARIES "${BULLET_LIBRARIES}")
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_library(TANDEM_TINYXML_LIBRARY tinyxml REQUIRED)
target_link_libraries(tandem_engine PUBLIC tandem_bullet
  PRIVATE urdfdom::urdfdom_model assimp::assimp fcl ${TANDEM_TINYXML_LIBRARY})
