# Symbolic controller libraries: LTL parser, LTL -> Büchi translator, automaton writers, and the
# controller logic (pruning, gripper product, metric d_F, fallback). No DDS here; main.cpp wires it.
add_library(rimp_symbolic
  src/ltl.cpp
  src/ltl_parser.cpp
  src/rewrite.cpp
  src/buchi.cpp
  src/translator.cpp
  src/ltl2ba_cli.cpp
  src/families.cpp
  src/controller.cpp
)
add_library(rimp::symbolic ALIAS rimp_symbolic)
target_include_directories(rimp_symbolic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rimp_symbolic PRIVATE rimp_warnings)
