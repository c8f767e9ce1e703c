# One library per module (learning has two); dependencies point one way: core -> robot -> collision -> ...

add_library(coactive_core
  core/attributes.cpp
  core/error.cpp
  core/files.cpp
  core/json_input.cpp
  core/moveit_scene.cpp
  core/pose.cpp
  core/resources.cpp
  core/scene.cpp
  core/shape.cpp)
add_library(coactive::core ALIAS coactive_core)
target_include_directories(coactive_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(coactive_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE $<BUILD_INTERFACE:coactive_warnings>)
coactive_embed(coactive_core
  ${PROJECT_SOURCE_DIR}/robots/pr2.urdf
  ${PROJECT_SOURCE_DIR}/robots/baxter.urdf
  ${PROJECT_SOURCE_DIR}/robots/panda.urdf
  ${PROJECT_SOURCE_DIR}/robots/panda.srdf
  ${PROJECT_SOURCE_DIR}/robots/panda.joint_limits.yaml
  ${PROJECT_SOURCE_DIR}/scenes/default.json
  ${PROJECT_SOURCE_DIR}/scenes/baxter-checkout.json
  ${PROJECT_SOURCE_DIR}/scenes/panda-kitchen.json)

add_library(coactive_robot
  robot/ik.cpp
  robot/joint_limits.cpp
  robot/kinematics.cpp
  robot/mesh_uris.cpp
  robot/robot_model.cpp
  robot/srdf.cpp
  robot/srdf_groups.cpp
  robot/urdf_messages.cpp
  robot/urdf_model.cpp)
add_library(coactive::robot ALIAS coactive_robot)
target_link_libraries(coactive_robot PUBLIC coactive_core coactive_kdl PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2 yaml-cpp
  $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_collision
  collision/collision_world.cpp
  collision/collision_pairs.cpp
  collision/collision_queries.cpp
  collision/collision_segments.cpp
  collision/geometry.cpp
  collision/task_check.cpp)
add_library(coactive::collision ALIAS coactive_collision)
target_link_libraries(coactive_collision PUBLIC coactive_robot PRIVATE fcl assimp::assimp $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_planning
  planning/ros_formats.cpp
  planning/sampler.cpp
  planning/sampler_attempt.cpp
  planning/waypoint_correction.cpp
  planning/time_parameterization.cpp
  planning/trajectory.cpp)
add_library(coactive::planning ALIAS coactive_planning)
target_link_libraries(coactive_planning PUBLIC coactive_collision PRIVATE coactive_ompl TBB::tbb $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_features
  features/feature_sets.cpp
  features/features.cpp
  features/spectrogram.cpp)
add_library(coactive::features ALIAS coactive_features)
target_link_libraries(coactive_features PUBLIC coactive_planning PRIVATE TBB::tbb $<BUILD_INTERFACE:coactive_warnings>)

# What learns and ranks from feature vectors alone: the Learner interface, TPP, the averaged
# perceptron, the Bayesian learners, nDCG, the feature scaling and model files. It needs the core
# only (Eigen, nlohmann-json), not the robot, collision, planning or dlib.
add_library(coactive_learning_core
  learning/learner.cpp
  learning/metrics.cpp
  learning/preference_learners.cpp
  learning/kernel_learner.cpp
  learning/scaling.cpp)
add_library(coactive::learning_core ALIAS coactive_learning_core)
target_link_libraries(coactive_learning_core PUBLIC coactive_core PRIVATE $<BUILD_INTERFACE:coactive_warnings>)

# The rest of learning: MMP-online and Oracle-svm (dlib), the geometric baselines, the
# explanations (feature groups) and the factory of every learner by name.
add_library(coactive_learning
  learning/baselines.cpp
  learning/explain.cpp
  learning/factory.cpp
  learning/forest_ranking.cpp
  learning/mmp.cpp
  learning/svm_rank.cpp)
add_library(coactive::learning ALIAS coactive_learning)
target_link_libraries(coactive_learning PUBLIC coactive_learning_core coactive_features PRIVATE dlib::dlib $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_eval
  eval/carry_over.cpp
  eval/dataset.cpp
  eval/evaluation.cpp
  eval/evaluation_prepare.cpp
  eval/evaluation_round.cpp
  eval/feature_arrays.cpp
  eval/feedback_models.cpp
  eval/linear_user.cpp
  eval/rule_user.cpp
  eval/experiments.cpp
  eval/figures.cpp
  eval/user_model.cpp)
add_library(coactive::eval ALIAS coactive_eval)
target_link_libraries(coactive_eval PUBLIC coactive_learning PRIVATE TBB::tbb $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_suites
  suites/dataset_build.cpp
  suites/expert.cpp
  suites/expert_user.cpp
  suites/grocery.cpp
  suites/household.cpp
  suites/scene_builder.cpp
  suites/suite.cpp)
add_library(coactive::suites ALIAS coactive_suites)
target_link_libraries(coactive_suites PUBLIC coactive_eval PRIVATE $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_store
  store/store.cpp
  store/postgres_store.cpp)
add_library(coactive::store ALIAS coactive_store)
target_link_libraries(coactive_store PUBLIC coactive_core PRIVATE SQLite::SQLite3 PkgConfig::PQXX $<BUILD_INTERFACE:coactive_warnings>)

# cpp-httplib is kept to the server's sources.
add_library(coactive_server
  server/client_address.cpp
  server/guarded_server.cpp
  server/http_server.cpp
  server/service.cpp
  server/session_create.cpp
  server/session_routes.cpp
  server/session_files.cpp
  server/task_routes.cpp
  server/feedback_routes.cpp
  server/shared_sessions.cpp
  server/study_routes.cpp)
add_library(coactive::server ALIAS coactive_server)
target_link_libraries(coactive_server PUBLIC coactive_store coactive_suites PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto ZLIB::ZLIB Threads::Threads
  $<BUILD_INTERFACE:coactive_warnings>)

add_library(coactive_coactive INTERFACE)
add_library(coactive::coactive ALIAS coactive_coactive)
target_link_libraries(coactive_coactive INTERFACE coactive_eval coactive_suites coactive_server)
