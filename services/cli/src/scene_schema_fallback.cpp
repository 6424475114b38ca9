// Used when the build finds no tools/bridge-check/node_modules/@foxglove/schemas (run
// deploy/setup.sh): a minimal schema, so the bridge still serves the scene (Foxglove reads JSON
// messages by their schema name), and says so at start.
#include "scene_schema.hpp"

namespace rimp::cli {
const char kSceneUpdateSchema[] = R"({"title":"foxglove.SceneUpdate","type":"object"})";
const bool kSceneUpdateSchemaIsFoxglove = false;
}  // namespace rimp::cli
