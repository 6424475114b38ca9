// Foxglove's JSON schema of foxglove.SceneUpdate, generated at build time from the pinned npm
// package @foxglove/schemas (tools/bridge-check), for the scene channel of `rimp bridge`.
#pragma once

namespace rimp::cli {
extern const char kSceneUpdateSchema[];
/// False when the build had no @foxglove/schemas (then the schema is a minimal stand-in).
extern const bool kSceneUpdateSchemaIsFoxglove;
}  // namespace rimp::cli
