# libh2rat_simulator: the robot world (JACO2 in Bullet, kitchen and factory scenes, OSMesa renderer).
# The engine (libh2rat) never links this; this links the engine for its public API only (h2rat::AbnormalType
# names the cases' types). Sources are picked up per concern folder:
#   physics/  world, arm (URDF -> btMultiBody), motors, fingers and grasping, IK, planner
#   scene/    kitchen and factory scene descriptions, seeded layouts, bodies, rendered views
#   render/   meshes (assimp), OSMesa off-screen renderer, camera, id buffer
#   cases/    the pick-and-place task (plans, runner, judge, constants, nominal run) and the sixteen abnormal
#             executions on it: reminder moment, attention truth, dataset samples
#   avoid/    failure avoidance: corrections executed from the reminder moment
find_package(Bullet REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(assimp REQUIRED)

file(GLOB_RECURSE H2RAT_SIM_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cases/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/avoid/*.cpp)
add_library(h2rat_simulator STATIC ${CMAKE_CURRENT_SOURCE_DIR}/sim_version.cpp ${H2RAT_SIM_SOURCES})
target_include_directories(h2rat_simulator PUBLIC ${H2RAT_SOURCE_DIR}/src)
# SYSTEM: Bullet's headers are not -Wextra clean (unused parameters); our own code still is.
target_include_directories(h2rat_simulator SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(h2rat_simulator PUBLIC h2rat ${BULLET_LIBRARIES} PkgConfig::URDFDOM PkgConfig::OSMESA
                      assimp::assimp Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_compile_definitions(h2rat_simulator PUBLIC H2RAT_SIM_ASSETS="${CMAKE_CURRENT_SOURCE_DIR}/assets")
h2rat_target_defaults(h2rat_simulator)
