find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file; the path mirrors the module under test (STYLE.md).
# Each area lists its tests in its own block.

# primitives
if(TARGET tandem_primitives)
  tandem_add_test(primitives/ilwr_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/rls_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/afo_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/frequency_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/gpr_test.cpp LIBS tandem::primitives)
  # Compiles the online regression sources itself with Eigen's allocation check and assertions on.
  tandem_add_test(primitives/regression_no_malloc_test.cpp LIBS tandem::core Eigen3::Eigen)
  target_sources(test_primitives_regression_no_malloc PRIVATE
    ${PROJECT_SOURCE_DIR}/primitives/src/ilwr.cpp ${PROJECT_SOURCE_DIR}/primitives/src/rls.cpp
    ${PROJECT_SOURCE_DIR}/primitives/src/afo.cpp ${PROJECT_SOURCE_DIR}/primitives/src/simd_path.cpp)
  target_include_directories(test_primitives_regression_no_malloc PRIVATE
    ${PROJECT_SOURCE_DIR}/primitives/include)
  target_compile_definitions(test_primitives_regression_no_malloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(test_primitives_regression_no_malloc PRIVATE -UNDEBUG)
  tandem_add_test(primitives/discrete_dmp_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_discrete_dmp PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/periodic_dmp_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_periodic_dmp PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/orientation_dmp_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_orientation_dmp PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/basis_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/batch_lwr_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/dmp_fit_test.cpp LIBS tandem::primitives)
  tandem_add_test(primitives/coupling_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_coupling PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/ilc_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_ilc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/repetitive_control_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_repetitive_control PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/recursive_learning_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_recursive_learning PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/force_adaptation_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_force_adaptation PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  tandem_add_test(primitives/coaching_test.cpp LIBS tandem::primitives)
  target_compile_definitions(test_primitives_coaching PRIVATE EIGEN_RUNTIME_NO_MALLOC)
endif()

# engine
if(TARGET tandem_engine)
  tandem_add_test(engine/trace_recorder_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/urdf_model_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/world_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/contact_query_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/multibody_test.cpp LIBS tandem::engine)
  find_package(nlohmann_json 3.10 REQUIRED)
  tandem_add_test(engine/scene_recording_test.cpp LIBS tandem::engine nlohmann_json::nlohmann_json)
  tandem_add_test(engine/link_weld_constraint_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/triangle_mesh_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/ft_noise_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/ft_sensor_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/geometry_scene_test.cpp LIBS tandem::engine)
  tandem_add_test(engine/no_allocation_test.cpp LIBS tandem::engine)
endif()

# robots
if(TARGET tandem_robots)
  tandem_add_test(robots/robot_model_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/kinematics_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/gravity_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/dynamics_test.cpp LIBS tandem::robots tandem::engine)
  tandem_add_test(robots/cartesian_impedance_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/ik_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/reachability_map_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/no_allocation_test.cpp LIBS tandem::robots)
  tandem_add_test(robots/bullet_consistency_test.cpp LIBS tandem::robots tandem::engine)
endif()

# tasks
if(TARGET tandem_tasks)
  tandem_add_test(tasks/csv_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/assets_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/scene_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/cli/cmd_dmp_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_dmp PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_dmp tandem)
  # Real recordings, copied into tests/data with their provenance and licence.
  tandem_add_test(tasks/cli/cmd_freq_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_freq PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>"
                             TANDEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(test_tasks_cli_cmd_freq tandem)
  tandem_add_test(tasks/cli/cmd_model_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_model PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_model tandem)
  tandem_add_test(tasks/cli/cmd_mesh_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_mesh PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_mesh tandem)
  tandem_add_test(tasks/scenario_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/moving_contact_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/runner_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/stats_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/claims_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/peer_channel_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/force_adapt_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/coaching_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/lwr_pair_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/box_carry_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/table_wipe_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/surface_follow_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/pot_stir_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/pedal_crank_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/carpet_carry_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/chair_push_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/bullet_arms_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/trace_metrics_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/task_registry_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/step_allocation_test.cpp LIBS tandem::tasks)
  tandem_add_test(tasks/cli/cmd_run_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_run PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_run tandem)
  tandem_add_test(tasks/cli/cmd_bench_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_bench PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_bench tandem)
  tandem_add_test(tasks/cli/cmd_report_test.cpp LIBS tandem::tasks)
  target_compile_definitions(test_tasks_cli_cmd_report PRIVATE TANDEM_BINARY="$<TARGET_FILE:tandem>")
  add_dependencies(test_tasks_cli_cmd_report tandem)
endif()

# report: `tandem report` pages opened in headless Chromium (Debian's chromium, driven by
# playwright-core from report/node_modules); screenshots in build/test-output/report/<name>/.
if(TARGET tandem)
  function(tandem_add_report_test name task object)
    add_test(NAME report.${name}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/run_browser_test.sh
                     $<TARGET_FILE:tandem> ${CMAKE_BINARY_DIR}/test-output/report/${name}
                     ${task} ${object} ${ARGN})
    set_tests_properties(report.${name} PROPERTIES LABELS report TIMEOUT 180)
  endfunction()
  tandem_add_report_test(lwr_pair lwr-pair left/lwr_pad --set record.contacts=true)
  tandem_add_report_test(box_carry box-carry box --controller fb --set epochs=1
                         --set record.contacts=true)
  tandem_add_report_test(carpet_carry carpet-carry bar_a --controller fb --set epochs=1)
  tandem_add_report_test(chair_push chair-push chair --set grasp.hands=right)
  tandem_add_report_test(table_wipe table-wipe lwr/lwr_pad --controller diff --set periods=1
                         --set record.contacts=true)
  tandem_add_report_test(surface_follow surface-follow lwr/lwr_pad --controller rrilc
                         --set cycles=2 --set record.contacts=true)
  tandem_add_report_test(pot_stir pot-stir lwr/lwr_pad --controller rrrc --set cycles=2
                         --set record.contacts=true)
  tandem_add_report_test(pedal_crank pedal-crank armar/right_hand --controller fb+ff
                         --set periods=3 --set record.contacts=true)
  tandem_add_report_test(moving_contact moving-contact none --controller fb+ff
                         --set duration_s=4 --set goal.force_rms_n=4)
  # 25000 trace rows: the page carries every 2nd (tandem report thins past 20000).
  tandem_add_report_test(moving_contact_long moving-contact none --controller fb+ff
                         --set duration_s=25 --set goal.force_rms_n=4)
  add_test(NAME report.compare_moving_contact
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/run_compare_browser_test.sh
                   $<TARGET_FILE:tandem> ${CMAKE_BINARY_DIR}/test-output/report/compare_moving_contact
                   moving-contact fb,fb+ff --seeds 2 --set duration_s=6 --set goal.force_rms_n=4)
  set_tests_properties(report.compare_moving_contact PROPERTIES LABELS report TIMEOUT 180)
  # A bench of two plant tasks with learning curves; a softer environment (2000 N/m, both tasks'
  # parameter) makes two force-adapt claims fail, so that the page shows held and failed ones.
  add_test(NAME report.bench_plant_tasks
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/run_bench_browser_test.sh
                   $<TARGET_FILE:tandem> ${CMAKE_BINARY_DIR}/test-output/report/bench_plant_tasks
                   moving-contact force-adapt --seeds 2 --jobs 2
                   --set env.stiffness_n_per_m=2000)
  set_tests_properties(report.bench_plant_tasks PROPERTIES LABELS report TIMEOUT 180)
  # A claims file (tests/data/bench-variant) with a claim at each level and a variant: the page
  # shows the variant's table, moving-contact[stiff], and every level with its interval.
  add_test(NAME report.bench_variant
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/run_bench_browser_test.sh
                   $<TARGET_FILE:tandem> ${CMAKE_BINARY_DIR}/test-output/report/bench_variant
                   moving-contact --seeds 2 --jobs 2)
  set_tests_properties(report.bench_variant PROPERTIES LABELS report TIMEOUT 180 ENVIRONMENT
                       TANDEM_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data/bench-variant)
endif()

# bench: the performance gate (scripts/perf-gate.sh) on one driver under valgrind.
if(TANDEM_BUILD_BENCH)
  add_test(NAME bench.perf_gate
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench/perf_gate_test.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test-output/perf_gate)
  set_tests_properties(bench.perf_gate PROPERTIES LABELS perf TIMEOUT 300)
endif()
