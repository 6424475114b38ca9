// Samples as the bytes that were on the wire: a TopicDataType registered under a rimp type's
// own name (so it matches that type's writers and readers) whose sample is the serialized CDR,
// encapsulation header included, copied out of the payload without decoding it. For tools that
// pass messages on (rimp record, rimp bridge): no deserialization, no re-encoding.
#pragma once

#include "rimp/dds/topics.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rimp::dds {

/// One sample's serialized CDR as received: 4 bytes of encapsulation (e.g. 00 01 00 00 for
/// little-endian plain CDR), then the body.
struct RawSample {
  std::vector<unsigned char> bytes;
};

/// Every rimp message starts with its Header {double stamp; unsigned long long seq;}: in plain
/// CDR that is the first 16 bytes after the encapsulation, 8-aligned, so it can be read without
/// decoding the rest. False for a sample too short to hold it.
struct RawHeader {
  double stamp{0.0};
  std::uint64_t seq{0};
};
inline bool peekHeader(const RawSample& sample, RawHeader& out) {
  const auto& b = sample.bytes;
  if (b.size() < 4 + 16) return false;
  const bool little = b[1] == 1;
  auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < 8; ++i) {
      const std::uint64_t byte = b[at + (little ? i : 7 - i)];
      v |= byte << (8 * i);
    }
    return v;
  };
  const std::uint64_t stamp_bits = u64(4);
  std::memcpy(&out.stamp, &stamp_bits, sizeof(double));
  out.seq = u64(12);
  return true;
}

/// Decodes raw CDR into the typed message with the generated TypeSupport. False (message
/// untouched or partly filled) when the bytes are not a valid T.
template <class T>
bool decodeRaw(const unsigned char* data, std::size_t size, T& out) {
  typename MessageTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  payload.encapsulation = size >= 2 && data[1] == 1 ? CDR_LE : CDR_BE;
  try {
    return size >= 4 && type.deserialize(&payload, &out);
  } catch (const std::exception&) {
    return false;  // fastcdr throws NotEnoughMemoryException on truncated input
  }
}

/// Serializes a typed message into raw CDR as a writer of T would (status of raw-typed nodes).
template <class T>
RawSample encodeRaw(T& message) {
  typename MessageTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  RawSample raw;
  if (type.serialize(&message, &payload)) raw.bytes.assign(payload.data, payload.data + payload.length);
  return raw;
}

/// The TopicDataType of RawSample for message type T: same name, same maximum size and same
/// keyed-ness as T's generated PubSubType, so discovery treats it as T.
template <class T>
class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  RawPubSubType() {
    setName(typed_.getName());
    m_typeSize = typed_.m_typeSize;
    m_isGetKeyDefined = typed_.m_isGetKeyDefined;
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = static_cast<RawSample*>(data)->bytes;
    if (bytes.size() < 4) return false;
    if (bytes.size() > payload->max_size) payload->reserve(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    payload->encapsulation = bytes[1] == 1 ? CDR_LE : CDR_BE;
    return true;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<RawSample*>(data)->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data]() { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
  }

  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }

  // Only keyed types (ObjectBelief) need the key: decode, then ask the generated type.
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override {
    if (!m_isGetKeyDefined) return false;
    const auto& bytes = static_cast<RawSample*>(data)->bytes;
    T sample;
    if (!decodeRaw(bytes.data(), bytes.size(), sample)) return false;
    return typed_.getKey(&sample, handle, force_md5);
  }

 private:
  typename MessageTraits<T>::PubSubType typed_;
};

}  // namespace rimp::dds
