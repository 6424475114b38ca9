// libFuzzer target, one executable per message type (RIMP_FUZZ_MESSAGE names it): any bytes as
// the CDR payload of a sample go through the generated PubSubType's deserialize, then through
// validate() and the JSON conversion, exactly as a receiver treats them. Deserialization fails
// cleanly or yields a message; validate() accepts it or names a reason and a field; a message it
// accepts serializes back to bytes that deserialize to an accepted message; toJson(...).dump()
// never throws (strings that are not UTF-8 included). Never a crash, hang or huge allocation.
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/dds/validate.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#ifndef RIMP_FUZZ_MESSAGE
#error "RIMP_FUZZ_MESSAGE must name a message type, e.g. RobotState"
#endif

namespace {
using Message = rimp::msg::RIMP_FUZZ_MESSAGE;
// The type every rimp reader registers (Node::subscribe): the generated one, hardened.
using Type = rimp::dds::CheckedPubSubType<Message>;
// A scenario with three objects: ids 1..3 valid, others rejected.
const rimp::dds::ValidationContext kContext{3};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Fast DDS hands a reader at most one sample's payload; 64 KiB covers every seed many times.
  if (size > 65536) return 0;
  Type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  Message m;
  if (!type.deserialize(&payload, &m)) return 0;
  const auto rejection = rimp::dds::validate(m, kContext);
  if (rejection && (rejection->reason.empty() || rejection->message.empty())) __builtin_trap();
  (void)rimp::dds::toJson(m).dump();
  if (!rejection) {
    eprosima::fastrtps::rtps::SerializedPayload_t again(type.getSerializedSizeProvider(&m)() + 4);
    if (!type.serialize(&m, &again)) __builtin_trap();
    Message back;
    if (!type.deserialize(&again, &back)) __builtin_trap();
    if (rimp::dds::validate(back, kContext)) __builtin_trap();
  }
  return 0;
}
