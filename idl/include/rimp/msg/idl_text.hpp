// The message contract as IDL text, embedded at build time from idl/rimp/msg/*.idl (see
// idl/embed_idl.cmake), for schemas with encoding "omgidl" (MCAP recordings, the Foxglove bridge).
#pragma once

#include <string>

namespace rimp::msg {

/// The IDL defining `type` (a struct or enum name of module rimp::msg, e.g. "RobotState"),
/// standing alone: its file with every file it includes, preprocessor lines removed. The root
/// type's fully qualified name is "rimp::msg::" + type. nullptr for an unknown name.
const char* idlText(const std::string& type);

}  // namespace rimp::msg
