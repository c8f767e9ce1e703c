find_package(GTest REQUIRED)
include(GoogleTest)

# Vendor URDFs used as independent references when they are present next to the checkout.
set(COACTIVE_VENDOR_ROBOTS_DIR "${PROJECT_SOURCE_DIR}/../shared/robots" CACHE PATH
    "Folder holding the vendors' baxter/ and pr2/ URDFs (tests that need them skip when absent)")

function(coactive_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE coactive::coactive coactive_test_support GTest::gtest_main coactive_warnings)
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "COACTIVE_VENDOR_ROBOTS=${COACTIVE_VENDOR_ROBOTS_DIR}"
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_library(coactive_test_support INTERFACE)
target_include_directories(coactive_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_executable(coactive_test_user support/external_user_main.cpp)
target_link_libraries(coactive_test_user PRIVATE nlohmann_json::nlohmann_json coactive_warnings)
target_compile_definitions(coactive_test_support INTERFACE
  COACTIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COACTIVE_CLI_PATH="$<TARGET_FILE:coactive_cli>"
  COACTIVE_TEST_USER_PATH="$<TARGET_FILE:coactive_test_user>")

coactive_test(core_test core/scene_test.cpp core/json_input_test.cpp core/files_test.cpp core/moveit_scene_test.cpp)
coactive_test(robot_test robot/robot_model_test.cpp robot/vendor_fk_test.cpp robot/ik_test.cpp robot/srdf_test.cpp
              robot/joint_limits_test.cpp)
coactive_test(collision_test collision/collision_world_test.cpp collision/distance_test.cpp collision/segment_check_test.cpp)
coactive_test(cli_test cli/cli_test.cpp)
add_dependencies(cli_test coactive_cli)
coactive_test(planning_test planning/sampler_test.cpp planning/time_parameterization_test.cpp)
coactive_test(features_test features/features_test.cpp features/feature_sets_test.cpp)
coactive_test(learning_test learning/learning_test.cpp learning/preference_learners_test.cpp learning/kernel_learner_test.cpp
              learning/forest_ranking_test.cpp)
coactive_test(eval_test eval/eval_test.cpp)
add_dependencies(eval_test coactive_test_user)
coactive_test(suites_expert_test suites/expert_test.cpp)
coactive_test(suites_test suites/suite_test.cpp)
coactive_test(server_test server/server_test.cpp server/proxy_test.cpp server/server_learners_test.cpp server/postgres_test.cpp
              server/feedback_answers_test.cpp server/shared_worlds_test.cpp server/lazy_sessions_test.cpp)
target_link_libraries(server_test PRIVATE PkgConfig::HTTPLIB SQLite::SQLite3 OpenSSL::Crypto)
add_dependencies(server_test coactive_cli)

# The browser interface's end-to-end test (web/tests/e2e.mjs): a headless Chromium drives the
# interface served by `coactive serve`. It skips (exit 77) when node, Chromium, playwright-core
# or the built interface (scripts/build-web.sh) is missing.
find_program(COACTIVE_NODE node)
set(COACTIVE_CHROMIUM "/usr/bin/chromium" CACHE FILEPATH "Chromium used by the browser test")
if(COACTIVE_NODE)
  add_test(NAME web_e2e
           COMMAND ${COACTIVE_NODE} ${PROJECT_SOURCE_DIR}/web/tests/e2e.mjs
                   --coactive $<TARGET_FILE:coactive_cli> --chromium ${COACTIVE_CHROMIUM}
                   --screenshot ${CMAKE_BINARY_DIR}/ui.png)
else()
  add_test(NAME web_e2e COMMAND sh -c "echo 'SKIPPED: node not found'; exit 77")
endif()
set_tests_properties(web_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 LABELS browser)

# The installed package (cmake --install) used by an outside project: the examples/ programs.
add_test(NAME install_package
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_package)
set_tests_properties(install_package PROPERTIES TIMEOUT 600 LABELS install)

# The API reference builds from the public headers without a Doxygen warning.
if(TARGET api_docs)
  add_test(NAME api_reference
           COMMAND sh -c "rm -f '${CMAKE_BINARY_DIR}/api/warnings.log' && '${CMAKE_COMMAND}' --build '${CMAKE_BINARY_DIR}' --target api_docs && test -f '${CMAKE_BINARY_DIR}/api/html/index.html' && if test -s '${CMAKE_BINARY_DIR}/api/warnings.log'; then cat '${CMAKE_BINARY_DIR}/api/warnings.log'; exit 1; fi")
  set_tests_properties(api_reference PROPERTIES TIMEOUT 300 LABELS docs)
else()
  add_test(NAME api_reference COMMAND sh -c "echo 'SKIPPED: doxygen not found'; exit 77")
  set_tests_properties(api_reference PROPERTIES SKIP_RETURN_CODE 77 LABELS docs)
endif()

# The Python module's tests (pytest), with the module from the build tree.
if(TARGET coactive_python)
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${COACTIVE_PYTHON_DIR} PYTHONDONTWRITEBYTECODE=1
                   ${COACTIVE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600 LABELS python)
else()
  add_test(NAME python_module COMMAND sh -c "echo 'SKIPPED: the Python module was not built'; exit 77")
  set_tests_properties(python_module PROPERTIES SKIP_RETURN_CODE 77 LABELS python)
endif()
