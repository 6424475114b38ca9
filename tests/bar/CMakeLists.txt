# The bar's 30-world subset (deploy/bench_worlds.sh runs 200): generated worlds of every family,
# 14 of them hard, through the four processes. Asserts safety only (0 collisions, 0 placement
# mismatches) and that every failure carries a reason; success rates and times are figures for
# the benchmark, not assertions here.
if(TARGET rimp-symbolic AND TARGET rimp-informative AND TARGET rimp-reactive AND TARGET rimp-sim AND TARGET rimp)
  add_test(NAME bar_subset
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_bar.py ${CMAKE_SOURCE_DIR}/deploy/batch.sh ${CMAKE_CURRENT_BINARY_DIR}/bar_subset 30)
  set_tests_properties(bar_subset PROPERTIES LABELS "process;bar" TIMEOUT 3600
                       ENVIRONMENT "RIMP_BUILD_DIR=${CMAKE_BINARY_DIR}")
  add_test(NAME judge_outcomes COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_judge.py ${CMAKE_SOURCE_DIR}/deploy/judge.py)
  add_test(NAME batch_table_logs COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_batch_table.py ${CMAKE_SOURCE_DIR}/deploy/batch_table.py)
endif()
