# The plan structs (PlanRequest, PlanResult, PlanningMap): what rimp-reactive sends and
# rimp-informative answers, in plain Eigen types; and the planner's sensor model, which both
# evaluate. No DDS, OMPL or FCL, so both services use it.
add_library(rimp_plan src/plan_request.cpp src/sensor_model.cpp)
add_library(rimp::plan ALIAS rimp_plan)
target_include_directories(rimp_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_plan PUBLIC rimp::geometry rimp::scenario rimp::estimation Eigen3::Eigen
                      PRIVATE rimp_warnings)
